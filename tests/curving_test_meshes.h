// Small structured tet meshes for the curving tests (no CAD): a grid of n^3 cells, each split into
// 6 Kuhn tets, optionally with cells removed and the vertices moved by a map.
#pragma once

#include <algorithm>
#include <cmath>
#include <array>
#include <functional>
#include <map>
#include <vector>

#include <Eigen/Geometry>

#include "curvemesh/core/mesh.h"
#include "curvemesh/curving/curving.h"  // BoundaryTargets

namespace curvemesh::test {

/// Cells (i, j, k) in [0, n)^3 for which keep(i, j, k) is true, vertices at map(grid point / n).
/// Boundary triangles are the tet faces used once, oriented outwards, tagged by face_tag(centroid
/// in grid coordinates / n).
inline TetMesh structured_mesh(int n, const std::function<bool(int, int, int)>& keep,
                               const std::function<Eigen::RowVector3d(const Eigen::RowVector3d&)>& map,
                               const std::function<int(const Eigen::RowVector3d&)>& face_tag) {
  const int nv = n + 1;
  auto vid = [&](int i, int j, int k) { return (k * nv + j) * nv + i; };
  Points grid(nv * nv * nv, 3);
  for (int k = 0; k < nv; ++k)
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nv; ++i) grid.row(vid(i, j, k)) << double(i) / n, double(j) / n, double(k) / n;
  std::vector<std::array<int, 4>> tets;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if (!keep(i, j, k)) continue;
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          std::array<int, 4> t;
          t[0] = vid(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = vid(c[0], c[1], c[2]);
          }
          const Eigen::RowVector3d a = grid.row(t[0]);
          if ((grid.row(t[1]) - a).cross(grid.row(t[2]) - a).dot(grid.row(t[3]) - a) < 0) std::swap(t[2], t[3]);
          tets.push_back(t);
        }
      }
  // Compact the used vertices.
  std::vector<int> remap(grid.rows(), -1);
  int used = 0;
  for (const auto& t : tets)
    for (int v : t)
      if (remap[v] < 0) remap[v] = used++;
  TetMesh mesh;
  Points param(used, 3);
  mesh.vertices.resize(used, 3);
  for (Eigen::Index v = 0; v < grid.rows(); ++v)
    if (remap[v] >= 0) {
      param.row(remap[v]) = grid.row(v);
      mesh.vertices.row(remap[v]) = map(grid.row(v));
    }
  mesh.tets.resize(static_cast<Eigen::Index>(tets.size()), 4);
  for (size_t t = 0; t < tets.size(); ++t)
    for (int c = 0; c < 4; ++c) mesh.tets(t, c) = remap[tets[t][c]];
  mesh.tet_region = Tags::Ones(mesh.tets.rows());
  // Faces used once; face opposite corner c of a positive tet, oriented outwards.
  const int opp[4][3] = {{1, 3, 2}, {0, 2, 3}, {0, 3, 1}, {0, 1, 2}};
  std::map<std::array<int, 3>, std::pair<int, std::array<int, 3>>> faces;
  for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t)
    for (const auto& o : opp) {
      std::array<int, 3> f = {mesh.tets(t, o[0]), mesh.tets(t, o[1]), mesh.tets(t, o[2])};
      std::array<int, 3> key = f;
      std::sort(key.begin(), key.end());
      auto& entry = faces[key];
      ++entry.first;
      entry.second = f;
    }
  std::vector<std::array<int, 3>> boundary;
  for (const auto& [key, entry] : faces)
    if (entry.first == 1) boundary.push_back(entry.second);
  mesh.boundary_triangles.resize(static_cast<Eigen::Index>(boundary.size()), 3);
  mesh.boundary_face.resize(static_cast<Eigen::Index>(boundary.size()));
  mesh.vertex_on.dim = Tags::Constant(used, 3);
  mesh.vertex_on.entity = Tags::Ones(used);
  mesh.vertex_on.param = Params::Zero(used, 2);
  for (size_t f = 0; f < boundary.size(); ++f) {
    Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
    for (int c = 0; c < 3; ++c) {
      mesh.boundary_triangles(f, c) = boundary[f][c];
      centroid += param.row(boundary[f][c]) / 3.0;
    }
    mesh.boundary_face(f) = face_tag(centroid);
    for (int c = 0; c < 3; ++c) {
      mesh.vertex_on.dim(boundary[f][c]) = 2;
      mesh.vertex_on.entity(boundary[f][c]) = mesh.boundary_face(f);
    }
  }
  return mesh;
}

