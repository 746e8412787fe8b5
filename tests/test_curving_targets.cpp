// Boundary targets from a real (in-memory OCCT) CAD model and curving onto it: a box with a
// spherical void and a box with a cylindrical hole (closed circle edges, seams, poles).
// The tet meshes are structured meshes whose boundary vertices lie exactly on the CAD.
#include <gtest/gtest.h>

#include <BRepAlgoAPI_Cut.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>
#include <gp_Ax2.hxx>

#include "cad/occt_model.h"
#include "curvemesh/core/error.h"
#include "curvemesh/curving/control_net.h"
#include "curvemesh/curving/curving.h"
#include "curvemesh/curving/order_p_nodes.h"
#include "curvemesh/curving/targets.h"
#include "curvemesh/quality/certify.h"
#include "curving_test_meshes.h"

namespace curvemesh {
namespace {

constexpr double kRadius = 0.5;

CadModel box_minus(const TopoDS_Shape& tool) {
  const TopoDS_Shape box = BRepPrimAPI_MakeBox(gp_Pnt(-1, -1, -1), gp_Pnt(1, 1, 1)).Shape();
  BRepAlgoAPI_Cut cut(box, tool);
  EXPECT_TRUE(cut.IsDone());
  CadInfo seed;
  seed.path = "memory";
  seed.format = "step";
  seed.units = "mm";
  return make_cad_model(cut.Shape(), seed, CadOptions{});
}

// Classifies the boundary vertices (CAD vertex, else CAD edge, else nearest face), tags the
// triangles with the CAD face nearest to their centroid (tag 2 = the hole: the curved face) and
// lists the boundary-triangle edges whose endpoints lie on a common CAD edge as curve segments.
void classify_on_cad(TetMesh& mesh, const CadModel& model, int hole_face) {
  const double tol = 1e-9 * model.info.bbox_diagonal;
  std::vector<char> boundary(mesh.vertices.rows(), 0);
  for (Eigen::Index i = 0; i < mesh.boundary_triangles.size(); ++i) boundary[mesh.boundary_triangles.data()[i]] = 1;
  auto on_edge = [&](int edge, const Eigen::Vector3d& p, double* t) {
    try {
      const EdgePoint ep = project_to_edge(model, edge, p);
      if (t) *t = ep.t;
      return ep.distance <= tol;
    } catch (const Error&) {
      return false;  // degenerate edge
    }
  };
  for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v) {
    if (!boundary[v]) continue;
    const Eigen::Vector3d p = mesh.vertices.row(v).transpose();
    int dim = -1;
    for (int c = 1; c <= model.info.vertices && dim < 0; ++c)
      if ((vertex_point(model, c) - p).norm() <= tol) {
        dim = 0;
        mesh.vertex_on.entity(v) = c;
      }
    for (int e = 1; e <= model.info.edges && dim < 0; ++e) {
      double t;
      if (on_edge(e, p, &t)) {
        dim = 1;
        mesh.vertex_on.entity(v) = e;
        mesh.vertex_on.param(v, 0) = t;
      }
    }
    if (dim < 0) {
      double best = 1e300;
      for (int f = 1; f <= model.info.faces; ++f) {
        const FacePoint fp = project_to_face(model, f, p);
        if (fp.distance < best) {
          best = fp.distance;
          dim = 2;
          mesh.vertex_on.entity(v) = f;
          mesh.vertex_on.param.row(v) = fp.uv.transpose();
        }
      }
      ASSERT_LE(best, tol);
    }
    mesh.vertex_on.dim(v) = dim;
  }
  std::vector<std::array<int, 3>> segments;
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f) {
    if (mesh.boundary_face(f) == 2) {
      mesh.boundary_face(f) = hole_face;
    } else {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) c += mesh.vertices.row(mesh.boundary_triangles(f, k)).transpose() / 3;
      double best = 1e300;
      for (int face = 1; face <= model.info.faces; ++face) {
        if (face == hole_face) continue;
        const double d = project_to_face(model, face, c).distance;
        if (d < best) {
          best = d;
          mesh.boundary_face(f) = face;
        }
      }
    }
    for (int k = 0; k < 3; ++k) {
      int a = mesh.boundary_triangles(f, kTriEdge[k][0]), b = mesh.boundary_triangles(f, kTriEdge[k][1]);
      if (mesh.vertex_on.dim(a) > 1 || mesh.vertex_on.dim(b) > 1) continue;
      for (int e = 1; e <= model.info.edges; ++e)
        if (on_edge(e, mesh.vertices.row(a).transpose(), nullptr) && on_edge(e, mesh.vertices.row(b).transpose(), nullptr)) {
          segments.push_back({std::min(a, b), std::max(a, b), e});
          break;
        }
    }
  }
  std::sort(segments.begin(), segments.end());
  segments.erase(std::unique(segments.begin(), segments.end()), segments.end());
  mesh.curve_segments.resize(segments.size(), 2);
  mesh.segment_curve.resize(segments.size());
  for (size_t s = 0; s < segments.size(); ++s) {
    mesh.curve_segments.row(s) << segments[s][0], segments[s][1];
    mesh.segment_curve(s) = segments[s][2];
  }
}

