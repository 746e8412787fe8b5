#include "curvemesh/curving/order_p_nodes.h"

#include <algorithm>
#include <array>
#include <utility>

#include "curvemesh/bezier/order_p.h"
#include "curvemesh/core/error.h"

namespace curvemesh {
namespace {

// Rank of the interior multi-indices of a face ((α_b, α_c), α ≥ 1) and of a tet ((α_1, α_2, α_3)),
// in increasing lexicographic order; -1 for the others.
std::vector<int> face_ranks(int p) {
  std::vector<int> rank((p + 1) * (p + 1), -1);
  int r = 0;
  for (int i = 1; i <= p - 2; ++i)
    for (int j = 1; i + j <= p - 1; ++j) rank[i * (p + 1) + j] = r++;
  return rank;
}

std::vector<int> interior_ranks(int p) {
  std::vector<int> rank((p + 1) * (p + 1) * (p + 1), -1);
  int r = 0;
  for (int i = 1; i <= p - 3; ++i)
    for (int j = 1; i + j <= p - 2; ++j)
      for (int k = 1; i + j + k <= p - 1; ++k) rank[(i * (p + 1) + j) * (p + 1) + k] = r++;
  return rank;
}

struct NodeNamer {
  const OrderPLayout& layout;
  std::vector<int> face_rank = face_ranks(layout.order), interior_rank = interior_ranks(layout.order);
  int per_face = (layout.order - 1) * (layout.order - 2) / 2;
  int per_tet = (layout.order - 1) * (layout.order - 2) * (layout.order - 3) / 6;

  int face_id(int a, int b, int c) const {
    const Tris& f = layout.faces;
    Eigen::Index lo = 0, hi = f.rows();
    const std::array<int, 3> key{a, b, c};
    while (lo < hi) {
      const Eigen::Index mid = (lo + hi) / 2;
      const std::array<int, 3> m{f(mid, 0), f(mid, 1), f(mid, 2)};
      if (m < key) lo = mid + 1;
      else hi = mid;
    }
    return lo < f.rows() && f(lo, 0) == a && f(lo, 1) == b && f(lo, 2) == c ? static_cast<int>(lo) : -1;
  }

  // Global node of multi-index `alpha` over the corners `v` (4, or 3 for a triangle) of element t
  // (a tet, or -1 for a triangle).
  int operator()(const int* v, int corners, const MultiIndex& alpha, long long t) const {
    const int p = layout.order;
    std::array<std::pair<int, int>, 4> s;  // (vertex, weight) of the support
    int n = 0;
    for (int i = 0; i < corners; ++i)
      if (alpha[i] > 0) s[n++] = {v[i], alpha[i]};
    std::sort(s.begin(), s.begin() + n);
    switch (n) {
      case 1: return s[0].first;
      case 2: {
        const int e = find_edge(layout.edges.edges, s[0].first, s[1].first);
        CURVEMESH_VERIFY(e >= 0, Stage::curving, ExitCode::meshing, "order-p nodes: edge not in the mesh");
        return layout.edge_base + e * (p - 1) + s[1].second - 1;
      }
      case 3: {
        const int f = face_id(s[0].first, s[1].first, s[2].first);
        CURVEMESH_VERIFY(f >= 0, Stage::curving, ExitCode::meshing,
                         "order-p nodes: boundary triangle (" << s[0].first << "," << s[1].first << "," << s[2].first
                                                              << ") is not a face of a tet");
        return layout.face_base + f * per_face + face_rank[s[1].second * (p + 1) + s[2].second];
      }
      default:
        return layout.interior_base + static_cast<int>(t) * per_tet +
               interior_rank[(alpha[1] * (p + 1) + alpha[2]) * (p + 1) + alpha[3]];
    }
  }
};

Tris unique_faces(const Tets& tets) {
  std::vector<std::array<int, 3>> faces;
  faces.reserve(static_cast<size_t>(tets.rows()) * 4);
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> f;
      int n = 0;
      for (int k = 0; k < 4; ++k)
        if (k != skip) f[n++] = tets(t, k);
      std::sort(f.begin(), f.end());
      faces.push_back(f);
    }
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  Tris out(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) out.row(i) << faces[i][0], faces[i][1], faces[i][2];
  return out;
}

}  // namespace

OrderPLayout order_p_layout(const TetMesh& mesh, int order) {
  CURVEMESH_VERIFY(order >= 2 && order <= kMaxOrder, Stage::curving, ExitCode::usage,
                   "order-p nodes: order " << order << " not in 2.." << kMaxOrder);
  OrderPLayout l;
  l.order = order;
  l.num_vertices = static_cast<int>(mesh.vertices.rows());
  l.edges = mesh_edges(mesh.tets, mesh.boundary_triangles);
  if (order >= 3) l.faces = unique_faces(mesh.tets);
  const int p = order;
  l.edge_base = l.num_vertices;
  l.face_base = l.edge_base + static_cast<int>(l.edges.edges.rows()) * (p - 1);
  l.interior_base = l.face_base + static_cast<int>(l.faces.rows()) * (p - 1) * (p - 2) / 2;
  l.num_nodes = l.interior_base + static_cast<int>(mesh.tets.rows()) * (p - 1) * (p - 2) * (p - 3) / 6;
  const NodeNamer name{l};
  const std::vector<MultiIndex> tet = tet_lattice(p), tri = tri_lattice(p);
  l.tet_nodes.resize(mesh.tets.rows(), static_cast<Eigen::Index>(tet.size()));
  for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t)
    for (size_t k = 0; k < tet.size(); ++k) l.tet_nodes(t, k) = name(mesh.tets.row(t).data(), 4, tet[k], t);
  l.tri_nodes.resize(mesh.boundary_triangles.rows(), static_cast<Eigen::Index>(tri.size()));
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (size_t k = 0; k < tri.size(); ++k)
      l.tri_nodes(f, k) = name(mesh.boundary_triangles.row(f).data(), 3, tri[k], -1);
  return l;
}

