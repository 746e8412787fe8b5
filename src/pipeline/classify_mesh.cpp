// classify_input_mesh (input_mesh.h): solids of the tets, the boundary, its CAD edges and vertices.
#include <algorithm>
#include <array>
#include <map>
#include <sstream>

#include "curvemesh/core/error.h"
#include "pipeline/classify_mesh.h"
#include "pipeline/input_mesh.h"

namespace curvemesh::pipeline_detail {
namespace {

using Eigen::Vector3d;
using Key = std::array<int, 3>;

Key sorted_key(int a, int b, int c) {
  Key k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

// Per candidate face: the input triangle's elementary tag there (0: the file lists none).
std::vector<int> tag_hints(const InputMesh& in, const Tris& tris, std::map<Key, int>* group_of) {
  std::map<Key, int> entity;
  for (Eigen::Index f = 0; f < in.triangles.rows(); ++f) {
    const Key k = sorted_key(in.triangles(f, 0), in.triangles(f, 1), in.triangles(f, 2));
    entity.emplace(k, in.triangle_entity(f));
    group_of->emplace(k, in.triangle_group(f));
  }
  std::vector<int> hint(static_cast<size_t>(tris.rows()), 0);
  for (Eigen::Index f = 0; f < tris.rows(); ++f) {
    const auto it = entity.find(sorted_key(tris(f, 0), tris(f, 1), tris(f, 2)));
    if (it != entity.end()) hint[f] = it->second;
  }
  return hint;
}

// The CAD solid of each tet: all 1 for one solid; else each input volume entity votes by its
// classified faces (an interface face: by the side its tets are on, from the CAD normal).
std::vector<int> solids_of_tets(const CadModel& cad, const InputMesh& in, const CandidateFaces& cand,
                                const FaceClassification& faces) {
  const Eigen::Index nt = in.tets.rows();
  if (cad.info.solids == 1) return std::vector<int>(static_cast<size_t>(nt), 1);
  std::map<int, std::map<int, long long>> votes;  // entity -> solid -> count
  for (size_t i = 0; i < faces.face.size(); ++i) {
    const int f = faces.face[i];
    if (f == 0) continue;
    const std::vector<int> solids = face_solids(cad, f);
    const int* t = &cand.tris(static_cast<Eigen::Index>(i), 0);
    const Vector3d normal = (node(in.nodes, t[1]) - node(in.nodes, t[0])).cross(node(in.nodes, t[2]) - node(in.nodes, t[0]));
    const bool out_of_first = solids.size() == 1 || normal.dot(face_normal(cad, f, faces.centroid_uv[i])) > 0;
    const int inside = out_of_first ? solids[0] : solids[1];
    ++votes[in.tet_entity(cand.inside[i])][inside];
    if (cand.outside[i] >= 0 && solids.size() == 2) ++votes[in.tet_entity(cand.outside[i])][out_of_first ? solids[1] : solids[0]];
  }
  std::map<int, int> solid_of;
  for (const auto& [entity, count] : votes) {
    if (count.size() > 1) {
      std::ostringstream os;
      os << "the tets of input volume " << entity << " lie in several CAD solids (boundary triangles on faces of";
      for (const auto& [solid, n] : count) os << " solid " << solid << " (" << n << ")";
      reject(os.str() + "): each volume of the mesh must be one solid of the CAD");
    }
    solid_of[entity] = count.begin()->first;
  }
  std::vector<int> solid(static_cast<size_t>(nt), 0);
  for (Eigen::Index t = 0; t < nt; ++t) {
    const auto it = solid_of.find(in.tet_entity(t));
    if (it == solid_of.end()) reject("input volume " + std::to_string(in.tet_entity(t)) + " touches no CAD face");
    solid[t] = it->second;
  }
  return solid;
}

// The faces of one tet or between tets of different solids, oriented out of face_solids[0].
Boundary final_boundary(const CadModel& cad, const InputMesh& in, const CandidateFaces& cand,
                        const FaceClassification& faces, const std::vector<int>& solid) {
  std::vector<char> needed(faces.face.size(), 0);
  for (size_t i = 0; i < needed.size(); ++i)
    needed[i] = cand.outside[i] < 0 || solid[cand.inside[i]] != solid[cand.outside[i]];
  check_classified(cad, in.nodes, cand.tris, faces, needed);
  Boundary b;
  std::vector<std::array<int, 3>> tris;
  for (size_t i = 0; i < needed.size(); ++i) {
    if (!needed[i]) continue;
    const int f = faces.face[i];
    const std::vector<int> solids = face_solids(cad, f);
    const int* t = &cand.tris(static_cast<Eigen::Index>(i), 0);
    const Vector3d at = node(in.nodes, t[0]);
    if (cand.outside[i] < 0 && solids.size() == 2)
      reject("the input mesh has no tets on one side of CAD face " + std::to_string(f) + " (between solids " +
             std::to_string(solids[0]) + " and " + std::to_string(solids[1]) + ") at " + point_text(at) +
             ": mesh every solid, conformally at their interfaces (Gmsh: fragment the solids)");
    const int s = solid[cand.inside[i]];
    if (s != solids[0] && (solids.size() < 2 || s != solids[1]))
      reject("a boundary triangle at " + point_text(at) + " is on CAD face " + std::to_string(f) +
             ", which does not bound the CAD solid " + std::to_string(s) + " of its tet");
    tris.push_back(s == solids[0] ? std::array<int, 3>{t[0], t[1], t[2]} : std::array<int, 3>{t[0], t[2], t[1]});
    b.candidate.push_back(static_cast<int>(i));
  }
  b.tris.resize(static_cast<Eigen::Index>(tris.size()), 3);
  b.face.resize(b.tris.rows());
  for (size_t r = 0; r < tris.size(); ++r) {
    for (int k = 0; k < 3; ++k) b.tris(static_cast<Eigen::Index>(r), k) = tris[r][static_cast<size_t>(k)];
    b.face(static_cast<Eigen::Index>(r)) = faces.face[static_cast<size_t>(b.candidate[r])];
  }
  return b;
}

}  // namespace

ClassifiedMesh classify_input_mesh(const InputMesh& in, const CadModel& cad, int threads, const Log& log) {
  check_units(cad, in.nodes);
  const CandidateFaces cand = candidate_faces(in.tets, in.tet_entity);
  const std::vector<double> h = local_edge_length(in.nodes, cand.tris);
  std::map<Key, int> group_of;
  const std::vector<int> hint = tag_hints(in, cand.tris, &group_of);
  const FaceClassification faces = classify_faces(cad, in.nodes, cand.tris, h, hint, threads);
  const std::vector<int> solid = solids_of_tets(cad, in, cand, faces);
  const Boundary b = final_boundary(cad, in, cand, faces, solid);

  ClassifiedMesh out;
  InputMeshReport& r = out.report;
  r.input_tets = in.input_tets;
  r.prisms = in.prisms;
  r.pyramids = in.pyramids;
  r.boundary_triangles = b.tris.rows();
  for (int i : b.candidate) (faces.by_tag[static_cast<size_t>(i)] ? r.triangles_by_tag : r.triangles_by_projection)++;
  TetMesh& m = out.mesh;
  m.tets = in.tets;
  m.tet_region.resize(in.tets.rows());
  for (Eigen::Index t = 0; t < in.tets.rows(); ++t) m.tet_region(t) = solid[t];
  m.boundary_triangles = b.tris;
  m.boundary_face = b.face;
  classify_curves_and_nodes(cad, in.nodes, b, h, threads, &m, &r);
  out.output_tet_group = in.tet_group;
  out.output_triangle_group.resize(b.tris.rows());
  for (Eigen::Index f = 0; f < b.tris.rows(); ++f) {
    const auto it = group_of.find(sorted_key(b.tris(f, 0), b.tris(f, 1), b.tris(f, 2)));
    out.output_triangle_group(f) = it != group_of.end() ? it->second : b.face(f);
  }
  log.info("volume: " + std::to_string(r.boundary_triangles) + " boundary triangles on the CAD (" +
           std::to_string(r.triangles_by_tag) + " by their tag, " + std::to_string(r.triangles_by_projection) +
           " by projection); nodes on " + std::to_string(r.nodes_on_vertices) + " CAD vertices, " +
           std::to_string(r.nodes_on_edges) + " on edges, " + std::to_string(r.nodes_on_faces) + " on faces");
  return out;
}

}  // namespace curvemesh::pipeline_detail
