// cad queries on in-memory primitives: ids, facts, projection, normals, pcurves, threads.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include <Geom2d_Line.hxx>

#include "cad/uv_domain.h"
#include "cad_test_shapes.h"
#include "curvemesh/core/error.h"

using namespace curvemesh;
using cadtest::face_samples;
using cadtest::model_of;
using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(CadModel, BoxFacts) {
  const CadModel m = model_of(cadtest::box(1, 2, 3, 10, 20, 30));
  EXPECT_EQ(m.info.solids, 1);
  EXPECT_EQ(m.info.faces, 6);
  EXPECT_EQ(m.info.edges, 12);
  EXPECT_EQ(m.info.vertices, 8);
  EXPECT_NEAR(m.info.volume, 6000.0, 1e-9);
  EXPECT_NEAR(m.info.min_edge_length, 10.0, 1e-9);
  EXPECT_TRUE(m.info.bbox_min.isApprox(Vector3d(1, 2, 3), 1e-9));
  EXPECT_TRUE(m.info.bbox_max.isApprox(Vector3d(11, 22, 33), 1e-9));
  EXPECT_NEAR(m.info.bbox_diagonal, std::sqrt(1400.0), 1e-9);
  for (int f = 1; f <= 6; ++f) EXPECT_EQ(face_solids(m, f), std::vector<int>{1});
}

TEST(CadModel, FaceCornerAngles) {
  const CadModel box = model_of(cadtest::box(0, 0, 0, 2, 3, 4));
  for (int f = 1; f <= 6; ++f) {
    int corners = 0;
    for (int v = 1; v <= 8; ++v) {
      const double angle = face_corner_angle_deg(box, f, v);
      if (angle < 180) {
        EXPECT_NEAR(angle, 90, 1e-9) << "face " << f << " vertex " << v;
        ++corners;
      }
    }
    EXPECT_EQ(corners, 4) << "face " << f;
  }
  // A cylinder's side: the circle leaves its vertex both ways (180 deg), the seam at 90 deg.
  const CadModel cylinder = model_of(cadtest::cylinder(1.5, 4));
  double smallest = 180;
  for (int f = 1; f <= cylinder.info.faces; ++f)
    for (int v = 1; v <= cylinder.info.vertices; ++v) smallest = std::min(smallest, face_corner_angle_deg(cylinder, f, v));
  EXPECT_NEAR(smallest, 90, 1e-9);
  EXPECT_THROW(face_corner_angle_deg(box, 1, 9), Error);
}

TEST(CadModel, BoxNormalsPointOut) {
  const CadModel m = model_of(cadtest::box(0, 0, 0, 2, 3, 4));
  const Vector3d c(1, 1.5, 2);
  for (int f = 1; f <= 6; ++f) {
    for (const Vector2d& uv : face_samples(m, f, 5)) {
      const Vector3d x = face_point(m, f, uv), n = face_normal(m, f, uv);
      EXPECT_NEAR(n.norm(), 1.0, 1e-12);
      // An axis direction pointing away from the centre.
      EXPECT_NEAR(n.cwiseAbs().maxCoeff(), 1.0, 1e-12);
      EXPECT_GT(n.dot(x - c), 0.9);
    }
  }
}

TEST(CadModel, SphereNormalsAndPoles) {
  const double r = 2.5;
  const CadModel m = model_of(cadtest::sphere(r));
  ASSERT_EQ(m.info.faces, 1);
  EXPECT_NEAR(m.info.volume, 4.0 / 3.0 * M_PI * r * r * r, 1e-6);
  for (const Vector2d& uv : face_samples(m, 1, 50)) {
    const Vector3d x = face_point(m, 1, uv);
    EXPECT_NEAR((face_normal(m, 1, uv) - x / r).norm(), 0, 1e-12);
  }
  // Normal at the poles themselves (degenerate parametrisation).
  const auto& d = m.occt->face_data[0];
  for (double v : {d.v0, d.v1}) {
    const Vector2d uv(0.3, v);
    const Vector3d x = face_point(m, 1, uv);
    EXPECT_NEAR((face_normal(m, 1, uv) - x / r).norm(), 0, 1e-6);
  }
  // Points near the poles and on the seam project at the analytic distance.
  for (const Vector3d& p : {Vector3d(1e-7, 2e-7, 2.6), Vector3d(0, 0, -2.4), Vector3d(2.6, 1e-9, 0.1),
                            Vector3d(2.4, -1e-9, -0.3), Vector3d(1e-3, -1e-3, 2.5)}) {
    for (const Vector2d* guess : {static_cast<const Vector2d*>(nullptr)}) {
      const FacePoint fp = project_to_face(m, 1, p, guess);
      EXPECT_NEAR(fp.distance, std::abs(p.norm() - r), 1e-10) << p.transpose();
      EXPECT_NEAR(fp.point.norm(), r, 1e-10);
      EXPECT_NEAR((face_point(m, 1, fp.uv) - fp.point).norm(), 0, 1e-12);
    }
  }
}

