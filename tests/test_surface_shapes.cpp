// mesh_surface on in-memory primitives: periodic faces, seams, poles, holes, interfaces.
#include "surface_checks.h"

#include <BRepAlgoAPI_Cut.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCone.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <BRepPrimAPI_MakeTorus.hxx>
#include <BRep_Builder.hxx>
#include <TopoDS_Compound.hxx>
#include <gp_Ax2.hxx>

#include "curvemesh/core/error.h"
#include <cstdio>
#include <limits>

using namespace curvemesh;
using surface_checks::check_surface;

namespace {

CadModel model_of(const TopoDS_Shape& shape, bool fuse = true) {
  CadInfo seed;
  seed.path = "memory";
  seed.format = "step";
  seed.units = "mm";
  CadOptions o;
  o.fuse_solids = fuse;
  return make_cad_model(shape, seed, o);
}

SurfaceMesh mesh(const CadModel& m, double rel_size) {
  SurfaceOptions o;
  o.size = rel_size * m.info.bbox_diagonal;
  return mesh_surface(m, o, silent_log());
}

void expect_quality(const surface_checks::Report& r, double min_deg, double pct20, const SurfaceMesh* s = nullptr) {
  if (s && r.q.worst_triangle >= 0) {
    for (int i = 0; i < 3; ++i) {
      const int v = s->triangles(r.q.worst_triangle, i);
      std::printf("worst v%d dim %d ent %d x %g %g %g\n", v, s->vertex_on.dim(v), s->vertex_on.entity(v), s->vertices(v, 0), s->vertices(v, 1), s->vertices(v, 2));
    }
  }
  ::testing::Test::RecordProperty("min_angle", std::to_string(r.q.min_angle_deg));
  EXPECT_GE(r.q.min_angle_deg, min_deg);
  EXPECT_LE(r.q.pct_below_20deg, pct20);
}

}  // namespace

TEST(SurfaceShapes, BoxIsExactAndWellShaped) {
  const CadModel m = model_of(BRepPrimAPI_MakeBox(2.0, 1.0, 0.5).Shape());
  const SurfaceMesh s = mesh(m, 0.1);
  const auto r = check_surface(s, m, 1e-12);  // planar: the volume is exact
  expect_quality(r, 25, 1);
  EXPECT_EQ(s.curve_segments.rows() > 0, true);
  for (int v = 0; v < 8; ++v) EXPECT_EQ(s.vertex_on.dim(v), 0);
}

TEST(SurfaceShapes, SphereHasPolesAndSeam) {
  const CadModel m = model_of(BRepPrimAPI_MakeSphere(gp_Pnt(1, 2, 3), 5.0).Shape());
  const SurfaceMesh s = mesh(m, 0.05);
  const auto r = check_surface(s, m, 2e-2);
  expect_quality(r, 15, 1, &s);
  // No pole vertex duplicated: exactly the CAD vertices are dim 0.
  int dim0 = 0;
  for (int v = 0; v < s.vertices.rows(); ++v) dim0 += s.vertex_on.dim(v) == 0;
  EXPECT_EQ(dim0, m.info.vertices);
}

TEST(SurfaceShapes, TorusIsPeriodicBothWays) {
  const CadModel m = model_of(BRepPrimAPI_MakeTorus(3.0, 1.0).Shape());
  const auto r = check_surface(mesh(m, 0.05), m, 2e-2);
  expect_quality(r, 15, 1);
}

TEST(SurfaceShapes, Cylinder) {
  const CadModel c = model_of(BRepPrimAPI_MakeCylinder(1.0, 3.0).Shape());
  expect_quality(check_surface(mesh(c, 0.08), c, 2e-2), 20, 1);
}

TEST(SurfaceShapes, ConeWithApex) {
  const CadModel k = model_of(BRepPrimAPI_MakeCone(2.0, 0.0, 3.0).Shape());  // apex = degenerate-free pole
  expect_quality(check_surface(mesh(k, 0.08), k, 2e-2), 15, 2);
}

TEST(SurfaceShapes, BoxWithCylindricalHole) {
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(gp_Pnt(-2, -1, 0), 4.0, 2.0, 0.5).Shape();
  const TopoDS_Shape cyl = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0.3, 0, -1), gp_Dir(0, 0, 1)), 0.6, 3.0).Shape();
  const CadModel m = model_of(BRepAlgoAPI_Cut(box, cyl).Shape());
  expect_quality(check_surface(mesh(m, 0.05), m, 2e-2), 20, 1);
}

