// Geometric fidelity against in-memory OCCT shapes: a P2 icosphere on a BRepPrimAPI sphere
// (curved vs straight triangles, checked against the analytic distance to the sphere), and
// nodes offset by known distances from the edges and vertices of a box.
#include <gtest/gtest.h>

#include <BRepBuilderAPI_NurbsConvert.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeSphere.hxx>

#include <Eigen/Geometry>
#include <map>
#include <vector>

#include "cad/occt_model.h"
#include "curvemesh/core/error.h"
#include "curvemesh/quality/fidelity.h"

using namespace curvemesh;

namespace {

CadModel model_of(const TopoDS_Shape& shape) {
  CadInfo seed;
  seed.format = "step";
  seed.units = "mm";
  return make_cad_model(shape, seed, CadOptions{});
}

// Icosphere of radius r with `levels` subdivisions, as P2 boundary triangles on face 1;
// mid-nodes on the sphere (curved) or at edge midpoints (straight).
QuadraticTetMesh icosphere(double r, int levels, bool curved) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                                    {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p = p.normalized();
  auto midpoint = [&](std::map<std::pair<int, int>, int>& cache, int a, int b, bool project) {
    const auto key = std::minmax(a, b);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    Eigen::Vector3d m = 0.5 * (v[a] + v[b]);
    if (project) m.normalize();
    v.push_back(m);
    return cache[key] = static_cast<int>(v.size()) - 1;
  };
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> cache;
    std::vector<std::array<int, 3>> next;
    for (const auto& t : f) {
      const int a = midpoint(cache, t[0], t[1], true), b = midpoint(cache, t[1], t[2], true),
                c = midpoint(cache, t[2], t[0], true);
      next.push_back({t[0], a, c});
      next.push_back({t[1], b, a});
      next.push_back({t[2], c, b});
      next.push_back({a, b, c});
    }
    f = next;
  }
  std::map<std::pair<int, int>, int> cache;
  QuadraticTetMesh m;
  m.boundary_triangles.resize(f.size(), 6);
  for (size_t t = 0; t < f.size(); ++t) {
    for (int k = 0; k < 3; ++k) m.boundary_triangles(t, k) = f[t][k];
    for (int k = 0; k < 3; ++k)
      m.boundary_triangles(t, 3 + k) = midpoint(cache, f[t][kTriEdge[k][0]], f[t][kTriEdge[k][1]], curved);
  }
  m.nodes.resize(v.size(), 3);
  for (size_t i = 0; i < v.size(); ++i) m.nodes.row(i) = r * v[i].transpose();
  m.boundary_face = Tags::Ones(f.size());
  m.node_dim = Tags::Constant(v.size(), 2);
  m.node_entity = Tags::Ones(v.size());
  return m;
}

// Analytic max distance to the sphere over the same samples, per triangle.
Eigen::VectorXd analytic_deviation(const QuadraticTetMesh& m, double r, bool curved_map, int degree) {
  const auto s = triangle_sample_points(degree);
  Eigen::VectorXd out(m.boundary_triangles.rows());
  for (Eigen::Index t = 0; t < out.size(); ++t) {
    double worst = 0;
    for (Eigen::Index k = 0; k < s.rows(); ++k) {
      const Eigen::Vector3d l = s.row(k).transpose();
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d x = m.nodes.row(m.boundary_triangles(t, i)).transpose();
        p += curved_map ? l(i) * (2 * l(i) - 1) * x : l(i) * x;
      }
      if (curved_map)
        for (int e = 0; e < 3; ++e)
          p += 4 * l(kTriEdge[e][0]) * l(kTriEdge[e][1]) * m.nodes.row(m.boundary_triangles(t, 3 + e)).transpose();
      worst = std::max(worst, std::abs(p.norm() - r));
    }
    out(t) = worst;
  }
  return out;
}

}  // namespace