TEST(CadModel, SphericalVoidNormalsPointIntoTheVoid) {
  const TopoDS_Shape s = BRepAlgoAPI_Cut(cadtest::box(-2, -2, -2, 4, 4, 4), cadtest::sphere(1.4)).Shape();
  const CadModel m = model_of(s);
  ASSERT_EQ(m.info.solids, 1);
  EXPECT_NEAR(m.info.volume, 64 - 4.0 / 3.0 * M_PI * std::pow(1.4, 3), 1e-6);
  int spherical = 0;
  for (int f = 1; f <= m.info.faces; ++f) {
    for (const Vector2d& uv : face_samples(m, f, 5)) {
      const Vector3d x = face_point(m, f, uv), n = face_normal(m, f, uv);
      if (std::abs(x.norm() - 1.4) < 1e-9) {
        ++spherical;
        EXPECT_NEAR((n + x / 1.4).norm(), 0, 1e-12);  // out of the solid = towards the centre
      } else {
        EXPECT_GT(n.dot(x), 0);
      }
    }
  }
  EXPECT_GT(spherical, 0);
}

// uv_on_face: on the top face of a box with a cylindrical hole, a point of the material is on the
// face; the hole's centre and a point beyond the box, both on the face's plane, are not.
TEST(CadModel, UvOnTrimmedFace) {
  const TopoDS_Shape s = BRepAlgoAPI_Cut(cadtest::box(-1, -1, 0, 2, 2, 1), cadtest::cylinder(0.5, 1)).Shape();
  const CadModel m = model_of(s);
  int top = 0;
  for (int f = 1; f <= m.info.faces && !top; ++f)
    if (project_to_face(m, f, Vector3d(0.8, 0, 1)).distance < 1e-12) top = f;
  ASSERT_GT(top, 0);
  const Vector2d in = project_to_face(m, top, Vector3d(0.8, 0, 1)).uv;
  const Vector2d rim = project_to_face(m, top, Vector3d(0.5, 0, 1)).uv;
  const Vector2d centre = rim + (rim - in) * (0.5 / 0.3), beyond = in + (in - rim) * (0.5 / 0.3);  // the plane is affine in uv
  ASSERT_LT((face_point(m, top, centre) - Vector3d(0, 0, 1)).norm(), 1e-9);
  ASSERT_LT((face_point(m, top, beyond) - Vector3d(1.3, 0, 1)).norm(), 1e-9);
  EXPECT_TRUE(uv_on_face(m, top, in));
  EXPECT_TRUE(uv_on_face(m, top, rim));
  EXPECT_FALSE(uv_on_face(m, top, centre));
  EXPECT_FALSE(uv_on_face(m, top, beyond));
}

