// curving/band: element layers around the moving nodes, the nodes held fixed outside, and the
// curving loop restricted to the band (zero motion outside it, still valid).
#include <gtest/gtest.h>

#include <cmath>

#include "curvemesh/curving/band.h"
#include "curvemesh/curving/control_net.h"
#include "curvemesh/curving/curving.h"
#include "curvemesh/quality/certify.h"
#include "curving_test_meshes.h"

namespace curvemesh {
namespace {

// Elements sharing at least one control node with an element in `set` (or in it).
std::vector<char> grow(const Tets10& nodes, int num_nodes, const std::vector<char>& set) {
  std::vector<char> marked(num_nodes, 0), out(set.size(), 0);
  for (Eigen::Index t = 0; t < nodes.rows(); ++t)
    if (set[t])
      for (int k = 0; k < 10; ++k) marked[nodes(t, k)] = 1;
  for (Eigen::Index t = 0; t < nodes.rows(); ++t)
    for (int k = 0; k < 10; ++k) out[t] = out[t] || marked[nodes(t, k)];
  return out;
}

TEST(CurvingBand, LayersGrowByNodeAdjacency) {
  const TetMesh mesh = test::cube_mesh(6);
  const ControlNet net = build_control_net(mesh);
  std::vector<char> moving(net.num_nodes(), 0);
  moving[net.tet_nodes(0, 7)] = 1;  // one edge node of element 0
  const std::vector<char> one = band_elements(net.tet_nodes, net.num_nodes(), moving, 1);
  int count1 = 0;
  for (Eigen::Index t = 0; t < net.tet_nodes.rows(); ++t) {
    bool uses = false;
    for (int k = 0; k < 10; ++k) uses = uses || moving[net.tet_nodes(t, k)];
    EXPECT_EQ(one[t] != 0, uses) << t;
    count1 += one[t];
  }
  EXPECT_GE(count1, 2);  // an edge is shared by several elements
  const std::vector<char> three = band_elements(net.tet_nodes, net.num_nodes(), moving, 3);
  EXPECT_EQ(three, grow(net.tet_nodes, net.num_nodes(), grow(net.tet_nodes, net.num_nodes(), one)));
  const std::vector<char> all = band_elements(net.tet_nodes, net.num_nodes(), moving, 0);
  EXPECT_EQ(std::count(all.begin(), all.end(), 1), net.tet_nodes.rows());
  // Nothing moves: empty band.
  const std::vector<char> none = band_elements(net.tet_nodes, net.num_nodes(), std::vector<char>(net.num_nodes(), 0), 3);
  EXPECT_EQ(std::count(none.begin(), none.end(), 1), 0);

  // Fixed nodes: every node of an element outside the band; band nodes keep their flag.
  std::vector<char> fixed(net.num_nodes(), 0);
  fixed[net.tet_nodes(0, 0)] = 1;
  const std::vector<char> f = band_fixed_nodes(net.tet_nodes, three, fixed);
  for (Eigen::Index t = 0; t < net.tet_nodes.rows(); ++t)
    for (int k = 0; k < 10; ++k)
      if (!three[t]) EXPECT_EQ(f[net.tet_nodes(t, k)], 1);
  int free_count = 0;
  for (int i = 0; i < net.num_nodes(); ++i) {
    if (fixed[i]) EXPECT_EQ(f[i], 1);
    free_count += !f[i];
  }
  EXPECT_GT(free_count, 0);
}

TEST(CurvingBand, CurvingMovesOnlyTheBandAndStaysValid) {
  const int n = 8;
  const TetMesh mesh = test::cube_mesh(n);
  const BoundaryTargets targets = test::top_face_bulge_targets(mesh, 0.6 / n);
  CurvingOptions options;
  options.band_layers = 2;
  const CurvingResult r = curve_mesh(mesh, targets, options, silent_log());
  ASSERT_TRUE(r.report.converged);
  EXPECT_GT(r.report.band_elements, 0);
  EXPECT_LT(r.report.band_elements, mesh.tets.rows());
  const CertificationResult c = certify(r.mesh.nodes, r.mesh.tets);
  EXPECT_EQ(c.valid, static_cast<int>(r.mesh.tets.rows()));
  // Nodes farther than 2 layers of cells (each ≤ sqrt(3)/n across) from the top face stay put.
  const ControlNet net = build_control_net(mesh);
  const Points straight = straight_control_points(mesh.vertices, net.edges.edges);
  double far_motion = 0;
  int far_nodes = 0;
  for (int i = 0; i < net.num_nodes(); ++i)
    if (straight(i, 2) < 1 - 2.0 * std::sqrt(3.0) / n - 1e-9) {
      far_motion = std::max(far_motion, (r.control_points.row(i) - straight.row(i)).norm());
      ++far_nodes;
    }
  EXPECT_GT(far_nodes, 0);
  EXPECT_EQ(far_motion, 0.0);
  // The whole-mesh solve moves those nodes too, and is valid as well.
  options.band_layers = 0;
  const CurvingResult whole = curve_mesh(mesh, targets, options, silent_log());
  ASSERT_TRUE(whole.report.converged);
  EXPECT_EQ(whole.report.band_elements, mesh.tets.rows());
  EXPECT_EQ(certify(whole.mesh.nodes, whole.mesh.tets).valid, static_cast<int>(mesh.tets.rows()));
  double whole_far = 0;
  for (int i = 0; i < net.num_nodes(); ++i)
    if (straight(i, 2) < 1 - 2.0 * std::sqrt(3.0) / n - 1e-9)
      whole_far = std::max(whole_far, (whole.control_points.row(i) - straight.row(i)).norm());
  EXPECT_GT(whole_far, 0.0);
}

}  // namespace
}  // namespace curvemesh

