// mesh_volume() on hand-built box surfaces: volumes, exact boundary preservation, regions,
// cavities, failure modes (self-intersection, open or inverted surfaces) and determinism.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>

#include "curvemesh/core/error.h"
#include "curvemesh/core/log.h"
#include "curvemesh/volume/volume.h"
#include "test_volume_boxes.h"

namespace curvemesh {
namespace {

using test::BoxSurfaceBuilder;
using test::unit_cube;

std::vector<std::vector<int>> one_solid(int nfaces) { return std::vector<std::vector<int>>(nfaces, {1}); }

// Properties every result must have, whatever the input.
void expect_valid(const TetMesh& m, const SurfaceMesh& s) {
  const int nvs = static_cast<int>(s.vertices.rows());
  ASSERT_GE(m.vertices.rows(), nvs);
  EXPECT_EQ(m.vertices.topRows(nvs), s.vertices);  // surface vertices first, bit-identical
  EXPECT_EQ(m.boundary_triangles, s.triangles);
  EXPECT_EQ(m.boundary_face, s.triangle_face);
  EXPECT_EQ(m.curve_segments, s.curve_segments);
  EXPECT_EQ(m.segment_curve, s.segment_curve);
  ASSERT_EQ(m.tet_region.size(), m.tets.rows());
  ASSERT_EQ(m.vertex_on.dim.size(), m.vertices.rows());
  ASSERT_EQ(m.vertex_on.entity.size(), m.vertices.rows());
  EXPECT_EQ(m.vertex_on.dim.head(nvs), s.vertex_on.dim);
  EXPECT_EQ(m.vertex_on.entity.head(nvs), s.vertex_on.entity);
  EXPECT_EQ(m.vertex_on.param.topRows(nvs), s.vertex_on.param);
  ASSERT_GE(m.tets.minCoeff(), 0);
  ASSERT_LT(m.tets.maxCoeff(), m.vertices.rows());
  const Eigen::VectorXd vol = tet_volumes(m.vertices, m.tets);
  EXPECT_GT(vol.minCoeff(), 0.0);
  // Interior vertices: dim 3, in the region of every tet that uses them; all vertices used.
  std::vector<int> used(m.vertices.rows(), 0);
  for (int t = 0; t < m.tets.rows(); ++t)
    for (int j = 0; j < 4; ++j) {
      const int v = m.tets(t, j);
      used[v] = 1;
      if (v >= nvs) {
        EXPECT_EQ(m.vertex_on.dim(v), 3);
        EXPECT_EQ(m.vertex_on.entity(v), m.tet_region(t));
      }
    }
  for (size_t v = 0; v < used.size(); ++v) EXPECT_TRUE(used[v]) << "vertex " << v;
  // The mesh's region boundary is exactly the input surface (no Steiner point on it).
  EXPECT_EQ(boundary_faces(m.tets, m.tet_region), canonical_triangles(s.triangles));
}

double region_volume(const TetMesh& m, int region) {
  const Eigen::VectorXd vol = tet_volumes(m.vertices, m.tets);
  double sum = 0;
  for (int t = 0; t < m.tets.rows(); ++t)
    if (m.tet_region(t) == region) sum += vol(t);
  return sum;
}

TEST(VolumeMesh, UnitCubeTwelveTriangles) {
  const SurfaceMesh s = unit_cube(1);
  ASSERT_EQ(s.triangles.rows(), 12);
  ASSERT_EQ(s.vertices.rows(), 8);
  const TetMesh m = mesh_volume(s, one_solid(6), VolumeOptions{}, silent_log());
  expect_valid(m, s);
  EXPECT_NEAR(mesh_volume_sum(m.vertices, m.tets), 1.0, 1e-12);
  EXPECT_TRUE((m.tet_region.array() == 1).all());
}

TEST(VolumeMesh, RefinedCubeWithMaxVolume) {
  const int k = 4;
  const SurfaceMesh s = unit_cube(k);
  VolumeOptions coarse_opt;
  const TetMesh coarse = mesh_volume(s, one_solid(6), coarse_opt, silent_log());
  VolumeOptions o;
  const double size = 1.0 / k;
  o.max_volume = size * size * size / (6 * std::sqrt(2.0));
  const TetMesh m = mesh_volume(s, one_solid(6), o, silent_log());
  expect_valid(m, s);
  EXPECT_NEAR(mesh_volume_sum(m.vertices, m.tets), 1.0, 1e-12);
  EXPECT_GT(m.tets.rows(), coarse.tets.rows());
  EXPECT_GT(m.vertices.rows(), s.vertices.rows());  // interior Steiner points were added
  // With -Y the bound holds away from the boundary (tets touching it may stay larger).
  const Eigen::VectorXd vol = tet_volumes(m.vertices, m.tets);
  int interior = 0;
  for (int t = 0; t < m.tets.rows(); ++t) {
    if ((m.tets.row(t).array() < s.vertices.rows()).any()) continue;
    ++interior;
    EXPECT_LE(vol(t), o.max_volume * (1 + 1e-9)) << "tet " << t;
  }
  EXPECT_GT(interior, 0);
}

TEST(VolumeMesh, TwoCubesSharingAFace) {
  // Solid 1 = [0,1]^3, solid 2 = [1,2]x[0,1]^2; the face x=1 (id 2) is an interface {1,2}.
  const int k = 3;
  BoxSurfaceBuilder b(1.0 / k);
  // Face ids: 1 -x of cube 1, 2 interface, 3..6 y/z faces of cube 1, 7 +x of cube 2, 8..11 cube 2.
  b.add_face(0, 0, 0, k, 0, k, -1, 1);
  b.add_face(0, k, 0, k, 0, k, +1, 2);
  b.add_face(1, 0, 0, k, 0, k, -1, 3);  // y=0: (z, x) rectangle, x in [0,k]
  b.add_face(1, k, 0, k, 0, k, +1, 4);
  b.add_face(2, 0, 0, k, 0, k, -1, 5);  // z=0: (x, y)
  b.add_face(2, k, 0, k, 0, k, +1, 6);
  b.add_face(0, 2 * k, 0, k, 0, k, +1, 7);
  b.add_face(1, 0, 0, k, k, 2 * k, -1, 8);
  b.add_face(1, k, 0, k, k, 2 * k, +1, 9);
  b.add_face(2, 0, k, 2 * k, 0, k, -1, 10);
  b.add_face(2, k, k, 2 * k, 0, k, +1, 11);
  const SurfaceMesh s = b.build();
  std::vector<std::vector<int>> fs = {{1}, {1, 2}, {1}, {1}, {1}, {1}, {2}, {2}, {2}, {2}, {2}};
  VolumeOptions o;
  o.max_volume = 0.01;
  const TetMesh m = mesh_volume(s, fs, o, silent_log());
  expect_valid(m, s);
  EXPECT_NEAR(region_volume(m, 1), 1.0, 1e-12);
  EXPECT_NEAR(region_volume(m, 2), 1.0, 1e-12);
  EXPECT_TRUE((m.tet_region.array() == 1 || m.tet_region.array() == 2).all());
  for (int t = 0; t < m.tets.rows(); ++t)  // no tet crosses the interface x = 1
    for (int j = 0; j < 4; ++j) {
      const double x = m.vertices(m.tets(t, j), 0);
      if (m.tet_region(t) == 1) EXPECT_LE(x, 1.0);
      else EXPECT_GE(x, 1.0);
    }
}

TEST(VolumeMesh, CubeWithCubicVoidIsNotFilled) {
  // Outer [0,3]^3, void [1,2]^3 (lattice scaled by 1/3): one solid whose boundary has 2 shells.
  BoxSurfaceBuilder b(1.0 / 3);
  const int lo[3] = {0, 0, 0}, hi[3] = {3, 3, 3}, vlo[3] = {1, 1, 1}, vhi[3] = {2, 2, 2};
  b.add_box(lo, hi, true, 1);
  b.add_box(vlo, vhi, false, 7);  // inner shell: normals into the void = out of the solid
  const SurfaceMesh s = b.build();
  VolumeOptions o;
  o.max_volume = 0.002;
  const TetMesh m = mesh_volume(s, one_solid(12), o, silent_log());
  expect_valid(m, s);
  EXPECT_NEAR(mesh_volume_sum(m.vertices, m.tets), 1.0 - 1.0 / 27, 1e-12);
  for (int t = 0; t < m.tets.rows(); ++t) {  // no tet inside the void
    const Eigen::RowVector3d c = 0.25 * (m.vertices.row(m.tets(t, 0)) + m.vertices.row(m.tets(t, 1)) +
                                        m.vertices.row(m.tets(t, 2)) + m.vertices.row(m.tets(t, 3)));
    const bool inside = (c.array() > 1.0 / 3).all() && (c.array() < 2.0 / 3).all();
    EXPECT_FALSE(inside) << "tet " << t;
  }
}

TEST(VolumeMesh, InnerSolidFillingACavity) {
  // Same shells as above, but the inner cube is solid 2 (interface faces {1, 2}).
  BoxSurfaceBuilder b(1.0 / 3);
  const int lo[3] = {0, 0, 0}, hi[3] = {3, 3, 3}, vlo[3] = {1, 1, 1}, vhi[3] = {2, 2, 2};
  b.add_box(lo, hi, true, 1);
  b.add_box(vlo, vhi, false, 7);  // normals out of solid 1, into solid 2
  const SurfaceMesh s = b.build();
  std::vector<std::vector<int>> fs = one_solid(12);
  for (int f = 6; f < 12; ++f) fs[f] = {1, 2};
  const TetMesh m = mesh_volume(s, fs, VolumeOptions{}, silent_log());
  expect_valid(m, s);
  EXPECT_NEAR(region_volume(m, 1), 1.0 - 1.0 / 27, 1e-12);
  EXPECT_NEAR(region_volume(m, 2), 1.0 / 27, 1e-12);
  EXPECT_NEAR(mesh_volume_sum(m.vertices, m.tets), 1.0, 1e-12);
}

ExitCode error_code_of(const SurfaceMesh& s, const std::vector<std::vector<int>>& fs,
                       std::string* message = nullptr) {
  try {
    mesh_volume(s, fs, VolumeOptions{}, silent_log());
  } catch (const Error& e) {
    EXPECT_EQ(e.stage(), Stage::volume);
    if (message) *message = e.what();
    return e.code();
  }
  return ExitCode::ok;
}

// Two overlapping cubes that were not merged: [0,1]^3 and [d,1+d]^3, each face a 2x2 grid.
SurfaceMesh overlapping_cubes(double d, std::vector<std::vector<int>>* fs) {
  BoxSurfaceBuilder b(1.0 / 2);
  const int lo[3] = {0, 0, 0}, hi[3] = {2, 2, 2};
  b.add_box(lo, hi, true, 1);
  b.add_box(lo, hi, true, 7, d);
  fs->assign(12, {1});
  for (int f = 6; f < 12; ++f) (*fs)[f] = {2};
  return b.build();
}

TEST(VolumeMesh, SelfIntersectingSurfaceFailsCleanlyAndSilently) {
  // Faces cross in general position (TetGen 1.5 crashes on this: it must be contained).
  std::vector<std::vector<int>> fs;
  const SurfaceMesh s = overlapping_cubes(0.37, &fs);
  testing::internal::CaptureStdout();
  std::string message;
  const ExitCode code = error_code_of(s, fs, &message);
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_EQ(code, ExitCode::meshing);
  EXPECT_NE(message.find("self-intersect"), std::string::npos) << message;
  EXPECT_EQ(printed, "");
}

TEST(VolumeMesh, OverlapThroughSharedPointsFails) {
  // With d = 0.5 the two shells share lattice points; TetGen meshes it without complaint, the
  // region check must reject it.
  std::vector<std::vector<int>> fs;
  const SurfaceMesh s = overlapping_cubes(0.5, &fs);
  std::string message;
  EXPECT_EQ(error_code_of(s, fs, &message), ExitCode::meshing);
  EXPECT_NE(message.find("self-intersect"), std::string::npos) << message;
}

TEST(VolumeMesh, OpenSurfaceFails) {
  SurfaceMesh s = unit_cube(2);
  s.triangles.conservativeResize(s.triangles.rows() - 1, 3);
  s.triangle_face.conservativeResize(s.triangle_face.size() - 1);
  std::string message;
  EXPECT_EQ(error_code_of(s, one_solid(6), &message), ExitCode::meshing);
  EXPECT_NE(message.find("open"), std::string::npos) << message;
}

TEST(VolumeMesh, InvertedOrientationFails) {
  // Closed and consistent, but every normal points into the solid.
  BoxSurfaceBuilder b(0.5);
  const int lo[3] = {0, 0, 0}, hi[3] = {2, 2, 2};
  b.add_box(lo, hi, false, 1);
  EXPECT_EQ(error_code_of(b.build(), one_solid(6)), ExitCode::meshing);
}

TEST(VolumeMesh, InconsistentFaceSolidsFail) {
  SurfaceMesh s = unit_cube(1);
  // One face claims solid 2: solid 2's boundary is open, and so is solid 1's.
  std::vector<std::vector<int>> fs = one_solid(6);
  fs[3] = {2};
  EXPECT_EQ(error_code_of(s, fs), ExitCode::meshing);
  // Bad indices and missing face_solids entries.
  EXPECT_EQ(error_code_of(s, one_solid(5)), ExitCode::meshing);
  s.triangles(0, 0) = 99;
  EXPECT_EQ(error_code_of(s, one_solid(6)), ExitCode::meshing);
}

TEST(VolumeMesh, GivenTetgenHelperIsTheOneRun) {
  const SurfaceMesh s = unit_cube(1);
  // A copy elsewhere than the one the library would find by itself (next to this test).
  const std::filesystem::path dir = std::filesystem::path(CURVEMESH_BINARY_DIR) / "test_volume_mesh_helper";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(std::filesystem::path(CURVEMESH_BINARY_DIR) / "bin" / "curvemesh-tetgen",
                             dir / "curvemesh-tetgen", std::filesystem::copy_options::overwrite_existing);
  VolumeOptions o;
  o.tetgen_helper = (dir / "curvemesh-tetgen").string();
  std::string said;
  Log log;
  log.level = LogLevel::verbose;
  log.sink = [&said](LogLevel, const std::string& m) { said += m + "\n"; };
  expect_valid(mesh_volume(s, one_solid(6), o, log), s);
  EXPECT_NE(said.find("TetGen ran in " + o.tetgen_helper + "\n"), std::string::npos) << said;

  o.tetgen_helper = std::string(CURVEMESH_BINARY_DIR) + "/no-such-curvemesh-tetgen";
  try {
    mesh_volume(s, one_solid(6), o, silent_log());
    ADD_FAILURE() << "a missing helper was run";
  } catch (const Error& e) {
    EXPECT_EQ(e.stage(), Stage::volume);
    EXPECT_EQ(e.code(), ExitCode::meshing);
    EXPECT_NE(std::string(e.what()).find(o.tetgen_helper + " is not an executable"), std::string::npos) << e.what();
  }
}

TEST(VolumeMesh, Deterministic) {
  const SurfaceMesh s = unit_cube(3);
  VolumeOptions o;
  o.max_volume = 0.002;
  const TetMesh a = mesh_volume(s, one_solid(6), o, silent_log());
  const TetMesh b = mesh_volume(s, one_solid(6), o, silent_log());
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.tets, b.tets);
  EXPECT_EQ(a.tet_region, b.tet_region);
  EXPECT_EQ(a.vertex_on.dim, b.vertex_on.dim);
  EXPECT_EQ(a.vertex_on.entity, b.vertex_on.entity);
}

TEST(VolumeMesh, KeepSurfaceFalseIsRejected) {
  VolumeOptions o;
  o.keep_surface = false;
  EXPECT_THROW(mesh_volume(unit_cube(1), one_solid(6), o, silent_log()), Error);
}

}  // namespace
}  // namespace curvemesh
