// split_tets_with_boundary_faces() and count_boundary_tets(): exact counts, exact volumes (dyadic
// coordinates make the centroid and the quarter volumes exact), unchanged boundary, orientation,
// and mesh_volume's default split (no tet left with 2+ boundary faces or all edges on the boundary).
#include <gtest/gtest.h>

#include <cmath>

#include "curvemesh/core/error.h"
#include "curvemesh/volume/volume.h"
#include "test_volume_boxes.h"

namespace curvemesh {
namespace {

Log quiet() {
  Log log;
  log.level = LogLevel::quiet;
  return log;
}

// One tet alone: its 4 faces are the boundary.
TetMesh single_tet() {
  TetMesh m;
  m.vertices.resize(4, 3);
  m.vertices << 0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, 2;
  m.tets.resize(1, 4);
  m.tets << 0, 1, 2, 3;
  m.tet_region = Tags::Constant(1, 7);
  m.boundary_triangles = boundary_faces(m.tets);
  m.boundary_face = Tags::Ones(4);
  m.vertex_on.dim = Tags::Constant(4, 0);
  m.vertex_on.entity = Tags::Ones(4);
  m.vertex_on.param = Params::Zero(4, 2);
  return m;
}

TEST(VolumeSplit, SingleTetBecomesFourQuarters) {
  const TetMesh m = single_tet();
  const BoundaryTetCounts before = count_boundary_tets(m);
  EXPECT_EQ(before.by_faces[4], 1);
  EXPECT_EQ(before.all_edges_on_boundary, 1);
  int split = -1;
  const TetMesh s = split_tets_with_boundary_faces(m, 2, true, &split);
  EXPECT_EQ(split, 1);
  ASSERT_EQ(s.tets.rows(), 4);
  ASSERT_EQ(s.vertices.rows(), 5);
  EXPECT_EQ(s.vertices.topRows(4), m.vertices);
  EXPECT_EQ(s.vertices.row(4), Eigen::RowVector3d(0.5, 0.5, 0.5));
  EXPECT_EQ(s.vertex_on.dim(4), 3);
  EXPECT_EQ(s.vertex_on.entity(4), 7);
  EXPECT_TRUE((s.tet_region.array() == 7).all());
  const Eigen::VectorXd vol = tet_volumes(s.vertices, s.tets);
  const double parent = tet_volumes(m.vertices, m.tets)(0);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(vol(t), parent / 4) << "child " << t;  // exact
  EXPECT_EQ(boundary_faces(s.tets, s.tet_region), canonical_triangles(m.boundary_triangles));
  const BoundaryTetCounts after = count_boundary_tets(s);
  EXPECT_EQ(after.by_faces[1], 4);  // each child keeps exactly one original face
  EXPECT_EQ(after.all_edges_on_boundary, 0);
}

TEST(VolumeSplit, NothingToSplitReturnsTheInput) {
  const TetMesh m = single_tet();
  int split = -1;
  // Only the all-edges rule (5 faces is impossible), and that rule off: nothing qualifies.
  const TetMesh s = split_tets_with_boundary_faces(m, 5, false, &split);
  EXPECT_EQ(split, 0);
  EXPECT_EQ(s.tets, m.tets);
  EXPECT_EQ(s.vertices, m.vertices);
}

TEST(VolumeSplit, BadThresholdThrows) {
  EXPECT_THROW(split_tets_with_boundary_faces(single_tet(), 0), Error);
  EXPECT_THROW(split_tets_with_boundary_faces(single_tet(), 6), Error);
}

struct Pair {
  TetMesh unsplit, split;
  SurfaceMesh surface;
};

// A refined cube meshed twice by mesh_volume: without and with the (default) split.
Pair cube_pair(int k, double max_volume) {
  Pair p;
  p.surface = test::unit_cube(k);
  const std::vector<std::vector<int>> solids(6, {1});
  VolumeOptions o;
  o.max_volume = max_volume;
  o.split_boundary_tets = false;
  p.unsplit = mesh_volume(p.surface, solids, o, quiet());
  o.split_boundary_tets = true;
  p.split = mesh_volume(p.surface, solids, o, quiet());
  return p;
}

TEST(VolumeSplit, MeshVolumeSplitsRidgeTetsByDefault) {
  EXPECT_TRUE(VolumeOptions{}.split_boundary_tets);
  const Pair p = cube_pair(4, 0.002);
  const TetMesh& a = p.unsplit;
  const TetMesh& b = p.split;
  const BoundaryTetCounts ca = count_boundary_tets(a), cb = count_boundary_tets(b);
  const long long to_split = ca.by_faces[2] + ca.by_faces[3] + ca.by_faces[4];
  ASSERT_GT(to_split, 0);  // a cube's edges and corners always have such tets
  // mesh_volume = ridge edge splits, then centroid splits of what still has 2+ boundary faces.
  int ridges = 0, centroids = 0;
  const TetMesh r = split_ridge_edges(a, &ridges);
  const TetMesh c = split_tets_with_boundary_faces(r, 2, true, &centroids);
  EXPECT_GT(ridges, 0);
  EXPECT_EQ(b.tets, c.tets);
  EXPECT_EQ(b.vertices, c.vertices);
  EXPECT_EQ(b.vertices.rows(), a.vertices.rows() + ridges + centroids);
  EXPECT_EQ(b.vertices.topRows(a.vertices.rows()), a.vertices);
  EXPECT_EQ(cb.by_faces[2] + cb.by_faces[3] + cb.by_faces[4], 0);
  EXPECT_EQ(cb.all_edges_on_boundary, 0);
  // Each split tet with f boundary faces gives f children with one face: the count of boundary
  // faces held by tets is unchanged.
  long long faces_a = 0, faces_b = 0;
  for (int f = 1; f <= 4; ++f) faces_a += f * ca.by_faces[f], faces_b += f * cb.by_faces[f];
  EXPECT_EQ(faces_a, faces_b);
  EXPECT_EQ(faces_b, p.surface.triangles.rows());
  // Boundary, orientation, volume.
  EXPECT_EQ(b.boundary_triangles, a.boundary_triangles);
  EXPECT_EQ(boundary_faces(b.tets, b.tet_region), canonical_triangles(p.surface.triangles));
  const Eigen::VectorXd vb = tet_volumes(b.vertices, b.tets);
  EXPECT_GT(vb.minCoeff(), 0.0);
  EXPECT_NEAR(vb.sum(), 1.0, 1e-12);
  EXPECT_NEAR(vb.sum(), tet_volumes(a.vertices, a.tets).sum(), 1e-13);
  for (Eigen::Index v = a.vertices.rows(); v < b.vertices.rows(); ++v) {
    EXPECT_EQ(b.vertex_on.dim(v), 3);
    EXPECT_EQ(b.vertex_on.entity(v), 1);
  }
  // Deterministic.
  const Pair q = cube_pair(4, 0.002);
  EXPECT_EQ(q.split.tets, b.tets);
  EXPECT_EQ(q.split.vertices, b.vertices);
}

TEST(VolumeSplit, RidgeEdgesAreHalved) {
  const Pair p = cube_pair(3, 0.01);
  const TetMesh& a = p.unsplit;
  int n = 0;
  const TetMesh r = split_ridge_edges(a, &n);
  ASSERT_GT(n, 0);
  const Eigen::Index nv = a.vertices.rows();
  ASSERT_EQ(r.vertices.rows(), nv + n);
  EXPECT_EQ(r.vertices.topRows(nv), a.vertices);
  EXPECT_GE(r.tets.rows(), a.tets.rows() + n);  // each split edge cuts at least one tet in two
  EXPECT_EQ(r.boundary_triangles, a.boundary_triangles);
  EXPECT_EQ(boundary_faces(r.tets, r.tet_region), canonical_triangles(p.surface.triangles));
  const Eigen::VectorXd v = tet_volumes(r.vertices, r.tets);
  EXPECT_GT(v.minCoeff(), 0.0);
  EXPECT_NEAR(v.sum(), 1.0, 1e-12);
  // New vertices: midpoints of interior edges, so strictly inside the cube, dim 3.
  for (Eigen::Index k = nv; k < r.vertices.rows(); ++k) {
    EXPECT_EQ(r.vertex_on.dim(k), 3);
    EXPECT_TRUE((r.vertices.row(k).array() > 0).all() && (r.vertices.row(k).array() < 1).all()) << k;
  }
  // No ridge tet with an interior opposite edge is left: splitting again does nothing.
  int again = -1;
  split_ridge_edges(r, &again);
  EXPECT_EQ(again, 0);
  // Each boundary face still belongs to one tet: the face count held by tets is unchanged.
  const BoundaryTetCounts cr = count_boundary_tets(r);
  long long faces = 0;
  for (int f = 1; f <= 4; ++f) faces += f * cr.by_faces[f];
  EXPECT_EQ(faces, p.surface.triangles.rows());
}

TEST(VolumeSplit, ChildrenAreQuartersOfTheirParent) {
  const Pair p = cube_pair(3, 0.01);
  const TetMesh& a = p.unsplit;
  int n = 0;
  const TetMesh b = split_tets_with_boundary_faces(a, 2, true, &n);
  ASSERT_GT(n, 0);
  const Eigen::VectorXd va = tet_volumes(a.vertices, a.tets), vb = tet_volumes(b.vertices, b.tets);
  Eigen::Index next = a.tets.rows(), nv = a.vertices.rows();
  for (Eigen::Index t = 0; t < a.tets.rows(); ++t) {
    if ((b.tets.row(t).array() < nv).all()) {
      EXPECT_EQ(b.tets.row(t), a.tets.row(t));
      continue;
    }
    double sum = vb(t);
    for (int j = 1; j < 4; ++j) sum += vb(next++);
    EXPECT_NEAR(sum, va(t), 1e-14 * va(t));
    EXPECT_NEAR(vb(t), va(t) / 4, 1e-12 * va(t));
  }
  EXPECT_EQ(next, b.tets.rows());
}

}  // namespace
}  // namespace curvemesh