namespace curvemesh {
namespace {

struct CornerCase {
  TetMesh mesh = test::cube_mesh(3);
  int v = 0, b = 0, c = 0;
  BoundaryTargets targets;
  // (P_vb - v) x (P_vc - v) . n0 / straight value of the curved triangle's corner at v.
  double corner(const Points& control) const {
    const MeshEdges e = mesh_edges(mesh.tets, mesh.boundary_triangles);
    const int nv = static_cast<int>(mesh.vertices.rows());
    const Eigen::RowVector3d xv = mesh.vertices.row(v), xb = mesh.vertices.row(b), xc = mesh.vertices.row(c);
    const Eigen::RowVector3d pb = control.row(nv + find_edge(e.edges, v, b)), pc = control.row(nv + find_edge(e.edges, v, c));
    const Eigen::RowVector3d n0 = (xb - xv).cross(xc - xv);
    return (pb - xv).cross(pc - xv).dot(n0) / (0.25 * n0.squaredNorm());
  }
};

// Two edges of boundary triangle 0 leaving its corner v, with mid-node targets moved in the plane
// toward each other's side by `shift` of the opposite chord: the corner value becomes 1 - 8 shift.
CornerCase corner_case(double shift) {
  CornerCase k;
  const Eigen::Index f = 0;
  k.v = k.mesh.boundary_triangles(f, 0), k.b = k.mesh.boundary_triangles(f, 1), k.c = k.mesh.boundary_triangles(f, 2);
  BoundaryTargets& t = k.targets;
  t.edges.resize(2, 2);
  t.edges << std::min(k.v, k.b), std::max(k.v, k.b), std::min(k.v, k.c), std::max(k.v, k.c);
  const Eigen::RowVector3d xv = k.mesh.vertices.row(k.v), xb = k.mesh.vertices.row(k.b), xc = k.mesh.vertices.row(k.c);
  t.midpoints.resize(2, 3);
  t.midpoints.row(0) = 0.5 * (xv + xb) + shift * (xc - xb);
  t.midpoints.row(1) = 0.5 * (xv + xc) + shift * (xb - xc);
  t.dim = Tags::Constant(2, 2);
  t.entity = Tags::Ones(2);
  return k;
}

// A corner that only gets thin (0 < value < face_corner_floor) stays exact when the loop converges.
TEST(CurvingBand, ThinFaceCornerTargetsStayExact) {
  const CornerCase k = corner_case(0.11875);  // corner value 0.05
  CurvingOptions options;
  options.face_corner_floor = 0.1;
  const CurvingResult r = curve_mesh(k.mesh, k.targets, options, silent_log());
  ASSERT_TRUE(r.report.converged);
  EXPECT_EQ(r.report.relaxed_edges, 0);
  EXPECT_EQ(r.report.boundary_gap_max, 0);
  EXPECT_NEAR(k.corner(r.control_points), 0.05, 1e-9);
  EXPECT_EQ(certify(r.mesh.nodes, r.mesh.tets).valid, static_cast<int>(k.mesh.tets.rows()));
}

// The targets swapped past each other fold the curved triangle at v (as when two CAD curves are
// tangent there): they are pulled back until the corner keeps face_corner_floor of the straight one.
TEST(CurvingBand, FoldedFaceCornerTargetsArePulledBack) {
  const CornerCase k = corner_case(0.4);  // corner value -2.2
  const TetMesh& mesh = k.mesh;
  CurvingOptions options;
  options.allow_partial = true;
  options.face_corner_floor = 0;
  const CurvingResult raw = curve_mesh(mesh, k.targets, options, silent_log());
  EXPECT_EQ(raw.report.relaxed_edges, 0);
  EXPECT_LT(k.corner(raw.control_points), 0.1);
  options.face_corner_floor = 0.1;
  const CurvingResult r = curve_mesh(mesh, k.targets, options, silent_log());
  EXPECT_EQ(r.report.relaxed_edges, 2);
  ASSERT_TRUE(r.report.converged);
  EXPECT_NEAR(k.corner(r.control_points), 0.1, 1e-6);
  EXPECT_EQ(certify(r.mesh.nodes, r.mesh.tets).valid, static_cast<int>(mesh.tets.rows()));
}

}  // namespace
}  // namespace curvemesh