// A star polygon of 600 line segments whose bands (up to 0.04 of its size) reach across the
// grid's cells (1/24 of it), plus a bridge: the grid classifies every point as the full scan does.
TEST(CadUvDomain, GridClassifiesAsTheFullScan) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-0.2, 1.2), R(0.25, 0.45), B(0, 0.04);
  cad_detail::UvDomain dom;
  dom.on_tolerance = 1e-10;
  const int n = 600;
  std::vector<Vector2d> corner(n);
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n, r = R(rng);
    corner[k] = Vector2d(0.5, 0.5) + r * Vector2d(std::cos(a), std::sin(a));
  }
  for (int k = 0; k < n; ++k) {
    cad_detail::UvSegment s;
    s.a = corner[k];
    s.b = corner[(k + 1) % n];
    s.ta = 0;
    s.tb = (s.b - s.a).norm();
    s.band = B(rng);
    s.curve = k == 0 ? -1 : static_cast<int>(dom.curves.size());
    if (k > 0) {
      const gp_Dir2d dir(s.b.x() - s.a.x(), s.b.y() - s.a.y());
      dom.curves.push_back({new Geom2d_Line(gp_Pnt2d(s.a.x(), s.a.y()), dir), s.ta, s.tb, true});
    }
    dom.segments.push_back(s);
  }
  dom.grid = cad_detail::build_uv_grid(dom.segments);
  ASSERT_EQ(dom.grid.nx, 24);
  int differ = 0, in = 0, out = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vector2d p(U(rng), U(rng));
    const cad_detail::UvState fast = cad_detail::classify_uv(dom, p), full = cad_detail::classify_uv_all_segments(dom, p);
    differ += fast != full;
    in += full == cad_detail::UvState::in;
    out += full == cad_detail::UvState::out;
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(in, 1000);  // both answers occur
  EXPECT_GT(out, 1000);
}

// Points on every face of a primitive project back onto themselves, with and without a guess;
// points offset along the normal project at the offset distance.
void check_on_surface_projection(const CadModel& m, double offset) {
  for (int f = 1; f <= m.info.faces; ++f) {
    for (const Vector2d& uv : face_samples(m, f, 40)) {
      const Vector3d x = face_point(m, f, uv);
      const FacePoint a = project_to_face(m, f, x);
      EXPECT_LT(a.distance, 1e-12 * m.info.bbox_diagonal) << "face " << f;
      EXPECT_LT((a.point - x).norm(), 1e-9 * m.info.bbox_diagonal) << "face " << f;
      const Vector2d guess = uv + Vector2d(0.01, -0.01);
      const FacePoint b = project_to_face(m, f, x, &guess);
      EXPECT_LT(b.distance, 1e-12 * m.info.bbox_diagonal) << "face " << f;
      const Vector3d q = x + offset * face_normal(m, f, uv);
      const FacePoint c = project_to_face(m, f, q, &uv);
      EXPECT_NEAR(c.distance, offset, 1e-10 * m.info.bbox_diagonal) << "face " << f;
      EXPECT_LT((c.point - x).norm(), 1e-8 * m.info.bbox_diagonal) << "face " << f;
    }
  }
}

TEST(CadProjection, Box) { check_on_surface_projection(model_of(cadtest::box(0, 0, 0, 1, 2, 3)), 1e-2); }
TEST(CadProjection, Cylinder) { check_on_surface_projection(model_of(cadtest::cylinder(1.5, 4)), 1e-2); }
TEST(CadProjection, Sphere) { check_on_surface_projection(model_of(cadtest::sphere(3)), 1e-2); }
TEST(CadProjection, Torus) { check_on_surface_projection(model_of(cadtest::torus(3, 1)), 1e-2); }
TEST(CadProjection, NurbsSphere) {
  const TopoDS_Shape s = BRepBuilderAPI_NurbsConvert(cadtest::sphere(2), Standard_True).Shape();
  check_on_surface_projection(model_of(s), 1e-2);
}

TEST(CadProjection, TorusAnalyticDistance) {
  const double R = 3, r = 1;
  const CadModel m = model_of(cadtest::torus(R, r));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> a(0, 2 * M_PI), s(0.7, 1.3);
  for (int k = 0; k < 200; ++k) {
    const double phi = a(rng), th = a(rng), rho = r * s(rng);
    const Vector3d p((R + rho * std::cos(th)) * std::cos(phi), (R + rho * std::cos(th)) * std::sin(phi),
                     rho * std::sin(th));
    const FacePoint fp = project_to_face(m, 1, p);
    EXPECT_NEAR(fp.distance, std::abs(rho - r), 1e-10);
  }
}