int face_through(const CadModel& model, const Eigen::Vector3d& p) {
  for (int f = 1; f <= model.info.faces; ++f)
    if (project_to_face(model, f, p).distance < 1e-12) return f;
  return 0;
}

// Every curved boundary node of the result lies on its CAD entity.
double max_cad_distance(const CurvingResult& r, const CadModel& model) {
  double worst = 0;
  for (Eigen::Index f = 0; f < r.mesh.boundary_triangles.rows(); ++f)
    for (int k = 3; k < 6; ++k) {
      const int node = r.mesh.boundary_triangles(f, k);
      const Eigen::Vector3d p = r.mesh.nodes.row(node).transpose();
      const double d = r.mesh.node_dim(node) == 1 ? project_to_edge(model, r.mesh.node_entity(node), p).distance
                                                  : project_to_face(model, r.mesh.node_entity(node), p).distance;
      worst = std::max(worst, d);
    }
  return worst;
}

// The analytic target of edge (a, b): for the hole, the radial projection of the straight
// midpoint (orthogonal projection onto a sphere, or onto a cylinder in xy); else the midpoint.
// `project(xa, xb, mid, &expected)` returns whether the edge (xa, xb) is on the hole.
template <class Project>
void check_targets(const TetMesh& mesh, const BoundaryTargets& t, const Project& project) {
  int curved = 0;
  for (Eigen::Index b = 0; b < t.edges.rows(); ++b) {
    const Eigen::RowVector3d mid = 0.5 * (mesh.vertices.row(t.edges(b, 0)) + mesh.vertices.row(t.edges(b, 1)));
    Eigen::RowVector3d expected;
    if (project(mesh.vertices.row(t.edges(b, 0)), mesh.vertices.row(t.edges(b, 1)), mid, &expected)) ++curved;
    EXPECT_LT((t.midpoints.row(b) - expected).norm(), 1e-9) << "edge " << t.edges.row(b) << " dim " << t.dim(b);
  }
  EXPECT_GT(curved, 20);
}

// The box with a spherical void and its structured tet mesh, classified on the CAD.
class SphereInBox : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_GT(sphere, 0);
    classify_on_cad(mesh, model, sphere);
  }
  const CadModel model = box_minus(BRepPrimAPI_MakeSphere(gp_Pnt(0, 0, 0), kRadius).Shape());
  const int sphere = face_through(model, Eigen::Vector3d(kRadius, 0, 0));
  TetMesh mesh = test::sphere_in_box(6, kRadius, 3.0);
};

