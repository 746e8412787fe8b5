// Healing, sewing and solid making for models that are (partly) given as loose faces.
#include <BRepAdaptor_Curve.hxx>
#include <BRepBndLib.hxx>
#include <BRepBuilderAPI_MakeSolid.hxx>
#include <BRepBuilderAPI_Sewing.hxx>
#include <BRepGProp.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GCPnts_AbscissaPoint.hxx>
#include <GProp_GProps.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom_Curve.hxx>
#include <Geom_Surface.hxx>
#include <ShapeFix_Edge.hxx>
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
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Solid.hxx>
#include <gp_Pnt2d.hxx>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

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

ScaleFacts measure_scale(const TopoDS_Shape& shape) {
  ScaleFacts facts;
  Bnd_Box box;
  BRepBndLib::AddOptimal(shape, box, Standard_False, Standard_False);
  if (box.IsVoid()) return facts;
  double x0, y0, z0, x1, y1, z1;
  box.Get(x0, y0, z0, x1, y1, z1);
  facts.bbox_min = {x0, y0, z0};
  facts.bbox_max = {x1, y1, z1};
  TopTools_IndexedMapOfShape edges;
  TopExp::MapShapes(shape, TopAbs_EDGE, edges);
  double shortest = std::numeric_limits<double>::infinity();
  for (int i = 1; i <= edges.Extent(); ++i) {
    const TopoDS_Edge& e = TopoDS::Edge(edges(i));
    double f = 0, l = 0;
    if (BRep_Tool::Degenerated(e) || BRep_Tool::Curve(e, f, l).IsNull()) continue;
    BRepAdaptor_Curve curve(e);
    const double length = GCPnts_AbscissaPoint::Length(curve);
    if (length > 1e-10) shortest = std::min(shortest, length);
  }
  facts.min_edge_length = std::isfinite(shortest) ? shortest : 0;
  return facts;
}

// Dense enough for a spike 0.5% of the edge long (t106's).
constexpr int kPcurveSamples = 1000;

double pcurve_deviation(const TopoDS_Edge& edge, const TopoDS_Face& face) {
  double t0 = 0, t1 = 0, c0 = 0, c1 = 0;
  const Handle(Geom2d_Curve) pcurve = BRep_Tool::CurveOnSurface(edge, face, t0, t1);
  const Handle(Geom_Curve) curve = BRep_Tool::Curve(edge, c0, c1);
  const Handle(Geom_Surface) surface = BRep_Tool::Surface(face);
  if (pcurve.IsNull() || curve.IsNull() || surface.IsNull()) return -1;
  double deviation = 0;
  for (int k = 0; k <= kPcurveSamples; ++k) {
    const double t = t0 + (t1 - t0) * k / kPcurveSamples;
    const gp_Pnt2d uv = pcurve->Value(t);
    deviation = std::max(deviation, surface->Value(uv.X(), uv.Y()).Distance(curve->Value(t)));
  }
  return deviation;
}

// Sewing recomputes the pcurves of the edges it merges by approximation, and that can fail: on
// cad-real's bad_t106_blade_surfaces.step, the pcurve of an edge on the slab's top plane leaves its
// 3D curve by 66 mm in a spike 0.5% of the edge long (the edge's tolerance: 0.17 mm), so that the
// face's trimmed domain is wrong beside it (points of the face classified out, mid-nodes there
// taken off the CAD).
int reproject_stray_pcurves(const TopoDS_Shape& shape, double sew_tolerance) {
  int replaced = 0;
  ShapeFix_Edge fix;
  for (TopExp_Explorer fx(shape, TopAbs_FACE); fx.More(); fx.Next()) {
    const TopoDS_Face& face = TopoDS::Face(fx.Current());
    for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next()) {
      const TopoDS_Edge& edge = TopoDS::Edge(ex.Current());
      if (BRep_Tool::Degenerated(edge) || BRep_Tool::IsClosed(edge, face)) continue;  // seams: two pcurves
      const double tolerance = std::max(BRep_Tool::Tolerance(edge), sew_tolerance);
      const double before = pcurve_deviation(edge, face);
      if (!(before > 10 * tolerance)) continue;
      double t0 = 0, t1 = 0;
      const Handle(Geom2d_Curve) old = BRep_Tool::CurveOnSurface(edge, face, t0, t1);
      BRep_Builder builder;
      builder.UpdateEdge(edge, Handle(Geom2d_Curve)(), face, BRep_Tool::Tolerance(edge));
      fix.FixAddPCurve(edge, face, Standard_False, tolerance);  // on a plane, BRep_Tool projects by itself
      const double after = pcurve_deviation(edge, face);
      if (after >= 0 && after <= 0.5 * before) {
        ++replaced;
        continue;
      }
      builder.UpdateEdge(edge, old, face, BRep_Tool::Tolerance(edge));
      builder.Range(edge, face, t0, t1);
    }
  }
  return replaced;
}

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