TEST(SurfaceShapes, TwoSolidsShareTheirInterfaceOnce) {
  TopoDS_Compound comp;
  BRep_Builder b;
  b.MakeCompound(comp);
  b.Add(comp, BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 1.0, 1.0, 1.0).Shape());
  b.Add(comp, BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(1, 0.5, 0.5), gp_Dir(1, 0, 0)), 0.3, 1.0).Shape());
  const CadModel m = model_of(comp);
  ASSERT_EQ(m.info.solids, 2);
  const SurfaceMesh s = mesh(m, 0.05);
  expect_quality(check_surface(s, m, 2e-2), 20, 1);
  int interfaces = 0;
  for (const auto& fs : m.occt->face_solids) interfaces += fs.size() == 2;
  EXPECT_GE(interfaces, 1);
}

TEST(SurfaceShapes, DeterministicAndRejectsBadSize) {
  const CadModel m = model_of(BRepPrimAPI_MakeSphere(1.0).Shape());
  const SurfaceMesh a = mesh(m, 0.1), b = mesh(m, 0.1);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.vertices, b.vertices);
  SurfaceOptions o;
  try {
    mesh_surface(m, o, silent_log());
    FAIL() << "size 0 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::usage);
  }
}

TEST(SurfaceShapes, CurvatureRefinesSmallRadius) {
  // A small hole in a big plate: the hole's circles get >= segments_per_circle segments.
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(gp_Pnt(-5, -5, 0), 10.0, 10.0, 1.0).Shape();
  const TopoDS_Shape cyl = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0, 0, -1), gp_Dir(0, 0, 1)), 0.1, 3.0).Shape();
  const CadModel m = model_of(BRepAlgoAPI_Cut(box, cyl).Shape());
  SurfaceOptions o;
  o.size = 2.0;
  o.min_size = 0.01;
  const SurfaceMesh s = mesh_surface(m, o, silent_log());
  check_surface(s, m, 2e-2);
  std::map<int, int> per_edge;
  for (int k = 0; k < s.curve_segments.rows(); ++k) ++per_edge[s.segment_curve(k)];
  int max_segments = 0;
  for (auto [e, n] : per_edge) max_segments = std::max(max_segments, n);
  EXPECT_GE(max_segments, o.segments_per_circle);
}


TEST(SurfaceShapes, SizePointsRefineLocally) {
  // A size point at one corner of a box: edges near it follow h + gradation * distance, the far
  // corner keeps the global size, and the mesh stays exact and well shaped.
  const CadModel m = model_of(BRepPrimAPI_MakeBox(2.0, 2.0, 2.0).Shape());
  SurfaceOptions o;
  o.size = 0.5;
  o.size_points.push_back({Eigen::Vector3d(0, 0, 0), 0.02});
  const SurfaceMesh s = mesh_surface(m, o, silent_log());
  expect_quality(check_surface(s, m, 1e-12), 20, 2);
  double near_longest = 0, far_shortest = std::numeric_limits<double>::infinity();
  for (Eigen::Index t = 0; t < s.triangles.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = s.vertices.row(s.triangles(t, k)), b = s.vertices.row(s.triangles(t, (k + 1) % 3));
      const double length = (a - b).norm(), distance = std::min(a.norm(), b.norm());
      if (distance < 0.05) near_longest = std::max(near_longest, length);
      if (std::min((a - Eigen::Vector3d(2, 2, 2)).norm(), (b - Eigen::Vector3d(2, 2, 2)).norm()) < 0.3)
        far_shortest = std::min(far_shortest, length);
    }
  // Within 0.05 of the point the size bound is 0.02 + 0.35 * 0.05 < 0.04; edges come out within
  // ~1.5 x the size field.
  EXPECT_LT(near_longest, 1.5 * (0.02 + 0.35 * 0.05 + 0.04));
  EXPECT_GT(far_shortest, 0.2);
  o.size_points.back().h = 0;
  EXPECT_THROW(mesh_surface(m, o, silent_log()), Error);
}

TEST(SurfaceShapes, SelfIntersectionsAreFound) {
  const CadModel m = model_of(BRepPrimAPI_MakeBox(2.0, 2.0, 2.0).Shape());
  SurfaceOptions o;
  o.size = 0.5;
  SurfaceMesh s = mesh_surface(m, o, silent_log());
  EXPECT_TRUE(self_intersecting_triangles(s, m).empty());
  // Push a vertex in the middle of the top face through the bottom one.
  int top = -1;
  for (Eigen::Index v = 0; v < s.vertices.rows(); ++v)
    if (s.vertex_on.dim(v) == 2 && std::abs(s.vertices(v, 2) - 2.0) < 1e-12 && std::abs(s.vertices(v, 0) - 1.0) < 0.4 &&
        std::abs(s.vertices(v, 1) - 1.0) < 0.4)
      top = static_cast<int>(v);
  ASSERT_GE(top, 0);
  s.vertices(top, 2) = -1.0;
  const std::vector<int> bad = self_intersecting_triangles(s, m);
  EXPECT_FALSE(bad.empty());
  int around = 0;  // the triangles at the moved vertex are among them
  for (int t : bad)
    for (int k = 0; k < 3; ++k) around += s.triangles(t, k) == top;
  EXPECT_GT(around, 0);
}