TEST_F(SphereInBox, TargetsOnTheSphere) {
  TargetStats stats;
  const BoundaryTargets t = compute_boundary_targets(mesh, model, TargetOptions{}, silent_log(), &stats);
  EXPECT_EQ(stats.straight, 0);
  EXPECT_GT(stats.curve_edges, 0);  // seam meridian and the box edges
  check_targets(mesh, t, [](const Eigen::RowVector3d& a, const Eigen::RowVector3d& b, const Eigen::RowVector3d& m,
                            Eigen::RowVector3d* e) {
    const bool inner = std::abs(a.norm() - kRadius) < 1e-12 && std::abs(b.norm() - kRadius) < 1e-12;
    *e = inner ? Eigen::RowVector3d(kRadius * m.normalized()) : m;
    return inner;
  });
  const CurvingResult r = curve_mesh(mesh, t, CurvingOptions{}, silent_log());
  EXPECT_TRUE(r.report.converged);
  EXPECT_LT(max_cad_distance(r, model), 1e-9 * model.info.bbox_diagonal);
  const CertificationResult c = certify(r.mesh.nodes, r.mesh.tets);
  EXPECT_EQ(c.valid, static_cast<int>(r.mesh.tets.rows()));
  // Curved nodes on the sphere face or its seam edge.
  int on_sphere = 0;
  for (Eigen::Index n = mesh.vertices.rows(); n < r.mesh.nodes.rows(); ++n)
    if (r.mesh.node_dim(n) == 2 && r.mesh.node_entity(n) == sphere) ++on_sphere;
  EXPECT_GT(on_sphere, 50);
}

// A target moved across its edge far enough to make a triangle thin (0 < ratio < 0.1) but not
// fold it: left alone with SlideOptions::below = 0, slid to a better ratio with below = 0.1.
TEST_F(SphereInBox, ThinTriangleIsSlidOnlyWhenAsked) {
  BoundaryTargets t = compute_boundary_targets(mesh, model, silent_log());
  const Points exact = t.midpoints;
  int moved = -1;
  double thin = 0;
  for (Eigen::Index b = 0; b < t.edges.rows() && moved < 0; ++b) {
    if (t.dim(b) != 2 || t.entity(b) != sphere) continue;
    const Eigen::Vector3d xa = mesh.vertices.row(t.edges(b, 0)).transpose(), xb = mesh.vertices.row(t.edges(b, 1)).transpose();
    const Eigen::Vector3d m = t.midpoints.row(b).transpose();
    const Eigen::Vector3d across = m.normalized().cross(xb - xa);
    for (double shift = 0.05; shift < 0.6 && moved < 0; shift += 0.01) {
      t.midpoints.row(b) = (kRadius * (m + shift * across).normalized()).transpose();
      const std::vector<double> ratios = boundary_triangle_jacobian_ratios(mesh, t);
      const double worst = *std::min_element(ratios.begin(), ratios.end());
      if (worst > 0 && worst < 0.1) {
        moved = static_cast<int>(b);
        thin = worst;
      }
    }
    if (moved < 0) t.midpoints.row(b) = exact.row(b);
  }
  ASSERT_GE(moved, 0) << "no sphere target makes a thin triangle when moved across: this test needs another mesh";
  BoundaryTargets untouched = t;
  const SlideStats folds_only = slide_folding_targets(mesh, model, SlideOptions{}, &untouched);
  EXPECT_EQ(folds_only.folded_before, 0);
  EXPECT_EQ(folds_only.slid, 0);
  EXPECT_EQ(untouched.midpoints, t.midpoints);
  SlideOptions thin_too;
  thin_too.below = 0.1;
  const SlideStats stats = slide_folding_targets(mesh, model, thin_too, &t);
  EXPECT_GE(stats.thin_before, 1);
  EXPECT_GE(stats.slid, 1);
  const std::vector<double> after = boundary_triangle_jacobian_ratios(mesh, t);
  EXPECT_GT(*std::min_element(after.begin(), after.end()), thin);
  EXPECT_NEAR(t.midpoints.row(moved).norm(), kRadius, 1e-12);
}

