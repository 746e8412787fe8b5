// Centroid (1 -> 4) splits of tets with several faces on the boundary (see volume.h).
#include <algorithm>
#include <array>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/volume/volume.h"
#include "volume/tet_faces.h"

namespace curvemesh {
namespace {

using Key3 = std::array<int, 3>;
using Key2 = std::array<int, 2>;

Key3 sorted3(int a, int b, int c) {
  Key3 k = {a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}
Key2 sorted2(int a, int b) { return a < b ? Key2{a, b} : Key2{b, a}; }

template <class K>
bool contains(const std::vector<K>& sorted, const K& k) {
  return std::binary_search(sorted.begin(), sorted.end(), k);
}

struct BoundaryKeys {
  std::vector<Key3> faces;
  std::vector<Key2> edges;
};

BoundaryKeys boundary_keys(const TetMesh& mesh) {
  BoundaryKeys b;
  const Tris& tris = mesh.boundary_triangles;
  b.faces.reserve(tris.rows());
  b.edges.reserve(3 * tris.rows());
  for (Eigen::Index f = 0; f < tris.rows(); ++f) {
    b.faces.push_back(sorted3(tris(f, 0), tris(f, 1), tris(f, 2)));
    for (int k = 0; k < 3; ++k) b.edges.push_back(sorted2(tris(f, kTriEdge[k][0]), tris(f, kTriEdge[k][1])));
  }
  std::sort(b.faces.begin(), b.faces.end());
  std::sort(b.edges.begin(), b.edges.end());
  b.edges.erase(std::unique(b.edges.begin(), b.edges.end()), b.edges.end());
  return b;
}

int faces_on(const BoundaryKeys& b, const Tets& tets, Eigen::Index t) {
  int n = 0;
  for (const auto& f : kTetFaceOut) n += contains(b.faces, sorted3(tets(t, f[0]), tets(t, f[1]), tets(t, f[2])));
  return n;
}

bool all_edges_on(const BoundaryKeys& b, const Tets& tets, Eigen::Index t) {
  for (const auto& e : kTetEdge)
    if (!contains(b.edges, sorted2(tets(t, e[0]), tets(t, e[1])))) return false;
  return true;
}

}  // namespace

BoundaryTetCounts count_boundary_tets(const TetMesh& mesh) {
  const BoundaryKeys b = boundary_keys(mesh);
  BoundaryTetCounts c;
  for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t) {
    ++c.by_faces[faces_on(b, mesh.tets, t)];
    c.all_edges_on_boundary += all_edges_on(b, mesh.tets, t);
  }
  return c;
}

TetMesh split_tets_with_boundary_faces(const TetMesh& mesh, int min_boundary_faces, bool split_all_edges_on_boundary,
                                       int* split_count) {
  CURVEMESH_VERIFY(min_boundary_faces >= 1 && min_boundary_faces <= 5, Stage::volume, ExitCode::usage,
                   "split_tets_with_boundary_faces: min_boundary_faces=" << min_boundary_faces << " not in 1..5");
  const Eigen::Index nt = mesh.tets.rows(), nv = mesh.vertices.rows();
  CURVEMESH_VERIFY(nt == 0 || (mesh.tets.minCoeff() >= 0 && mesh.tets.maxCoeff() < nv), Stage::volume,
                   ExitCode::meshing, "split_tets_with_boundary_faces: vertex index out of range");
  const bool regions = mesh.tet_region.size() == nt;
  const BoundaryKeys b = boundary_keys(mesh);
  std::vector<char> split(nt, 0);
  Eigen::Index nsplit = 0;
  for (Eigen::Index t = 0; t < nt; ++t) {
    split[t] = faces_on(b, mesh.tets, t) >= min_boundary_faces ||
               (split_all_edges_on_boundary && all_edges_on(b, mesh.tets, t));
    nsplit += split[t];
  }
  if (split_count) *split_count = static_cast<int>(nsplit);
  if (nsplit == 0) return mesh;

  TetMesh out = mesh;
  out.vertices.conservativeResize(nv + nsplit, 3);
  const bool classified = mesh.vertex_on.dim.size() == nv;
  if (classified) {
    out.vertex_on.dim.conservativeResize(nv + nsplit);
    out.vertex_on.entity.conservativeResize(nv + nsplit);
    out.vertex_on.param.conservativeResize(nv + nsplit, 2);
  }
  out.tets.resize(nt + 3 * nsplit, 4);
  if (regions) out.tet_region.resize(nt + 3 * nsplit);
  // Child j of a split tet replaces corner j by the centroid: same orientation, exactly a quarter
  // of the volume, and it keeps face j (opposite corner j). Child 0 takes the parent's row, the
  // others are appended in parent order.
  Eigen::Index next_vertex = nv, next_tet = nt;
  for (Eigen::Index t = 0; t < nt; ++t) {
    out.tets.row(t) = mesh.tets.row(t);
    if (regions) out.tet_region(t) = mesh.tet_region(t);
    if (!split[t]) continue;
    const int c = static_cast<int>(next_vertex++);
    out.vertices.row(c) = 0.25 * (mesh.vertices.row(mesh.tets(t, 0)) + mesh.vertices.row(mesh.tets(t, 1)) +
                                  mesh.vertices.row(mesh.tets(t, 2)) + mesh.vertices.row(mesh.tets(t, 3)));
    if (classified) {
      out.vertex_on.dim(c) = 3;
      out.vertex_on.entity(c) = regions ? mesh.tet_region(t) : 1;
      out.vertex_on.param.row(c).setZero();
    }
    for (int j = 0; j < 4; ++j) {
      const Eigen::Index row = j == 0 ? t : next_tet++;
      out.tets.row(row) = mesh.tets.row(t);
      out.tets(row, j) = c;
      if (regions) out.tet_region(row) = mesh.tet_region(t);
    }
  }
  const Eigen::VectorXd vol = tet_volumes(out.vertices, out.tets);
  for (Eigen::Index t = 0; t < out.tets.rows(); ++t)
    CURVEMESH_VERIFY(vol(t) > 0, Stage::volume, ExitCode::meshing,
                     "split_tets_with_boundary_faces: child tet " << t << " has non-positive volume " << vol(t)
                                                                  << " (degenerate parent)");
  return out;
}

TetMesh split_ridge_edges(const TetMesh& mesh, int* split_count) {
  const Eigen::Index nt = mesh.tets.rows(), nv = mesh.vertices.rows();
  CURVEMESH_VERIFY(nt == 0 || (mesh.tets.minCoeff() >= 0 && mesh.tets.maxCoeff() < nv), Stage::volume,
                   ExitCode::meshing, "split_ridge_edges: vertex index out of range");
  const bool regions = mesh.tet_region.size() == nt;
  const BoundaryKeys b = boundary_keys(mesh);
  // The edge opposite the shared edge of the two boundary faces of each ridge tet.
  std::vector<Key2> marked;
  for (Eigen::Index t = 0; t < nt; ++t) {
    int on[4], n = 0;
    for (int j = 0; j < 4; ++j) {
      const auto& f = kTetFaceOut[j];
      on[j] = contains(b.faces, sorted3(mesh.tets(t, f[0]), mesh.tets(t, f[1]), mesh.tets(t, f[2])));
      n += on[j];
    }
    if (n != 2) continue;
    // Faces j, k on the boundary share the edge of the other two corners; the opposite edge joins
    // corners j and k.
    int c[2], m = 0;
    for (int j = 0; j < 4; ++j)
      if (on[j]) c[m++] = j;
    const Key2 e = sorted2(mesh.tets(t, c[0]), mesh.tets(t, c[1]));
    if (!contains(b.edges, e)) marked.push_back(e);
  }
  std::sort(marked.begin(), marked.end());
  marked.erase(std::unique(marked.begin(), marked.end()), marked.end());
  if (split_count) *split_count = static_cast<int>(marked.size());
  if (marked.empty()) return mesh;

  std::vector<std::array<int, 4>> tets(nt);
  std::vector<int> region(nt, 1);
  for (Eigen::Index t = 0; t < nt; ++t) {
    for (int j = 0; j < 4; ++j) tets[t][j] = mesh.tets(t, j);
    if (regions) region[t] = mesh.tet_region(t);
  }
  std::vector<std::vector<int>> vt(nv + marked.size());
  for (int t = 0; t < static_cast<int>(nt); ++t)
    for (int j = 0; j < 4; ++j) vt[tets[t][j]].push_back(t);
  Points vertices = mesh.vertices;
  vertices.conservativeResize(nv + marked.size(), 3);
  std::vector<int> vregion(marked.size(), 1);
  // Each marked edge is split in turn: every tet (a, b, c, d) around it becomes (m, b, c, d) and
  // (a, m, c, d), both positively oriented halves. Later edges see the updated mesh.
  for (size_t k = 0; k < marked.size(); ++k) {
    const int a = marked[k][0], bv = marked[k][1], m = static_cast<int>(nv + k);
    vertices.row(m) = 0.5 * (mesh.vertices.row(a) + mesh.vertices.row(bv));
    std::vector<int> around;
    for (int t : vt[a])
      if (std::find(tets[t].begin(), tets[t].end(), bv) != tets[t].end()) around.push_back(t);
    CURVEMESH_VERIFY(!around.empty(), Stage::volume, ExitCode::meshing, "split_ridge_edges: lost edge");
    vregion[k] = region[around.front()];
    for (int t : around) {
      const int child = static_cast<int>(tets.size());
      std::array<int, 4> half = tets[t];
      for (int& v : tets[t])
        if (v == bv) v = m;  // t keeps a
      for (int& v : half)
        if (v == a) v = m;  // the new tet keeps b
      tets.push_back(half);
      region.push_back(region[t]);
      auto& lb = vt[bv];
      lb.erase(std::find(lb.begin(), lb.end(), t));
      vt[m].push_back(t);
      for (int v : half) vt[v].push_back(child);
    }
  }
  TetMesh out = mesh;
  out.vertices = vertices;
  out.tets.resize(tets.size(), 4);
  for (size_t t = 0; t < tets.size(); ++t)
    for (int j = 0; j < 4; ++j) out.tets(t, j) = tets[t][j];
  if (regions) out.tet_region = Eigen::Map<const Tags>(region.data(), region.size());
  if (mesh.vertex_on.dim.size() == nv) {
    const Eigen::Index n = out.vertices.rows();
    out.vertex_on.dim.conservativeResize(n);
    out.vertex_on.entity.conservativeResize(n);
    out.vertex_on.param.conservativeResize(n, 2);
    for (size_t k = 0; k < marked.size(); ++k) {
      out.vertex_on.dim(nv + k) = 3;
      out.vertex_on.entity(nv + k) = regions ? vregion[k] : 1;
      out.vertex_on.param.row(nv + k).setZero();
    }
  }
  const Eigen::VectorXd vol = tet_volumes(out.vertices, out.tets);
  for (Eigen::Index t = 0; t < out.tets.rows(); ++t)
    CURVEMESH_VERIFY(vol(t) > 0, Stage::volume, ExitCode::meshing,
                     "split_ridge_edges: tet " << t << " has non-positive volume " << vol(t));
  return out;
}

}  // namespace curvemesh
