#include "curvemesh/curving/control_net.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh {
namespace {

// Reference positions of the 10 nodes of the unit tet (corners, then edge midpoints).
Eigen::Matrix<double, 10, 3> reference_nodes() {
  Eigen::Matrix<double, 10, 3> x;
  x.row(0) << 0, 0, 0;
  x.row(1) << 1, 0, 0;
  x.row(2) << 0, 1, 0;
  x.row(3) << 0, 0, 1;
  for (int k = 0; k < 6; ++k) x.row(4 + k) = 0.5 * (x.row(kTetEdge[k][0]) + x.row(kTetEdge[k][1]));
  return x;
}

// The three octahedron diagonals join the mid-nodes of opposite edges.
constexpr int kDiagonal[3][2] = {{4, 8}, {5, 7}, {6, 9}};

int opposite_node(int n) {
  for (const auto& d : kDiagonal) {
    if (d[0] == n) return d[1];
    if (d[1] == n) return d[0];
  }
  return -1;
}

}  // namespace

// A triangle mesh alone (no tets: a surface or a 2D domain): the edges of its triangles.
MeshEdges triangle_mesh_edges(const Tris& tris) {
  std::vector<std::pair<int, int>> unique;
  for (Eigen::Index f = 0; f < tris.rows(); ++f)
    for (const auto& e : kTriEdge) unique.emplace_back(std::minmax(tris(f, e[0]), tris(f, e[1])));
  std::sort(unique.begin(), unique.end());
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
  MeshEdges out;
  out.edges.resize(static_cast<Eigen::Index>(unique.size()), 2);
  for (size_t e = 0; e < unique.size(); ++e) out.edges.row(static_cast<Eigen::Index>(e)) << unique[e].first, unique[e].second;
  out.tet_edges.resize(0, 6);
  out.tri_edges.resize(tris.rows(), 3);
  for (Eigen::Index f = 0; f < tris.rows(); ++f)
    for (int k = 0; k < 3; ++k) out.tri_edges(f, k) = find_edge(out.edges, tris(f, kTriEdge[k][0]), tris(f, kTriEdge[k][1]));
  return out;
}

MeshEdges mesh_edges(const Tets& tets, const Tris& tris) {
  if (tets.rows() == 0) return triangle_mesh_edges(tris);
  // Bucket the 6 #T edge slots by their smaller vertex (counting sort), then sort each small bucket
  // by the larger vertex: O(#T) instead of one global sort, same lexicographic numbering.
  const Eigen::Index nt = tets.rows();
  const int nv = nt > 0 ? tets.maxCoeff() + 1 : 0;
  std::vector<int> start(static_cast<size_t>(nv) + 1, 0);
  for (Eigen::Index t = 0; t < nt; ++t)
    for (int k = 0; k < 6; ++k) ++start[std::min(tets(t, kTetEdge[k][0]), tets(t, kTetEdge[k][1])) + 1];
  for (int v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<std::pair<int, int>> slots(static_cast<size_t>(nt) * 6);  // (larger vertex, slot)
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (Eigen::Index t = 0; t < nt; ++t)
      for (int k = 0; k < 6; ++k) {
        const int a = tets(t, kTetEdge[k][0]), b = tets(t, kTetEdge[k][1]);
        slots[fill[std::min(a, b)]++] = {std::max(a, b), static_cast<int>(6 * t + k)};
      }
  }
  MeshEdges out;
  out.tet_edges.resize(nt, 6);
  std::vector<std::pair<int, int>> unique;  // (a, b)
  unique.reserve(slots.size() / 5 + 1);
  for (int a = 0; a < nv; ++a) {
    std::sort(slots.begin() + start[a], slots.begin() + start[a + 1]);
    for (int i = start[a]; i < start[a + 1]; ++i) {
      if (i == start[a] || slots[i].first != slots[i - 1].first) unique.emplace_back(a, slots[i].first);
      out.tet_edges(slots[i].second / 6, slots[i].second % 6) = static_cast<int>(unique.size() - 1);
    }
  }
  slots.clear();
  slots.shrink_to_fit();
  out.edges.resize(static_cast<Eigen::Index>(unique.size()), 2);
  for (size_t e = 0; e < unique.size(); ++e) {
    out.edges(e, 0) = unique[e].first;
    out.edges(e, 1) = unique[e].second;
  }
  out.tri_edges.resize(tris.rows(), 3);
  for (Eigen::Index f = 0; f < tris.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = tris(f, kTriEdge[k][0]), b = tris(f, kTriEdge[k][1]);
      const int e = find_edge(out.edges, a, b);
      CURVEMESH_VERIFY(e >= 0, Stage::curving, ExitCode::meshing,
                       "boundary triangle " << f << " has edge (" << a << "," << b << ") that no tet uses");
      out.tri_edges(f, k) = e;
    }
  return out;
}