TEST(CurvingTargets, CylinderHoleWithClosedCircleEdges) {
  const CadModel model =
      box_minus(BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0, 0, -2), gp_Dir(0, 0, 1)), kRadius, 4).Shape());
  const int cylinder = face_through(model, Eigen::Vector3d(0, kRadius, 0));
  ASSERT_GT(cylinder, 0);
  TetMesh mesh = test::cylinder_in_box(6, kRadius, 1.0);  // graded 2: infeasible rim tets
  classify_on_cad(mesh, model, cylinder);
  TargetStats stats;
  const BoundaryTargets t = compute_boundary_targets(mesh, model, TargetOptions{}, silent_log(), &stats);
  EXPECT_EQ(stats.straight, 0);
  int circle_edges = 0;
  for (Eigen::Index b = 0; b < t.edges.rows(); ++b) {
    const Eigen::RowVector3d m = t.midpoints.row(b);
    if (t.dim(b) == 1 && std::abs(std::abs(m.z()) - 1) < 1e-12 && std::hypot(m.x(), m.y()) < 0.8) ++circle_edges;
  }
  EXPECT_EQ(circle_edges, 2 * 8);  // 8 segments on each of the two circles
  check_targets(mesh, t, [](const Eigen::RowVector3d& a, const Eigen::RowVector3d& b, const Eigen::RowVector3d& m,
                            Eigen::RowVector3d* e) {
    const Eigen::Vector2d xy(m.x(), m.y());
    const bool inner = std::abs(a.head<2>().norm() - kRadius) < 1e-12 && std::abs(b.head<2>().norm() - kRadius) < 1e-12;
    *e = m;
    if (inner) e->head<2>() = kRadius * xy.normalized().transpose();
    return inner;
  });
  const CurvingResult r = curve_mesh(mesh, t, CurvingOptions{}, silent_log());
  EXPECT_TRUE(r.report.converged);
  EXPECT_LT(max_cad_distance(r, model), 1e-9 * model.info.bbox_diagonal);
  EXPECT_EQ(certify(r.mesh.nodes, r.mesh.tets).valid, static_cast<int>(r.mesh.tets.rows()));
}

// A sphere target moved across its edge on the sphere (still on the CAD) folds a curved boundary
// triangle; slide_folding_targets moves it back along the sphere until no triangle folds, and every
// target stays on the sphere. Targets that fold nothing are not touched.
TEST_F(SphereInBox, FoldingTargetIsSlidAlongTheFace) {
  BoundaryTargets t = compute_boundary_targets(mesh, model, silent_log());
  for (double r : boundary_triangle_jacobian_ratios(mesh, t)) ASSERT_GT(r, 0);
  const Points exact = t.midpoints;
  int moved = -1;
  for (Eigen::Index b = 0; b < t.edges.rows() && moved < 0; ++b) {
    if (t.dim(b) != 2 || t.entity(b) != sphere) continue;
    const Eigen::Vector3d xa = mesh.vertices.row(t.edges(b, 0)).transpose(), xb = mesh.vertices.row(t.edges(b, 1)).transpose();
    const Eigen::Vector3d m = t.midpoints.row(b).transpose();
    const Eigen::Vector3d across = m.normalized().cross(xb - xa);  // on the tangent plane, normal to the edge
    t.midpoints.row(b) = (kRadius * (m + 0.45 * across).normalized()).transpose();
    const std::vector<double> ratios = boundary_triangle_jacobian_ratios(mesh, t);
    if (*std::min_element(ratios.begin(), ratios.end()) <= 0) moved = static_cast<int>(b);
    else t.midpoints.row(b) = exact.row(b);
  }
  ASSERT_GE(moved, 0) << "no sphere target folds its triangle when moved across: this test needs another mesh";
  const SlideStats stats = slide_folding_targets(mesh, model, SlideOptions{}, &t);
  EXPECT_GE(stats.folded_before, 1);
  EXPECT_EQ(stats.folded_after, 0);
  EXPECT_GE(stats.slid, 1);
  for (double r : boundary_triangle_jacobian_ratios(mesh, t)) EXPECT_GT(r, 0);
  EXPECT_NEAR(t.midpoints.row(moved).norm(), kRadius, 1e-12);
  EXPECT_GT((t.midpoints.row(moved) - exact.row(moved)).norm(), 0);
  int changed = 0;
  for (Eigen::Index b = 0; b < t.edges.rows(); ++b) {
    if (t.midpoints.row(b) == exact.row(b) || b == moved) continue;
    ++changed;
    EXPECT_NEAR(t.midpoints.row(b).norm(), kRadius, 1e-12) << "slid target " << b << " left the sphere";
  }
  EXPECT_LE(changed, 4);  // only the folded triangles' other edges may move
}

