// cad topology queries: which edges bound a face, which vertices end an edge, seams.
#include <BRep_Tool.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>

#include <algorithm>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Vertex.hxx>

#include "cad/occt_model.h"
#include "curvemesh/core/error.h"

namespace curvemesh {
namespace {

const OcctModel& model_of(const CadModel& model, int face, int edge) {
  CURVEMESH_VERIFY(model.occt, Stage::cad, ExitCode::meshing, "cad: query on an empty CadModel");
  const OcctModel& m = *model.occt;
  CURVEMESH_VERIFY(face >= 0 && face <= static_cast<int>(m.face_data.size()), Stage::cad, ExitCode::meshing,
                   "cad: no face " << face);
  CURVEMESH_VERIFY(edge >= 0 && edge <= static_cast<int>(m.edge_data.size()), Stage::cad, ExitCode::meshing,
                   "cad: no edge " << edge);
  return m;
}

}  // namespace

std::vector<int> face_edges(const CadModel& model, int face) {
  CURVEMESH_VERIFY(face >= 1, Stage::cad, ExitCode::meshing, "cad: no face " << face);
  return model_of(model, face, 0).face_data[face - 1].edges;
}

bool edge_is_seam(const CadModel& model, int edge, int face) {
  CURVEMESH_VERIFY(edge >= 1 && face >= 1, Stage::cad, ExitCode::meshing, "cad: no edge " << edge << " on face " << face);
  const OcctModel& m = model_of(model, face, edge);
  return BRep_Tool::IsClosed(TopoDS::Edge(m.edges(edge)), TopoDS::Face(m.faces(face)));
}

bool edge_is_degenerate(const CadModel& model, int edge) {
  CURVEMESH_VERIFY(edge >= 1, Stage::cad, ExitCode::meshing, "cad: no edge " << edge);
  return model_of(model, 0, edge).edge_data[edge - 1].curve.IsNull();
}

double face_tolerance(const CadModel& model, int face) {
  CURVEMESH_VERIFY(face >= 1, Stage::cad, ExitCode::meshing, "cad: no face " << face);
  const TopoDS_Face& f = TopoDS::Face(model_of(model, face, 0).faces(face));
  double tolerance = BRep_Tool::Tolerance(f);
  for (TopExp_Explorer ex(f, TopAbs_EDGE); ex.More(); ex.Next())
    tolerance = std::max(tolerance, BRep_Tool::Tolerance(TopoDS::Edge(ex.Current())));
  for (TopExp_Explorer ex(f, TopAbs_VERTEX); ex.More(); ex.Next())
    tolerance = std::max(tolerance, BRep_Tool::Tolerance(TopoDS::Vertex(ex.Current())));
  return tolerance;
}

std::vector<int> edge_vertices(const CadModel& model, int edge) {
  CURVEMESH_VERIFY(edge >= 1, Stage::cad, ExitCode::meshing, "cad: no edge " << edge);
  const OcctModel& m = model_of(model, 0, edge);
  TopoDS_Vertex first, last;
  TopExp::Vertices(TopoDS::Edge(m.edges(edge).Oriented(TopAbs_FORWARD)), first, last);
  std::vector<int> ids;
  for (const TopoDS_Vertex& v : {first, last}) {
    if (v.IsNull()) continue;
    const int id = m.vertices.FindIndex(v);
    if (id > 0 && (ids.empty() || ids[0] != id)) ids.push_back(id);
  }
  return ids;
}

}  // namespace curvemesh