TEST(CadProjection, SeamGuessFromTheOtherSide) {
  const CadModel m = model_of(cadtest::cylinder(1, 2));
  int lateral = 0;
  for (int f = 1; f <= m.info.faces; ++f)
    if (m.occt->face_data[f - 1].u_period > 0) lateral = f;
  ASSERT_GT(lateral, 0);
  const auto& d = m.occt->face_data[lateral - 1];
  for (double du : {1e-6, -1e-6, 0.0}) {
    const Vector3d p(1.01 * std::cos(d.u0 + du), 1.01 * std::sin(d.u0 + du), 1.0);
    const Vector2d guess(d.u1 - 1e-3, 1.0);  // the other side of the seam
    const FacePoint fp = project_to_face(m, lateral, p, &guess);
    EXPECT_NEAR(fp.distance, 0.01, 1e-12);
    EXPECT_GE(fp.uv.x(), d.u0 - 1e-12);
    EXPECT_LE(fp.uv.x(), d.u1 + 1e-12);
  }
}

TEST(CadProjection, TrimmedFaceStaysOnTheFace) {
  const CadModel m = model_of(cadtest::box(0, 0, 0, 1, 1, 1));
  for (int f = 1; f <= 6; ++f) {
    const Vector2d uv = face_samples(m, f, 1)[0];
    const Vector3d n = face_normal(m, f, uv);
    if (n.z() < 0.5) continue;  // the top face
    const FacePoint fp = project_to_face(m, f, Vector3d(1.5, 0.5, 1.1));
    EXPECT_TRUE(fp.point.isApprox(Vector3d(1, 0.5, 1), 1e-12)) << fp.point.transpose();
    EXPECT_NEAR(fp.distance, std::sqrt(0.26), 1e-12);
    const FacePoint corner = project_to_face(m, f, Vector3d(-0.2, 1.3, 1.0), &uv);
    EXPECT_TRUE(corner.point.isApprox(Vector3d(0, 1, 1), 1e-12)) << corner.point.transpose();
  }
}

TEST(CadEdges, PcurvesMatchCurvesIncludingSeams) {
  for (const TopoDS_Shape& s : {cadtest::cylinder(1, 2), cadtest::sphere(1), cadtest::torus(2, 0.5),
                                cadtest::box(0, 0, 0, 1, 2, 3)}) {
    const CadModel m = model_of(s);
    for (const auto& [key, pcs] : m.occt->pcurves) {
      const auto [e, f] = key;
      const Vector2d range = edge_range(m, e);
      const bool seam = !pcs[1].IsNull() && (edge_uv_on_face(m, e, f, range.x(), 0) -
                                             edge_uv_on_face(m, e, f, range.x(), 1)).norm() > 1e-9;
      for (int i = 0; i <= 10; ++i) {
        const double t = range.x() + (range.y() - range.x()) * i / 10.0;
        for (int side : {0, 1}) {
          const Vector3d on_face = face_point(m, f, edge_uv_on_face(m, e, f, t, side));
          EXPECT_LT((on_face - edge_point(m, e, t)).norm(), 1e-7) << "edge " << e << " face " << f;
        }
        if (seam) {
          // The two pcurves differ by one period, in u (cylinder, sphere) or v (torus).
          const double duv = (edge_uv_on_face(m, e, f, t, 0) - edge_uv_on_face(m, e, f, t, 1)).norm();
          EXPECT_NEAR(duv, 2 * M_PI, 1e-9);
        }
      }
    }
  }
}

TEST(CadEdges, ProjectionOnCircle) {
  const CadModel m = model_of(cadtest::cylinder(2, 1));
  int circles = 0;
  for (int e = 1; e <= m.info.edges; ++e) {
    const Vector2d range = edge_range(m, e);
    const Vector3d mid = edge_point(m, e, 0.5 * (range.x() + range.y()));
    if (std::abs(Vector2d(mid.x(), mid.y()).norm() - 2) > 1e-9 || std::abs(range.y() - range.x() - 2 * M_PI) > 1e-9)
      continue;  // the seam line
    ++circles;
    for (double a : {0.0, 1.0, 3.0, 6.2, 2 * M_PI - 1e-9}) {
      const Vector3d p(3 * std::cos(a), 3 * std::sin(a), mid.z() + 0.5);
      const EdgePoint ep = project_to_edge(m, e, p);
      EXPECT_NEAR(ep.distance, std::sqrt(1.25), 1e-10);
      EXPECT_GE(ep.t, range.x());
      EXPECT_LE(ep.t, range.y());
      EXPECT_LT((edge_point(m, e, ep.t) - ep.point).norm(), 1e-12);
    }
  }
  EXPECT_EQ(circles, 2);
}