// The same at P3 (slide_folding_order_p_targets): a sphere edge node moved across its edge on the
// sphere (its (u, v) with it) until a curved P3 boundary triangle folds is slid back along the
// sphere until none folds; every slid node stays on the sphere, with (u, v) that give its position.
TEST_F(SphereInBox, FoldingOrderPTargetIsSlidAlongTheFace) {
  const OrderPLayout layout = order_p_layout(mesh, 3);
  OrderPTargets t = place_order_p_nodes(mesh, layout, model, TargetOptions{}, silent_log());
  const TriBasis basis = make_tri_basis(3);
  auto worst_spread = [&] {
    double worst = HUGE_VAL;
    for (Eigen::Index f = 0; f < layout.tri_nodes.rows(); ++f) {
      Eigen::Matrix<double, Eigen::Dynamic, 3> x(layout.tri_nodes.cols(), 3);
      for (Eigen::Index k = 0; k < x.rows(); ++k) x.row(k) = t.position.row(layout.tri_nodes(f, k));
      worst = std::min(worst, curved_triangle_spread(basis, x));
    }
    return worst;
  };
  ASSERT_GT(worst_spread(), 0);
  Tags dim, entity;
  classify_order_p_nodes(mesh, layout, &dim, &entity);
  const std::vector<MultiIndex> lattice = tri_lattice(3);
  const Points exact = t.position;
  int moved = -1;
  for (Eigen::Index f = 0; f < layout.tri_nodes.rows() && moved < 0; ++f)
    for (Eigen::Index k = 3; k < 9 && moved < 0; ++k) {  // the triangle's edge nodes
      const int node = layout.tri_nodes(f, k);
      if (dim(node) != 2 || entity(node) != sphere || t.unplaced[node]) continue;
      int ends[2], n = 0;
      for (int c = 0; c < 3; ++c)
        if (lattice[k][c] > 0) ends[n++] = mesh.boundary_triangles(f, c);
      const Eigen::Vector3d xa = mesh.vertices.row(ends[0]).transpose(), xb = mesh.vertices.row(ends[1]).transpose();
      const Eigen::Vector3d m = exact.row(node).transpose(), across = m.normalized().cross(xb - xa);
      const Eigen::RowVector2d uv = t.param.row(node);
      for (double shift = 0.1; shift < 0.6 && moved < 0; shift += 0.05) {
        t.position.row(node) = (kRadius * (m + shift * across).normalized()).transpose();
        t.param.row(node) = project_to_face(model, sphere, t.position.row(node).transpose()).uv.transpose();
        if (worst_spread() <= 0) moved = node;
      }
      if (moved < 0) t.position.row(node) = exact.row(node), t.param.row(node) = uv;
    }
  ASSERT_GE(moved, 0) << "no sphere edge node folds a triangle when moved across: this test needs another mesh";
  const Points before = t.position;
  std::vector<int> slid;
  const SlideStats stats = slide_folding_order_p_targets(mesh, layout, model, SlideOptions{}, &t, &slid);
  EXPECT_GE(stats.folded_before, 1);
  EXPECT_EQ(stats.folded_after, 0);
  EXPECT_EQ(stats.slid, static_cast<int>(slid.size()));
  EXPECT_TRUE(std::find(slid.begin(), slid.end(), moved) != slid.end());
  EXPECT_GT(worst_spread(), 0);
  for (int node = 0; node < layout.num_nodes; ++node) {
    const bool listed = std::find(slid.begin(), slid.end(), node) != slid.end();
    EXPECT_EQ(listed, t.position.row(node) != before.row(node)) << "node " << node;
    if (!listed) continue;
    EXPECT_EQ(entity(node), sphere) << "slid node " << node << " is not on the sphere";
    EXPECT_NEAR(t.position.row(node).norm(), kRadius, 1e-12) << "slid node " << node << " left the sphere";
    const Eigen::Vector3d at = face_point(model, sphere, t.param.row(node).transpose());
    EXPECT_LT((at - t.position.row(node).transpose()).norm(), 1e-12) << "slid node " << node << ": (u, v) elsewhere";
  }
  EXPECT_LE(slid.size(), 12u);  // the folded triangles' nodes only
}

}  // namespace
}  // namespace curvemesh
