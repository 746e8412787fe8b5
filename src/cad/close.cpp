// Healing, sewing and solid making for models that are (partly) given as loose faces.
#include <BRepBndLib.hxx>
#include <BRepBuilderAPI_MakeSolid.hxx>
#include <BRepBuilderAPI_Sewing.hxx>
#include <BRepGProp.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GProp_GProps.hxx>
#include <ShapeFix_Shape.hxx>
#include <ShapeFix_Solid.hxx>
#include <Standard_Failure.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopTools_ListIteratorOfListOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Solid.hxx>

#include <sstream>

#include "cad/occt_model.h"
#include "cad/read.h"
#include "curvemesh/core/error.h"

namespace curvemesh::cad_detail {
namespace {

double signed_volume(const TopoDS_Shape& solid) {
  GProp_GProps props;
  BRepGProp::VolumeProperties(solid, props);
  return props.Mass();
}

// A positively oriented, healed solid (or a null shape when the result has no volume).
TopoDS_Shape oriented_solid(TopoDS_Solid solid) {
  ShapeFix_Solid fix(solid);
  fix.Perform();
  TopoDS_Shape fixed = fix.Solid();
  if (fixed.IsNull() || fixed.ShapeType() != TopAbs_SOLID) fixed = solid;
  const double v = signed_volume(fixed);
  if (v < 0) fixed.Reverse();
  return v == 0 ? TopoDS_Shape() : fixed;
}

}  // namespace

int count_free_edges(const TopoDS_Shape& shape) {
  TopTools_IndexedDataMapOfShapeListOfShape edge_faces;
  TopExp::MapShapesAndAncestors(shape, TopAbs_EDGE, TopAbs_FACE, edge_faces);
  int free = 0;
  for (int i = 1; i <= edge_faces.Extent(); ++i) {
    const TopoDS_Edge& e = TopoDS::Edge(edge_faces.FindKey(i));
    if (BRep_Tool::Degenerated(e)) continue;
    TopTools_IndexedMapOfShape faces;
    bool seam = false;
    for (TopTools_ListIteratorOfListOfShape it(edge_faces(i)); it.More(); it.Next()) {
      faces.Add(it.Value());
      seam = seam || BRep_Tool::IsClosed(e, TopoDS::Face(it.Value()));
    }
    if (faces.Extent() == 1 && !seam) ++free;
  }
  return free;
}

ClosedShape close_into_solids(const TopoDS_Shape& input, double sew_tolerance_rel, const Log& log) {
  ShapeFix_Shape fix(input);
  fix.Perform();
  const TopoDS_Shape shape = fix.Shape().IsNull() ? input : fix.Shape();

  ClosedShape out;
  TopoDS_Compound solids;
  BRep_Builder builder;
  builder.MakeCompound(solids);
  TopTools_IndexedMapOfShape faces_in_solids;
  int n_solids = 0;
  for (TopExp_Explorer ex(shape, TopAbs_SOLID); ex.More(); ex.Next()) {
    TopoDS_Shape s = oriented_solid(TopoDS::Solid(ex.Current()));
    if (s.IsNull()) continue;
    builder.Add(solids, s);
    ++n_solids;
    TopExp::MapShapes(ex.Current(), TopAbs_FACE, faces_in_solids);
  }
  // Faces in no solid: sew them and make solids of the closed shells.
  TopTools_IndexedMapOfShape loose;
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next())
    if (!faces_in_solids.Contains(ex.Current())) loose.Add(ex.Current());
  if (loose.Extent() > 0) {
    const Eigen::AlignedBox3d box = shape_box(shape);
    out.sew_tolerance = sew_tolerance_rel * (box.isEmpty() ? 0.0 : box.diagonal().norm());
    BRepBuilderAPI_Sewing sewing(out.sew_tolerance);
    for (int i = 1; i <= loose.Extent(); ++i) sewing.Add(loose(i));
    sewing.Perform();
    const TopoDS_Shape sewed = sewing.SewedShape();
    out.free_edges = count_free_edges(sewed);
    TopTools_IndexedMapOfShape faces_closed;
    for (TopExp_Explorer ex(sewed, TopAbs_SHELL); ex.More(); ex.Next()) {
      const TopoDS_Shell& shell = TopoDS::Shell(ex.Current());
      if (count_free_edges(shell) > 0) continue;
      BRepBuilderAPI_MakeSolid make(shell);
      if (!make.IsDone()) continue;
      TopoDS_Shape s = oriented_solid(make.Solid());
      if (s.IsNull()) continue;
      builder.Add(solids, s);
      ++n_solids;
      out.sewn = true;
      TopExp::MapShapes(shell, TopAbs_FACE, faces_closed);
    }
    int faces_after = 0;
    for (TopExp_Explorer ex(sewed, TopAbs_FACE); ex.More(); ex.Next()) ++faces_after;
    out.open_faces = faces_after - faces_closed.Extent();
    std::ostringstream os;
    os << "cad: sewed " << loose.Extent() << " loose faces at tol " << out.sew_tolerance << ": "
       << out.free_edges << " free edges, " << out.open_faces << " faces left open";
    log.verbose(os.str());
  }
  out.solids = solids;
  (void)n_solids;
  return out;
}

}  // namespace curvemesh::cad_detail