int find_edge(const Segments& edges, int a, int b) {
  if (a > b) std::swap(a, b);
  Eigen::Index lo = 0, hi = edges.rows();
  while (lo < hi) {
    const Eigen::Index mid = (lo + hi) / 2;
    if (edges(mid, 0) < a || (edges(mid, 0) == a && edges(mid, 1) < b)) lo = mid + 1;
    else hi = mid;
  }
  return (lo < edges.rows() && edges(lo, 0) == a && edges(lo, 1) == b) ? static_cast<int>(lo) : -1;
}

Points bezier_from_lagrange(const Points& lagrange_nodes, const Segments& edges) {
  Points out = lagrange_nodes;
  const Eigen::Index nv = lagrange_nodes.rows() - edges.rows();
  for (Eigen::Index e = 0; e < edges.rows(); ++e)
    out.row(nv + e) = bezier_from_lagrange(lagrange_nodes.row(edges(e, 0)), lagrange_nodes.row(edges(e, 1)),
                                           lagrange_nodes.row(nv + e));
  return out;
}

Points lagrange_from_bezier(const Points& control_points, const Segments& edges) {
  Points out = control_points;
  const Eigen::Index nv = control_points.rows() - edges.rows();
  for (Eigen::Index e = 0; e < edges.rows(); ++e)
    out.row(nv + e) = lagrange_from_bezier(control_points.row(edges(e, 0)), control_points.row(edges(e, 1)),
                                           control_points.row(nv + e));
  return out;
}

Points straight_control_points(const Points& vertices, const Segments& edges) {
  Points out(vertices.rows() + edges.rows(), 3);
  out.topRows(vertices.rows()) = vertices;
  for (Eigen::Index e = 0; e < edges.rows(); ++e)
    out.row(vertices.rows() + e) = 0.5 * (vertices.row(edges(e, 0)) + vertices.row(edges(e, 1)));
  return out;
}

Eigen::Matrix<int, 8, 4, Eigen::RowMajor> local_sub_tets(int diagonal) {
  Eigen::Matrix<int, 8, 4, Eigen::RowMajor> s;
  // Corner tet at corner i: (i, m_ij, m_ik, m_il).
  for (int i = 0; i < 4; ++i) {
    int r = 1;
    s(i, 0) = i;
    for (int j = 0; j < 4; ++j)
      if (j != i) s(i, r++) = tet_edge_node(i, j);
  }
  // Octahedron: 4 tets around the diagonal (a, b); the equator c0 c1 c2 c3 is a cycle of
  // mid-nodes where consecutive ones are adjacent (not opposite).
  const int a = kDiagonal[diagonal][0], b = kDiagonal[diagonal][1];
  int c[4] = {-1, -1, -1, -1};
  int n = 0;
  for (int k = 4; k < 10 && n < 1; ++k)
    if (k != a && k != b) c[n++] = k;
  for (int k = 4; k < 10; ++k)
    if (k != a && k != b && k != c[0] && k != opposite_node(c[0])) { c[1] = k; break; }
  c[2] = opposite_node(c[0]);
  c[3] = opposite_node(c[1]);
  for (int k = 0; k < 4; ++k) {
    s(4 + k, 0) = a;
    s(4 + k, 1) = b;
    s(4 + k, 2) = c[k];
    s(4 + k, 3) = c[(k + 1) % 4];
  }
  const Eigen::Matrix<double, 10, 3> x = reference_nodes();
  for (int r = 0; r < 8; ++r)
    if (tet_volume(x.row(s(r, 0)), x.row(s(r, 1)), x.row(s(r, 2)), x.row(s(r, 3))) < 0) std::swap(s(r, 2), s(r, 3));
  return s;
}