/// The unit cube [0,1]^3 as n^3 cells (6 n^3 tets), boundary faces tagged 1.
inline TetMesh cube_mesh(int n) {
  return structured_mesh(
      n, [](int, int, int) { return true; }, [](const Eigen::RowVector3d& p) { return p; },
      [](const Eigen::RowVector3d&) { return 1; });
}


// A box [-1,1]^3 with a spherical void of radius `radius`: n^3 grid cells minus the central
// (n/3)^3 block, the hole's cube mapped onto the sphere with layers graded by `grading`
// (layer thickness grows like w^grading away from the sphere). Inner faces tagged 2, outer 1.
inline TetMesh sphere_in_box(int n, double radius, double grading) {
  const int lo = n / 3, hi = n - n / 3;
  const double a = double(lo) / n;  // inner cube in [0,1] grid coordinates: [a, 1-a]
  return structured_mesh(
      n, [=](int i, int j, int k) { return !(i >= lo && i < hi && j >= lo && j < hi && k >= lo && k < hi); },
      [=](const Eigen::RowVector3d& p) -> Eigen::RowVector3d {
        const Eigen::RowVector3d q = 2 * p - Eigen::RowVector3d::Ones();
        const double s = q.cwiseAbs().maxCoeff();
        const double s0 = 1 - 2 * a;
        const double w = (s - s0) / (1 - s0);
        const Eigen::RowVector3d d = q.normalized();
        return radius * d + std::pow(std::max(w, 0.0), grading) * (q / s - radius * d);
      },
      [=](const Eigen::RowVector3d& c) { return (c - Eigen::RowVector3d::Constant(0.5)).cwiseAbs().maxCoeff() < 0.45 ? 2 : 1; });
}

/// A box [-1,1]^3 with a cylindrical hole of radius `radius` along z (through the box), built as
/// sphere_in_box but in the xy plane. Faces: 1 outer, 2 the hole.
inline TetMesh cylinder_in_box(int n, double radius, double grading) {
  const int lo = n / 3, hi = n - n / 3;
  const double a = double(lo) / n;
  return structured_mesh(
      n, [=](int i, int j, int) { return !(i >= lo && i < hi && j >= lo && j < hi); },
      [=](const Eigen::RowVector3d& p) -> Eigen::RowVector3d {
        const Eigen::RowVector3d q = 2 * p - Eigen::RowVector3d::Ones();
        const Eigen::Vector2d qxy(q.x(), q.y());
        const double s = qxy.cwiseAbs().maxCoeff();
        const double s0 = 1 - 2 * a;
        const double w = (s - s0) / (1 - s0);
        const Eigen::Vector2d d = qxy.normalized();
        const Eigen::Vector2d xy = radius * d + std::pow(std::max(w, 0.0), grading) * (qxy / s - radius * d);
        return Eigen::RowVector3d(xy.x(), xy.y(), q.z());
      },
      [=](const Eigen::RowVector3d& c) {
        const double s = std::max(std::abs(c.x() - 0.5), std::abs(c.y() - 0.5));
        return (s < 0.5 - a + 1e-9 && std::abs(c.z() - 0.5) < 0.5 - 1e-9) ? 2 : 1;
      });
}

}  // namespace curvemesh::test

