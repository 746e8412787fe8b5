// Invariant checks on a SurfaceMesh shared by the surface tests (gtest assertions).
#pragma once
// CGAL before OpenCASCADE (OCCT's Handle() macro breaks CGAL::Handle).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <map>
#include <set>

#include "cad/occt_model.h"
#include "curvemesh/surface/surface.h"

namespace surface_checks {

using namespace curvemesh;

struct Report {
  SurfaceQuality q;
  double volume = 0;  // sum over solids of the enclosed signed volume
  double volume_tolerance = 0;
  double max_centroid_distance = 0;  // chordal error (triangle centroids to their face)
};

/// Asserts the output contract of mesh_surface on `s`; returns the measures.
inline Report check_surface(const SurfaceMesh& s, const CadModel& model, double vol_rel_tol,
                            bool check_self_intersections = true) {
  Report r;
  const OcctModel& m = *model.occt;
  const int nv = int(s.vertices.rows()), nt = int(s.triangles.rows());
  EXPECT_GT(nt, 0);
  EXPECT_EQ(s.triangle_face.size(), nt);
  EXPECT_EQ(s.vertex_on.dim.size(), nv);
  // Tags cover every face; every vertex is used.
  std::set<int> faces(s.triangle_face.data(), s.triangle_face.data() + nt);
  EXPECT_EQ(int(faces.size()), m.faces.Extent());
  EXPECT_EQ(*faces.begin(), 1);
  std::vector<char> used(nv, 0);
  for (int t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) used[s.triangles(t, i)] = 1;
  for (int v = 0; v < nv; ++v) EXPECT_TRUE(used[v]) << "vertex " << v << " unused";
  // Per solid: closed, oriented 2-manifold, enclosed volume.
  for (int solid = 1; solid <= m.solids.Extent(); ++solid) {
    std::map<std::pair<int, int>, int> directed;
    std::vector<std::array<int, 3>> tris;
    for (int t = 0; t < nt; ++t) {
      const auto& fs = m.face_solids[s.triangle_face(t) - 1];
      for (size_t k = 0; k < fs.size(); ++k) {
        if (fs[k] != solid) continue;
        std::array<int, 3> T = {s.triangles(t, 0), s.triangles(t, 1), s.triangles(t, 2)};
        if (k == 1) std::swap(T[1], T[2]);
        tris.push_back(T);
      }
    }
    for (const auto& T : tris)
      for (int i = 0; i < 3; ++i) ++directed[{T[i], T[(i + 1) % 3]}];
    int bad = 0;
    for (const auto& [e, n] : directed) {
      auto it = directed.find({e.second, e.first});
      bad += !(n == 1 && it != directed.end() && it->second == 1);
    }
    EXPECT_EQ(bad, 0) << "solid " << solid << ": edges not shared by exactly 2 consistently oriented triangles";
    double vol = 0;
    for (const auto& T : tris) {
      const Eigen::Vector3d a = s.vertices.row(T[0]), b = s.vertices.row(T[1]), c = s.vertices.row(T[2]);
      vol += a.dot(b.cross(c)) / 6;
    }
    EXPECT_GT(vol, 0) << "solid " << solid << " is inside out";
    r.volume += vol;
    if (check_self_intersections && bad == 0) {
      using K = CGAL::Exact_predicates_inexact_constructions_kernel;
      CGAL::Surface_mesh<K::Point_3> sm;
      std::map<int, CGAL::Surface_mesh<K::Point_3>::Vertex_index> vmap;
      for (const auto& T : tris)
        for (int v : T)
          if (!vmap.count(v)) vmap[v] = sm.add_vertex(K::Point_3(s.vertices(v, 0), s.vertices(v, 1), s.vertices(v, 2)));
      for (const auto& T : tris) sm.add_face(vmap[T[0]], vmap[T[1]], vmap[T[2]]);
      EXPECT_FALSE(CGAL::Polygon_mesh_processing::does_self_intersect(sm)) << "solid " << solid << " self-intersects";
    }
  }
  // Volume: exact up to the chordal error, bounded by (area) x (largest centroid-to-face distance).
  double area = 0;
  for (int t = 0; t < nt; ++t) {
    const Eigen::Vector3d a = s.vertices.row(s.triangles(t, 0)), b = s.vertices.row(s.triangles(t, 1)),
                          c = s.vertices.row(s.triangles(t, 2));
    const double at = 0.5 * (b - a).cross(c - a).norm();
    const Eigen::Vector3d g = (a + b + c) / 3;
    const Eigen::Vector2d* guess = nullptr;
    Eigen::Vector2d uv;
    for (int i = 0; i < 3 && !guess; ++i)
      if (s.vertex_on.dim(s.triangles(t, i)) == 2) uv = s.vertex_on.param.row(s.triangles(t, i)), guess = &uv;
    r.max_centroid_distance = std::max(r.max_centroid_distance, project_to_face(model, s.triangle_face(t), g, guess).distance);
    area += at;
  }
  r.volume_tolerance = std::max(vol_rel_tol * std::abs(model.info.volume), area * r.max_centroid_distance);
  EXPECT_NEAR(r.volume, model.info.volume, r.volume_tolerance);
  // Curve segments: each is a mesh edge, on a valid CAD edge, its vertices on that edge or its ends.
  std::set<std::pair<int, int>> mesh_edges;
  for (int t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) {
      const int a = s.triangles(t, i), b = s.triangles(t, (i + 1) % 3);
      mesh_edges.insert({std::min(a, b), std::max(a, b)});
    }
  for (int k = 0; k < s.curve_segments.rows(); ++k) {
    const int a = s.curve_segments(k, 0), b = s.curve_segments(k, 1), e = s.segment_curve(k);
    EXPECT_TRUE(mesh_edges.count({std::min(a, b), std::max(a, b)})) << "segment " << k << " is not a mesh edge";
    EXPECT_GE(e, 1);
    EXPECT_LE(e, m.edges.Extent());
    for (int v : {a, b}) {
      EXPECT_TRUE(s.vertex_on.dim(v) == 0 || (s.vertex_on.dim(v) == 1 && s.vertex_on.entity(v) == e));
    }
  }
  r.q = surface_quality(s, &model);
  EXPECT_LT(r.q.max_vertex_distance, 1e-9 * model.info.bbox_diagonal);
  EXPECT_GT(r.q.min_angle_deg, 0);
  return r;
}

}  // namespace surface_checks