Eigen::Matrix<int, 4, 3, Eigen::RowMajor> local_sub_tris() {
  Eigen::Matrix<int, 4, 3, Eigen::RowMajor> s;
  s << 0, 3, 5,  //
      3, 1, 4,   //
      5, 4, 2,   //
      3, 4, 5;
  return s;
}

namespace {

ControlNet build_with_edges(const TetMesh& mesh, MeshEdges edges, const Points& control_points, int threads) {
  ControlNet net;
  net.num_vertices = static_cast<int>(mesh.vertices.rows());
  net.edges = std::move(edges);
  CURVEMESH_VERIFY(control_points.rows() == net.num_nodes(), Stage::curving, ExitCode::curving,
                   "control net: " << control_points.rows() << " control points for " << net.num_nodes() << " nodes");
  const Eigen::Index nt = mesh.tets.rows(), nf = mesh.boundary_triangles.rows();
  net.tet_nodes.resize(nt, 10);
  net.sub_tets.resize(8 * nt, 4);
  const Eigen::Matrix<int, 8, 4, Eigen::RowMajor> local[3] = {local_sub_tets(0), local_sub_tets(1), local_sub_tets(2)};
  parallel_for(nt, threads, [&](long long begin, long long end) {
  for (Eigen::Index t = begin; t < end; ++t) {
    for (int k = 0; k < 4; ++k) net.tet_nodes(t, k) = mesh.tets(t, k);
    for (int k = 0; k < 6; ++k) net.tet_nodes(t, 4 + k) = net.num_vertices + net.edges.tet_edges(t, k);
    int best = 0;
    double best_length = 0;
    for (int d = 0; d < 3; ++d) {
      const double l = (control_points.row(net.tet_nodes(t, kDiagonal[d][0])) -
                        control_points.row(net.tet_nodes(t, kDiagonal[d][1]))).squaredNorm();
      if (d == 0 || l < best_length) { best = d; best_length = l; }
    }
    for (int r = 0; r < 8; ++r)
      for (int c = 0; c < 4; ++c) net.sub_tets(8 * t + r, c) = net.tet_nodes(t, local[best](r, c));
  }
  }, 1024);
  net.tri_nodes.resize(nf, 6);
  net.sub_tris.resize(4 * nf, 3);
  const auto ltri = local_sub_tris();
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) net.tri_nodes(f, k) = mesh.boundary_triangles(f, k);
    for (int k = 0; k < 3; ++k) net.tri_nodes(f, 3 + k) = net.num_vertices + net.edges.tri_edges(f, k);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 3; ++c) net.sub_tris(4 * f + r, c) = net.tri_nodes(f, ltri(r, c));
  }
  return net;
}

}  // namespace

ControlNet build_control_net(const TetMesh& mesh, const Points& control_points, int threads) {
  return build_with_edges(mesh, mesh_edges(mesh.tets, mesh.boundary_triangles), control_points, threads);
}

ControlNet build_control_net(const TetMesh& mesh, int threads) {
  MeshEdges e = mesh_edges(mesh.tets, mesh.boundary_triangles);
  const Points straight = straight_control_points(mesh.vertices, e.edges);
  return build_with_edges(mesh, std::move(e), straight, threads);
}

}  // namespace curvemesh
