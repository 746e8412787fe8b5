// Geometric fidelity where the CAD leaves a gap between a face and one of its edges (as
// boxed_sphere_2solids.step does, 5.5e-3 = 3e-3 x diagonal): a cylinder whose lateral face has the
// top circle's pcurve moved down by `gap` in v (edge tolerance just above it). P2 triangles whose
// corners are on the top circle (the 3D edge) are measured to the cylinder within the gap, not to the
// trimmed face's boundary; a triangle beyond the gap is still measured to the trimmed face.
#include <gtest/gtest.h>

#include <BRepAdaptor_Surface.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRep_Builder.hxx>
#include <Geom2d_Line.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>

#include <cmath>

#include "cad/occt_model.h"
#include "curvemesh/quality/fidelity.h"

using namespace curvemesh;

namespace {

constexpr double kRadius = 1, kHeight = 1, kGap = 0.05;

// The lateral face of a cylinder, its top circle's pcurve at v = kHeight - kGap.
TopoDS_Shape cylinder_with_gap() {
  TopoDS_Shape shape = BRepPrimAPI_MakeCylinder(kRadius, kHeight).Shape();
  BRep_Builder builder;
  for (TopExp_Explorer f(shape, TopAbs_FACE); f.More(); f.Next()) {
    const TopoDS_Face face = TopoDS::Face(f.Current());
    if (BRepAdaptor_Surface(face).GetType() != GeomAbs_Cylinder) continue;
    for (TopExp_Explorer e(face, TopAbs_EDGE); e.More(); e.Next()) {
      const TopoDS_Edge edge = TopoDS::Edge(e.Current());
      double t0, t1;
      const Handle(Geom_Curve) curve = BRep_Tool::Curve(edge, t0, t1);
      if (curve.IsNull() || BRep_Tool::IsClosed(edge, face)) continue;  // the seam
      if (std::abs(curve->Value(0.5 * (t0 + t1)).Z() - kHeight) > 1e-9) continue;
      builder.UpdateEdge(edge, new Geom2d_Line(gp_Pnt2d(0, kHeight - kGap), gp_Dir2d(1, 0)), face, 1.1 * kGap);
      TopoDS_Vertex a, b;
      TopExp::Vertices(edge, a, b);
      builder.UpdateVertex(a, 1.1 * kGap);
      builder.UpdateVertex(b, 1.1 * kGap);
    }
  }
  return shape;
}

CadModel model_of(const TopoDS_Shape& shape) {
  CadInfo seed;
  seed.format = "step";
  seed.units = "mm";
  return make_cad_model(shape, seed, CadOptions{});
}

struct Ids {
  int face = 0, top = 0;  // lateral face, top circle
};

Ids find_ids(const CadModel& model) {
  Ids ids;
  for (int f = 1; f <= model.info.faces; ++f)
    if (BRepAdaptor_Surface(TopoDS::Face(model.occt->faces(f))).GetType() == GeomAbs_Cylinder) ids.face = f;
  for (int e = 1; e <= model.info.edges; ++e) {
    const Eigen::Vector2d range = edge_range(model, e);
    const Eigen::Vector3d mid = edge_point(model, e, 0.5 * (range(0) + range(1)));
    if (std::abs(mid.z() - kHeight) < 1e-9 && std::abs(std::hypot(mid.x(), mid.y()) - kRadius) < 1e-9) ids.top = e;
  }
  return ids;
}

// One P2 triangle on the cylinder (all six nodes on it): corners at angles a0, a1 and height z01,
// and at the mean angle and height z2. Nodes at height kHeight are on the top circle (dim 1).
QuadraticTetMesh triangle(const Ids& ids, double a0, double a1, double z01, double z2) {
  const double am = 0.5 * (a0 + a1);
  const Eigen::Vector3d angle_height[6] = {{a0, z01, 0}, {a1, z01, 0}, {am, z2, 0},
                                           {am, z01, 0}, {0.5 * (a1 + am), 0.5 * (z01 + z2), 0},
                                           {0.5 * (a0 + am), 0.5 * (z01 + z2), 0}};
  QuadraticTetMesh m;
  m.nodes.resize(6, 3);
  m.node_dim.resize(6);
  m.node_entity.resize(6);
  m.node_param.resize(6, 2);
  for (int k = 0; k < 6; ++k) {
    const double a = angle_height[k](0), z = angle_height[k](1);
    m.nodes.row(k) << kRadius * std::cos(a), kRadius * std::sin(a), z;
    const bool on_top = std::abs(z - kHeight) < 1e-12;
    m.node_dim(k) = on_top ? 1 : 2;
    m.node_entity(k) = on_top ? ids.top : ids.face;
    m.node_param.row(k) << a, z;  // t on the circle; (u, v) on the cylinder
  }
  m.boundary_triangles.resize(1, 6);
  m.boundary_triangles << 0, 1, 2, 3, 4, 5;
  m.boundary_face = Tags::Constant(1, ids.face);
  return m;
}

}  // namespace

TEST(QualityFidelityCadGap, TrianglesOnAnEdgeTheFaceMissesAreMeasuredToTheSurface) {
  const CadModel model = model_of(cylinder_with_gap());
  const Ids ids = find_ids(model);
  ASSERT_GT(ids.face, 0);
  ASSERT_GT(ids.top, 0);
  // The premise: the top circle is kGap away from the trimmed lateral face.
  const Eigen::Vector3d on_top = edge_point(model, ids.top, 0.3);
  ASSERT_NEAR(project_to_face(model, ids.face, on_top).distance, kGap, 1e-6);

  const QuadraticTetMesh m = triangle(ids, 0.1, 0.5, kHeight, kHeight - 0.25);
  const FidelityReport r = geometric_fidelity(model, m);
  // Straight: the chordal error of a 0.4 rad arc, r (1 - cos 0.2) = 0.02, seen at the samples.
  EXPECT_GT(r.max_straight_deviation, 0.01);
  EXPECT_LT(r.max_straight_deviation, 0.02);
  // Curved: P2 follows the cylinder to ~1e-4; the samples within the gap no longer read ~kGap.
  EXPECT_LT(r.max_curved_deviation, 1e-3);
  EXPECT_LT(r.max_curved_deviation, 0.25 * r.max_straight_deviation);
}

TEST(QualityFidelityCadGap, BeyondTheGapTheTrimmedFaceStillCounts) {
  const CadModel model = model_of(cylinder_with_gap());
  const Ids ids = find_ids(model);
  ASSERT_GT(ids.face, 0);
  // Corners on the top circle; the apex 3 gaps above it, on the cylinder's extension off the face.
  const QuadraticTetMesh m = triangle(ids, 0.1, 0.5, kHeight, kHeight + 3 * kGap);
  const FidelityReport r = geometric_fidelity(model, m);
  // The highest sample is 2 gaps above the top circle (1 + 0.15 x 4/6), so at least 2 gaps from
  // the lateral face grown by the gap; on the untrimmed cylinder it would read ~1e-5.
  EXPECT_GE(r.max_curved_deviation, 2 * kGap - 1e-9);
}