// The same on the sphere converted to NURBS (the cached B-spline evaluator), with every node's own
// (u, v): each sample's foot is then searched from the P2 map of the nodes' parameters, across the
// seam and next to the poles too, and still measures the analytic distance.
TEST(QualityFidelity, NodeParametersSeedTheSamplesOnNurbsSphere) {
  const double r = 2.0;
  const CadModel model = model_of(BRepBuilderAPI_NurbsConvert(BRepPrimAPI_MakeSphere(r).Shape(), Standard_True).Shape());
  ASSERT_EQ(model.info.faces, 1);
  QuadraticTetMesh curved = icosphere(r, 2, true);
  curved.node_param.resize(curved.nodes.rows(), 2);
  for (Eigen::Index i = 0; i < curved.nodes.rows(); ++i)
    curved.node_param.row(i) = project_to_face(model, 1, curved.nodes.row(i).transpose()).uv.transpose();
  const FidelityReport c = geometric_fidelity(model, curved);
  EXPECT_LT(c.max_node_distance_rel, 1e-12);
  const Eigen::VectorXd ac = analytic_deviation(curved, r, true, 6), as = analytic_deviation(curved, r, false, 6);
  for (Eigen::Index t = 0; t < ac.size(); ++t) {
    ASSERT_NEAR(c.triangle_curved_deviation(t), ac(t), 1e-9 * ac(t) + 1e-14 * r) << t;
    ASSERT_NEAR(c.triangle_straight_deviation(t), as(t), 1e-9 * as(t) + 1e-14 * r) << t;
  }
}

TEST(QualityFidelity, CurvedIcosphereOnSphere) {
  const double r = 2.0;
  const CadModel model = model_of(BRepPrimAPI_MakeSphere(r).Shape());
  ASSERT_EQ(model.info.faces, 1);
  const QuadraticTetMesh curved = icosphere(r, 2, true), straight = icosphere(r, 2, false);
  const FidelityReport c = geometric_fidelity(model, curved), s = geometric_fidelity(model, straight);
  EXPECT_EQ(c.triangles_checked, 320);
  EXPECT_EQ(c.nodes_checked, curved.nodes.rows());
  // All curved nodes lie on the sphere; straight mid-nodes do not.
  EXPECT_LT(c.max_node_distance_rel, 1e-9);
  EXPECT_GT(s.max_node_distance, 1e-3 * r);
  // Per triangle, the sampled deviations equal the analytic distance to the sphere.
  const Eigen::VectorXd ac = analytic_deviation(curved, r, true, 6), as = analytic_deviation(curved, r, false, 6);
  for (Eigen::Index t = 0; t < ac.size(); ++t) {
    ASSERT_NEAR(c.triangle_curved_deviation(t), ac(t), 1e-9 * r) << t;
    ASSERT_NEAR(c.triangle_straight_deviation(t), as(t), 1e-9 * r) << t;
  }
  // P2 geometry approximates the sphere far better than the straight triangles.
  EXPECT_LT(c.max_curved_deviation, 0.1 * c.max_straight_deviation);
  EXPECT_NEAR(c.max_curved_deviation_rel * model.info.bbox_diagonal, c.max_curved_deviation, 1e-15);
  EXPECT_GT(c.mean_straight_deviation_rel, c.mean_curved_deviation_rel);
  EXPECT_LE(c.mean_curved_deviation_rel, c.max_curved_deviation_rel);
  // Thread count does not change anything (320 triangles: several chunks).
  FidelityOptions one;
  one.threads = 1;
  const FidelityReport c1 = geometric_fidelity(model, curved, one);
  for (int threads : {2, 3}) {
    FidelityOptions more;
    more.threads = threads;
    const FidelityReport cn = geometric_fidelity(model, curved, more);
    EXPECT_EQ(c1.triangle_curved_deviation, cn.triangle_curved_deviation) << threads << " threads";
    EXPECT_EQ(c1.triangle_straight_deviation, cn.triangle_straight_deviation) << threads << " threads";
    EXPECT_EQ(c1.node_distance, cn.node_distance) << threads << " threads";
  }
}