// True when solid `s` lies at x < 1 (its faces' bounding x is at most 1).
bool solid_is_left(const CadModel& m, int s) {
  for (int f = 1; f <= m.info.faces; ++f) {
    const auto fs = face_solids(m, f);
    if (fs.size() == 1 && fs[0] == s) {
      for (const Vector2d& uv : face_samples(m, f, 3))
        if (face_point(m, f, uv).x() > 1 + 1e-9) return false;
    }
  }
  return true;
}

TEST(CadModel, FusedTouchingBoxesShareAFace) {
  const CadModel m = model_of(cadtest::compound(cadtest::box(0, 0, 0, 1, 1, 1), cadtest::box(1, 0, 0, 2, 1, 1)));
  EXPECT_EQ(m.info.solids, 2);
  EXPECT_EQ(m.info.faces, 11);
  EXPECT_NEAR(m.info.volume, 3.0, 1e-9);
  int shared = 0;
  for (int f = 1; f <= m.info.faces; ++f) {
    const std::vector<int> s = face_solids(m, f);
    if (s.size() == 2) {
      ++shared;
      EXPECT_EQ(s, (std::vector<int>{1, 2}));
      const Vector2d uv = face_samples(m, f, 1)[0];
      EXPECT_NEAR(face_point(m, f, uv).x(), 1.0, 1e-12);
      // Out of solid face_solids[0]: towards the other solid's side.
      const double first_x = solid_is_left(m, s[0]) ? 1.0 : -1.0;
      EXPECT_NEAR(face_normal(m, f, uv).x(), first_x, 1e-12);
    }
  }
  EXPECT_EQ(shared, 1);
}

TEST(CadModel, NoFuseKeepsDuplicateFaces) {
  const CadModel m =
      model_of(cadtest::compound(cadtest::box(0, 0, 0, 1, 1, 1), cadtest::box(1, 0, 0, 2, 1, 1)), false);
  EXPECT_EQ(m.info.faces, 12);
}

TEST(CadModel, ThreadedQueriesMatchSerial) {
  const TopoDS_Shape s = BRepBuilderAPI_NurbsConvert(cadtest::torus(3, 1), Standard_True).Shape();
  const CadModel m = model_of(s);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-4.5, 4.5), Z(-1.5, 1.5);
  std::vector<Vector3d> pts(4000);
  for (auto& p : pts) p = Vector3d(U(rng), U(rng), Z(rng));
  std::vector<FacePoint> serial(pts.size()), threaded(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) serial[i] = project_to_face(m, 1, pts[i]);
  std::vector<std::thread> pool;
  for (int k = 0; k < 4; ++k)
    pool.emplace_back([&, k] {
      for (size_t i = k; i < pts.size(); i += 4) threaded[i] = project_to_face(m, 1, pts[i]);
    });
  for (auto& t : pool) t.join();
  for (size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(serial[i].point, threaded[i].point);
    EXPECT_EQ(serial[i].uv, threaded[i].uv);
  }
}

// A solid of revolution of a B-spline profile: Geom_SurfaceOfRevolution faces evaluate through
// an adaptor cache, so the model serialises them; results must still match the serial ones.
TopoDS_Shape revolved_bspline() {
  TColgp_Array1OfPnt poles(1, 4);
  poles(1) = gp_Pnt(2, 0, 0);
  poles(2) = gp_Pnt(3.5, 0, 1);
  poles(3) = gp_Pnt(1.5, 0, 2);
  poles(4) = gp_Pnt(2.5, 0, 3);
  Handle(Geom_BezierCurve) c = new Geom_BezierCurve(poles);
  BRepBuilderAPI_MakeWire w;
  w.Add(BRepBuilderAPI_MakeEdge(c).Edge());
  w.Add(BRepBuilderAPI_MakeEdge(gp_Pnt(2.5, 0, 3), gp_Pnt(0, 0, 3)).Edge());
  w.Add(BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 3), gp_Pnt(0, 0, 0)).Edge());
  w.Add(BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(2, 0, 0)).Edge());
  const TopoDS_Face profile = BRepBuilderAPI_MakeFace(w.Wire(), Standard_True).Face();
  return BRepPrimAPI_MakeRevol(profile, gp::OZ()).Shape();
}