Points straight_nodes(const TetMesh& mesh, const OrderPLayout& layout) {
  Points x(layout.num_nodes, 3);
  const std::vector<MultiIndex> tet = tet_lattice(layout.order);
  for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t)
    for (size_t k = 0; k < tet.size(); ++k) {
      Eigen::RowVector3d q = Eigen::RowVector3d::Zero();
      for (int i = 0; i < 4; ++i) q += tet[k][i] * mesh.vertices.row(mesh.tets(t, i));
      x.row(layout.tet_nodes(t, k)) = q / layout.order;
    }
  x.topRows(layout.num_vertices) = mesh.vertices;  // exact corners (and vertices no tet uses)
  return x;
}

ElementPoints edge_blend(const std::vector<MultiIndex>& lattice, int p, const ElementPoints& nodes) {
  const int n = static_cast<int>(lattice.size());
  auto find = [&](int i, int j, int m) {  // node of edge ij at t = m / p from corner i
    for (int k = 0; k < n; ++k)
      if (lattice[k][i] == p - m && lattice[k][j] == m) return k;
    return -1;
  };
  // q_ij at t = m / p, m = 1 .. p-1, per edge.
  std::array<std::vector<Eigen::RowVector3d>, 3> q;
  const int ends[3][2] = {{0, 1}, {1, 2}, {0, 2}};
  for (int e = 0; e < 3; ++e) {
    const int i = ends[e][0], j = ends[e][1];
    const Eigen::RowVector3d xi = nodes.row(find(i, j, 0)), xj = nodes.row(find(i, j, p));
    for (int m = 1; m < p; ++m) {
      const double t = double(m) / p;
      q[e].push_back((nodes.row(find(i, j, m)) - ((1 - t) * xi + t * xj)) / (t * (1 - t)));
    }
  }
  auto q_at = [&](int e, double s) {  // Lagrange interpolation through t = m / p
    Eigen::RowVector3d v = Eigen::RowVector3d::Zero();
    for (int m = 1; m < p; ++m) {
      double w = 1;
      for (int l = 1; l < p; ++l)
        if (l != m) w *= (s - double(l) / p) / (double(m - l) / p);
      v += w * q[e][m - 1];
    }
    return v;
  };
  ElementPoints out = nodes;
  Eigen::RowVector3d corner[3];
  for (int i = 0; i < 3; ++i) corner[i] = nodes.row(find(i, (i + 1) % 3, 0));
  for (int k = 0; k < n; ++k) {
    if (!(lattice[k][0] > 0 && lattice[k][1] > 0 && lattice[k][2] > 0)) continue;
    const double l[3] = {double(lattice[k][0]) / p, double(lattice[k][1]) / p, double(lattice[k][2]) / p};
    Eigen::RowVector3d x = l[0] * corner[0] + l[1] * corner[1] + l[2] * corner[2];
    for (int e = 0; e < 3; ++e) {
      const int i = ends[e][0], j = ends[e][1];
      x += l[i] * l[j] * q_at(e, (1 + l[j] - l[i]) / 2);
    }
    out.row(k) = x;
  }
  return out;
}

void classify_order_p_nodes(const TetMesh& mesh, const OrderPLayout& layout, Tags* dim, Tags* entity) {
  const int n = layout.num_nodes, nv = layout.num_vertices, p = layout.order;
  *dim = Tags::Constant(n, 3);
  *entity = Tags::Zero(n);
  const bool regions = mesh.tet_region.size() == mesh.tets.rows();
  for (Eigen::Index t = mesh.tets.rows() - 1; t >= 0; --t)
    for (Eigen::Index k = 0; k < layout.tet_nodes.cols(); ++k) (*entity)(layout.tet_nodes(t, k)) = regions ? mesh.tet_region(t) : 1;
  const bool faces = mesh.boundary_face.size() == mesh.boundary_triangles.rows();
  for (Eigen::Index f = mesh.boundary_triangles.rows() - 1; f >= 0; --f)
    for (Eigen::Index k = 3; k < layout.tri_nodes.cols(); ++k) {
      (*dim)(layout.tri_nodes(f, k)) = 2;
      (*entity)(layout.tri_nodes(f, k)) = faces ? mesh.boundary_face(f) : 0;
    }
  for (Eigen::Index s = 0; s < mesh.curve_segments.rows(); ++s) {
    const int e = find_edge(layout.edges.edges, mesh.curve_segments(s, 0), mesh.curve_segments(s, 1));
    if (e < 0) continue;
    for (int k = 0; k < p - 1; ++k) {
      (*dim)(layout.edge_base + e * (p - 1) + k) = 1;
      (*entity)(layout.edge_base + e * (p - 1) + k) =
          mesh.segment_curve.size() == mesh.curve_segments.rows() ? mesh.segment_curve(s) : 0;
    }
  }
  if (mesh.vertex_on.dim.size() == nv && mesh.vertex_on.entity.size() == nv) {
    dim->head(nv) = mesh.vertex_on.dim;
    entity->head(nv) = mesh.vertex_on.entity;
  }
}

}  // namespace curvemesh