namespace curvemesh::test {

/// det J of the P2 Lagrange map of tet `t` at barycentric λ (an independent evaluation from the
/// Lagrange shape functions, not from the Bézier form).
inline double p2_det_jacobian(const QuadraticTetMesh& m, Eigen::Index t, const Eigen::Vector4d& l) {
  // dN/dλ_i for the 10 nodes.
  Eigen::Matrix<double, 10, 4> dn = Eigen::Matrix<double, 10, 4>::Zero();
  for (int i = 0; i < 4; ++i) dn(i, i) = 4 * l(i) - 1;
  for (int k = 0; k < 6; ++k) {
    const int a = kTetEdge[k][0], b = kTetEdge[k][1];
    dn(4 + k, a) = 4 * l(b);
    dn(4 + k, b) = 4 * l(a);
  }
  Eigen::Matrix3d j;
  for (int c = 0; c < 3; ++c) {
    Eigen::RowVector3d col = Eigen::RowVector3d::Zero();
    for (int n = 0; n < 10; ++n) col += (dn(n, c + 1) - dn(n, 0)) * m.nodes.row(m.tets(t, n));
    j.col(c) = col.transpose();
  }
  return j.determinant();
}

/// Number of tets with det J <= 0 at some point of the order-`k` barycentric lattice
/// ((k+1)(k+2)(k+3)/6 points per tet; k = 10 gives 286).
inline int count_inverted_by_sampling(const QuadraticTetMesh& m, int k = 10) {
  int bad = 0;
  for (Eigen::Index t = 0; t < m.tets.rows(); ++t) {
    bool inverted = false;
    for (int a = 0; a <= k && !inverted; ++a)
      for (int b = 0; a + b <= k && !inverted; ++b)
        for (int c = 0; a + b + c <= k && !inverted; ++c) {
          const Eigen::Vector4d l(k - a - b - c, a, b, c);
          if (p2_det_jacobian(m, t, l / k) <= 0) inverted = true;
        }
    bad += inverted ? 1 : 0;
  }
  return bad;
}

/// Targets for the unique edges (a, b) of the boundary triangles f with keep(f, a, b): mid-node
/// target(straight midpoint), tagged dim 2, CAD face `face`.
inline BoundaryTargets boundary_edge_targets(
    const TetMesh& mesh, int face, const std::function<bool(Eigen::Index, int, int)>& keep,
    const std::function<Eigen::RowVector3d(const Eigen::RowVector3d&)>& target) {
  std::vector<std::array<int, 2>> edges;
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.boundary_triangles(f, kTriEdge[k][0]), b = mesh.boundary_triangles(f, kTriEdge[k][1]);
      if (keep(f, a, b)) edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  BoundaryTargets t;
  t.edges.resize(edges.size(), 2);
  t.midpoints.resize(edges.size(), 3);
  t.dim = Tags::Constant(edges.size(), 2);
  t.entity = Tags::Constant(edges.size(), face);
  for (size_t e = 0; e < edges.size(); ++e) {
    t.edges.row(e) << edges[e][0], edges[e][1];
    t.midpoints.row(e) = target(0.5 * (mesh.vertices.row(edges[e][0]) + mesh.vertices.row(edges[e][1])));
  }
  return t;
}

/// Targets for the edges of the top face z = 1 of the unit cube: mid-nodes pushed down (into the
/// solid) by amplitude · sin(pi x) · sin(pi y), tagged CAD face 1.
inline BoundaryTargets top_face_bulge_targets(const TetMesh& mesh, double amplitude) {
  constexpr double kPi = 3.14159265358979323846;
  return boundary_edge_targets(
      mesh, 1,
      [&](Eigen::Index, int a, int b) { return mesh.vertices(a, 2) >= 1 - 1e-12 && mesh.vertices(b, 2) >= 1 - 1e-12; },
      [&](const Eigen::RowVector3d& mid) {
        Eigen::RowVector3d m = mid;
        m.z() -= amplitude * std::sin(kPi * m.x()) * std::sin(kPi * m.y());
        return m;
      });
}

}  // namespace curvemesh::test