TEST(CadModel, RevolvedSurfaceQueriesAreSerialisedAndAccurate) {
  const CadModel m = model_of(revolved_bspline());
  ASSERT_EQ(m.info.solids, 1);
  int locked = 0;
  for (const auto& d : m.occt->face_data) locked += d.lock != nullptr;
  EXPECT_GE(locked, 1);
  check_on_surface_projection(m, 1e-2);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-3.5, 3.5), Z(0.2, 2.8);
  std::vector<Vector3d> pts(2000);
  for (auto& p : pts) p = Vector3d(U(rng), U(rng), Z(rng));
  for (int f = 1; f <= m.info.faces; ++f) {
    std::vector<FacePoint> serial(pts.size()), threaded(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) serial[i] = project_to_face(m, f, pts[i]);
    std::vector<std::thread> pool;
    for (int k = 0; k < 4; ++k)
      pool.emplace_back([&, k] {
        for (size_t i = k; i < pts.size(); i += 4) threaded[i] = project_to_face(m, f, pts[i]);
      });
    for (auto& t : pool) t.join();
    for (size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(serial[i].point, threaded[i].point) << "face " << f;
  }
}

TEST(CadModel, BadIdsThrow) {
  const CadModel m = model_of(cadtest::box(0, 0, 0, 1, 1, 1));
  EXPECT_THROW(face_point(m, 0, Vector2d::Zero()), Error);
  EXPECT_THROW(face_point(m, 7, Vector2d::Zero()), Error);
  EXPECT_THROW(edge_point(m, 13, 0), Error);
  EXPECT_THROW(vertex_point(m, 9), Error);
}

// FaceProjector (one cached adaptor, lean Newton) measures what project_to_face and
// project_to_surface measure: on B-spline faces (the adaptor path), on the revolved face
// (serialised, delegated) and for points whose foot is off the trimmed face (handed over).
void check_face_projector(const CadModel& m) {
  const double diag = m.info.bbox_diagonal;
  for (int f = 1; f <= m.info.faces; ++f) {
    const FaceProjector proj(m, f);
    ASSERT_EQ(proj.face(), f);
    for (const Vector2d& uv : face_samples(m, f, 25)) {
      const Vector3d x = face_point(m, f, uv), n = face_normal(m, f, uv);
      for (double offset : {0.0, 1e-6, 1e-3, 5e-2}) {
        for (const Vector3d& q : {Vector3d(x + offset * diag * n), Vector3d(x - offset * diag * n + Vector3d(0.3, -0.2, 0.1) * diag)}) {
          const Vector2d guess = uv + Vector2d(0.02, -0.01);
          const FacePoint a = proj.project_to_face(q, guess), b = project_to_face(m, f, q, &guess);
          EXPECT_NEAR(a.distance, b.distance, 1e-10 * b.distance + 1e-14 * diag) << "face " << f;
          const FacePoint c = proj.project_to_surface(q, guess), d = project_to_surface(m, f, q, guess);
          EXPECT_NEAR(c.distance, d.distance, 1e-10 * d.distance + 1e-14 * diag) << "face " << f;
        }
      }
    }
  }
}

TEST(CadProjection, FaceProjectorMatchesNurbsSphere) {
  check_face_projector(model_of(BRepBuilderAPI_NurbsConvert(cadtest::sphere(2), Standard_True).Shape()));
}
TEST(CadProjection, FaceProjectorMatchesRevolvedAndTrimmedBox) {
  check_face_projector(model_of(revolved_bspline()));
  check_face_projector(model_of(cadtest::box(0, 0, 0, 1, 2, 3)));
}

TEST(CadProjection, FaceProjectorUnwrapsPeriods) {
  const CadModel m = model_of(cadtest::cylinder(1, 2));
  for (int f = 1; f <= m.info.faces; ++f) {
    const auto& d = m.occt->face_data[f - 1];
    const FaceProjector proj(m, f);
    const Vector2d uv = proj.unwrap_near(Vector2d(d.u0 + 0.1, 0.5), Vector2d(d.u0 + 0.1 + 5 * M_PI, 0.5));
    if (d.u_period > 0) EXPECT_NEAR(uv.x(), d.u0 + 0.1 + 6 * M_PI, 1e-12);  // the copy nearest the reference
    else EXPECT_EQ(uv.x(), d.u0 + 0.1);
    EXPECT_EQ(uv.y(), 0.5);
  }
}