namespace {

// The closed shells of the faces `loose` sewn at `tolerance`, as solids.
struct Sewn {
  std::vector<TopoDS_Shape> solids;
  TopoDS_Shape sewed;  // every sewn face, in its shells
  int free_edges = 0;
  int open_faces = 0;
  int pcurves_reprojected = 0;  // reproject_stray_pcurves
};

Sewn sew_loose_faces(const TopTools_IndexedMapOfShape& loose, double tolerance) {
  BRepBuilderAPI_Sewing sewing(tolerance);
  for (int i = 1; i <= loose.Extent(); ++i) sewing.Add(loose(i));
  sewing.Perform();
  const TopoDS_Shape sewed = sewing.SewedShape();
  Sewn out;
  out.sewed = sewed;
  out.pcurves_reprojected = reproject_stray_pcurves(sewed, tolerance);
  out.free_edges = count_free_edges(sewed);
  TopTools_IndexedMapOfShape faces_closed;
  for (TopExp_Explorer ex(sewed, TopAbs_SHELL); ex.More(); ex.Next()) {
    const TopoDS_Shell& shell = TopoDS::Shell(ex.Current());
    if (count_free_edges(shell) > 0) continue;
    BRepBuilderAPI_MakeSolid make(shell);
    if (!make.IsDone()) continue;
    TopoDS_Shape s = oriented_solid(make.Solid());
    if (s.IsNull()) continue;
    out.solids.push_back(s);
    TopExp::MapShapes(shell, TopAbs_FACE, faces_closed);
  }
  int faces_after = 0;
  for (TopExp_Explorer ex(sewed, TopAbs_FACE); ex.More(); ex.Next()) ++faces_after;
  out.open_faces = faces_after - faces_closed.Extent();
  return out;
}

}  // namespace

std::vector<double> sew_tolerances_to_try(const CadOptions& options, double diagonal, double file_uncertainty) {
  std::vector<double> tolerances{options.sew_tolerance_rel * diagonal};
  if (!options.sew_retries) return tolerances;
  const double bound = std::max(options.max_sew_tolerance_rel * diagonal,
                                std::min(file_uncertainty, kMaxFileSewToleranceRel * diagonal));
  for (double t = 10 * tolerances.back(); t < bound * (1 + 1e-9); t *= 10) tolerances.push_back(t);
  if (bound > tolerances.back() * (1 + 1e-9)) tolerances.push_back(bound);
  return tolerances;
}

ClosedShape close_into_solids(const TopoDS_Shape& input, const CadOptions& options, double file_uncertainty,
                              const Log& log) {
  ShapeFix_Shape fix(input);
  fix.Perform();
  const TopoDS_Shape shape = fix.Shape().IsNull() ? input : fix.Shape();

  ClosedShape out;
  TopoDS_Compound solids, surfaces;
  BRep_Builder builder;
  builder.MakeCompound(solids);
  builder.MakeCompound(surfaces);
  TopTools_IndexedMapOfShape faces_in_solids;
  for (TopExp_Explorer ex(shape, TopAbs_SOLID); ex.More(); ex.Next()) {
    TopoDS_Shape s = oriented_solid(TopoDS::Solid(ex.Current()));
    if (s.IsNull()) continue;
    builder.Add(solids, s);
    builder.Add(surfaces, s);
    TopExp::MapShapes(ex.Current(), TopAbs_FACE, faces_in_solids);
  }
  // Faces in no solid: sew them and make solids of the closed shells. When some stay open, larger
  // tolerances are tried and the first that leaves no free edge is kept; if none does, the first
  // tolerance's result stands (its free edges go into the error message).
  TopTools_IndexedMapOfShape loose;
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next())
    if (!faces_in_solids.Contains(ex.Current())) loose.Add(ex.Current());
  if (loose.Extent() > 0) {
    const Eigen::AlignedBox3d box = shape_box(shape);
    const double diagonal = box.isEmpty() ? 0.0 : box.diagonal().norm();
    const std::vector<double> tolerances = sew_tolerances_to_try(options, diagonal, file_uncertainty);
    Sewn kept;
    out.tolerances_tried = 0;
    for (size_t k = 0; k < tolerances.size(); ++k) {
      ++out.tolerances_tried;
      check_deadline(options.deadline, Stage::cad, "sewing");
      Sewn sewn = sew_loose_faces(loose, tolerances[k]);
      std::ostringstream os;
      os << "cad: sewed " << loose.Extent() << " loose faces at tol " << tolerances[k] << ": " << sewn.free_edges
         << " free edges, " << sewn.open_faces << " faces left open, " << sewn.pcurves_reprojected
         << " pcurves projected again";
      log.verbose(os.str());
      const bool closed = sewn.free_edges == 0 && sewn.open_faces == 0 && !sewn.solids.empty();
      if (k == 0 || closed) {
        kept = std::move(sewn);
        out.sew_tolerance = tolerances[k];
      }
      if (closed) break;
    }
    out.free_edges = kept.free_edges;
    out.open_faces = kept.open_faces;
    out.sewn = !kept.solids.empty();
    for (const TopoDS_Shape& s : kept.solids) builder.Add(solids, s);
    if (!kept.sewed.IsNull()) builder.Add(surfaces, kept.sewed);
  }
  out.solids = solids;
  out.surfaces = surfaces;
  return out;
}

}  // namespace curvemesh::cad_detail