TEST(QualityFidelity, NodesOffsetFromBoxEdgesAndVertices) {
  const CadModel model = model_of(BRepPrimAPI_MakeBox(1.0, 2.0, 3.0).Shape());
  ASSERT_EQ(model.info.edges, 12);
  ASSERT_EQ(model.info.vertices, 8);
  QuadraticTetMesh m;
  m.nodes.resize(20, 3);
  m.node_dim.resize(20);
  m.node_entity.resize(20);
  std::vector<double> expected;
  for (int e = 1; e <= 12; ++e) {
    const Eigen::Vector2d range = edge_range(model, e);
    const double tm = 0.5 * (range(0) + range(1)), h = 1e-3 * (range(1) - range(0));
    const Eigen::Vector3d p = edge_point(model, e, tm);
    const Eigen::Vector3d tangent = (edge_point(model, e, tm + h) - edge_point(model, e, tm - h)).normalized();
    const Eigen::Vector3d normal = tangent.unitOrthogonal();
    const double delta = 1e-3 * e;
    m.nodes.row(e - 1) = (p + delta * normal).transpose();
    m.node_dim(e - 1) = 1;
    m.node_entity(e - 1) = e;
    expected.push_back(delta);
  }
  for (int v = 1; v <= 8; ++v) {
    const double delta = 1e-4 * v;
    m.nodes.row(11 + v) = (vertex_point(model, v) + Eigen::Vector3d(0, delta, 0)).transpose();
    m.node_dim(11 + v) = 0;
    m.node_entity(11 + v) = v;
    expected.push_back(delta);
  }
  m.boundary_triangles.resize(0, 6);
  m.boundary_face.resize(0);
  const FidelityReport r = geometric_fidelity(model, m);
  EXPECT_EQ(r.nodes_checked, 20);
  for (int i = 0; i < 20; ++i) EXPECT_NEAR(r.node_distance(i), expected[i], 1e-10) << i;
  EXPECT_NEAR(r.max_node_distance, 0.012, 1e-10);
  EXPECT_EQ(r.worst_node, 11);
  // An out-of-range CAD id is an error, not a silent zero.
  m.node_entity(0) = 13;
  EXPECT_THROW(geometric_fidelity(model, m), Error);
}

// Node distances start from the nodes' own CAD parameters (node_param) but do not trust them:
// with the right parameters, wrong ones (the antipode, a far edge parameter, NaN) or none, every node
// gets the same distance, 0 on the CAD and the offset off it.
TEST(QualityFidelity, NodeParametersSeedButDoNotDecide) {
  const double r = 2.0;
  const CadModel model = model_of(BRepPrimAPI_MakeSphere(r).Shape());
  QuadraticTetMesh m = icosphere(r, 1, true);
  const Eigen::Index nn = m.nodes.rows();
  std::vector<double> expected(nn, 0.0);
  for (Eigen::Index i = 0; i < nn; i += 3) {  // every third node off the sphere, radially
    expected[i] = 1e-3 * (1 + i % 7);
    m.nodes.row(i) *= (r + expected[i]) / r;
  }
  Params right(nn, 2), wrong(nn, 2), none, nan = Params::Constant(nn, 2, std::nan(""));
  for (Eigen::Index i = 0; i < nn; ++i) {
    right.row(i) = project_to_face(model, 1, m.nodes.row(i).transpose()).uv.transpose();
    wrong.row(i) = project_to_face(model, 1, -m.nodes.row(i).transpose()).uv.transpose();
  }
  for (const Params* params : {&right, &wrong, &none, &nan}) {
    m.node_param = *params;
    const FidelityReport f = geometric_fidelity(model, m);
    for (Eigen::Index i = 0; i < nn; ++i) ASSERT_NEAR(f.node_distance(i), expected[i], 1e-12 * r) << i;
  }
  // Edge nodes: a parameter at the far end of a box edge does not change its distance either.
  const CadModel box = model_of(BRepPrimAPI_MakeBox(1.0, 2.0, 3.0).Shape());
  QuadraticTetMesh e;
  e.nodes.resize(12, 3);
  e.node_dim = Tags::Constant(12, 1);
  e.node_entity.resize(12);
  e.node_param = Params::Zero(12, 2);
  for (int k = 1; k <= 12; ++k) {
    const Eigen::Vector2d range = edge_range(box, k);
    e.nodes.row(k - 1) = edge_point(box, k, 0.3 * range(0) + 0.7 * range(1)).transpose();
    e.node_entity(k - 1) = k;
    e.node_param(k - 1, 0) = range(0);
  }
  e.boundary_triangles.resize(0, 6);
  e.boundary_face.resize(0);
  EXPECT_LT(geometric_fidelity(box, e).max_node_distance, 1e-12);
}
