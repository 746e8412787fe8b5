// Curved P2 triangle meshes (issue 16): --surface-only on the corpus's open shells and on a closed
// sample, 2D domains (the notched-plate sample; the trefoil sample with a boundary layer), the files
// read back by Gmsh and meshio, and CalculiX plane-strain runs. The validity and the distances to the CAD are measured here again
// from the mesh alone (bezier.h's coefficients, unseeded projections), not taken from the run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.h"
#include "curvemesh/bezier/bezier.h"
#include "curvemesh/pipeline/surface_run.h"
#include "freecad_test_support.h"

namespace curvemesh::testing {
namespace {

const std::string kPlate = std::string(CURVEMESH_SAMPLES_DIR) + "/2d/notched_plate.step";
// Coarse and without curvature refinement: straight triangles along the notch whose curved edge
// crosses the element when only the boundary is curved.
const std::string kPlateOptions = "--segments-per-circle 0 --relative-size 0.1";
// A 2D boundary layer around the trefoil (CAD edge 5): 10 layers, first height 0.05, growth 1.3;
// when only the boundary is curved, the wall's mid-nodes cross the thin first layer.
const std::string kTrefoil = std::string(CURVEMESH_SAMPLES_DIR) + "/2d/trefoil_in_square.step";
const std::string kTrefoilOptions =
    "--size 8 --segments-per-circle 16 --bl-faces 5 --bl-layers 10 --bl-first 0.05 --bl-growth 1.3";

Log quiet() {
  Log log;
  log.level = LogLevel::quiet;
  return log;
}

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_text(path)); }

CommandResult cli(const std::string& input, const std::string& output, const std::string& options) {
  return run_command(curvemesh_binary() + " " + shell_quote(input) + " -o " + shell_quote(output) + " -q " + options);
}

// Smallest Bézier coefficient of the normal Jacobian over the straight one, per triangle, from the
// nodes alone: against the straight triangle's normal, or `plane` when given.
double min_ratio(const QuadraticTriMesh& m, const Eigen::Vector3d* plane, int* invalid) {
  double worst = 1e300;
  *invalid = 0;
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f) {
    Tri6Nodes x;
    for (int k = 0; k < 6; ++k) x.row(k) = m.nodes.row(m.triangles(f, k));
    const Eigen::Vector3d n = plane ? *plane : tri_straight_normal(x);
    const double straight = (x.row(1) - x.row(0)).cross(x.row(2) - x.row(0)).dot(n.transpose());
    double r = 1e300;
    for (double c : tri_jacobian_bezier(x, n)) r = std::min(r, c / straight);
    *invalid += !(r > 0 && straight > 0);
    worst = std::min(worst, r);
  }
  return worst;
}

// Largest distance of a node to its CAD entity (the face inside which it lies, the edge or the
// vertex it is on; unseeded projections, not the run's parameters), over the diagonal. A node on a
// CAD edge is measured to the edge: sewn faces (t106 closes at 1e-4 x diagonal) do not meet
// exactly, so an edge lies within the sewing tolerance of its faces, not on both.
double max_distance_to_cad(const CadModel& cad, const QuadraticTriMesh& m) {
  double worst = 0;
  for (Eigen::Index n = 0; n < m.nodes.rows(); ++n) {
    const Eigen::Vector3d x = m.nodes.row(n).transpose();
    const int e = m.node_entity(n);
    const double d = m.node_dim(n) == 0   ? (vertex_point(cad, e) - x).norm()
                     : m.node_dim(n) == 1 ? project_to_edge(cad, e, x).distance
                                          : project_to_face(cad, e, x).distance;
    worst = std::max(worst, d);
  }
  return worst / cad.info.bbox_diagonal;
}

PipelineOptions options_for(const std::string& input) {
  PipelineOptions o;
  o.input = input;
  o.threads = 2;
  return o;
}

class OpenShell : public ::testing::TestWithParam<const char*> {};

TEST_P(OpenShell, CertifiedWithEveryNodeOnTheCad) {
  const std::string path = std::string(CURVEMESH_CAD_REAL_DIR) + "/" + GetParam();
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "corpus absent: " << path;
  const SurfaceRunResult r = run_triangle_pipeline(options_for(path), TriangleMode::surface, quiet());
  ASSERT_GT(r.mesh.triangles.rows(), 100);
  int invalid = 0;
  const double ratio = min_ratio(r.mesh, nullptr, &invalid);
  EXPECT_EQ(invalid, 0) << "min ratio " << ratio;
  EXPECT_FALSE(triangle_certification_error(r));
  EXPECT_EQ(r.straight_nodes, 0);
  EXPECT_LT(max_distance_to_cad(r.cad, r.mesh), 1e-9);
  // The curved mesh follows the CAD: its edge nodes are not all at the straight midpoints.
  int curved = 0;
  for (Eigen::Index f = 0; f < r.mesh.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::RowVector3d mid = 0.5 * (r.mesh.nodes.row(r.mesh.triangles(f, kTriEdge[k][0])) +
                                            r.mesh.nodes.row(r.mesh.triangles(f, kTriEdge[k][1])));
      curved += (r.mesh.nodes.row(r.mesh.triangles(f, 3 + k)) - mid).norm() > 1e-6 * r.cad.info.bbox_diagonal;
    }
  EXPECT_GT(curved, r.mesh.triangles.rows() / 10);
}

INSTANTIATE_TEST_SUITE_P(Corpus, OpenShell,
                         ::testing::Values("bad_fillets_only_open_shell.stp", "bad_sunglasses_lens_surfaces.igs",
                                           "bad_t106_blade_surfaces.step"));

TEST(OpenShellCli, NeedsSurfaceOnlyElseExit3) {
  for (const char* name : {"bad_fillets_only_open_shell.stp", "bad_sunglasses_lens_surfaces.igs"}) {
    const std::string path = std::string(CURVEMESH_CAD_REAL_DIR) + "/" + name;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "corpus absent: " << path;
    const std::string dir = fresh_temp_dir(std::string("open_") + name);
    const CommandResult volume = cli(path, dir + "/out.msh", "");
    EXPECT_EQ(volume.exit_code, 3) << volume.output;
    EXPECT_NE(volume.output.find("no closed solid"), std::string::npos) << volume.output;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out.msh"));
    const CommandResult surface = cli(path, dir + "/out.msh", "--surface-only --report " + shell_quote(dir + "/r.json"));
    ASSERT_EQ(surface.exit_code, 0) << surface.output;
    const auto report = read_json(dir + "/r.json");
    EXPECT_EQ(report["mode"], "surface");
    EXPECT_EQ(report["quality"]["certified_invalid"], 0);
    EXPECT_LT(report["geometry"]["max_node_distance_rel"].get<double>(), 1e-9);
  }
}

TEST(TriangleCli, BadCombinationsAreUsageOrInputErrors) {
  const std::string dir = fresh_temp_dir("tri_errors");
  const std::string torus = std::string(CURVEMESH_SAMPLES_DIR) + "/torus.step";
  EXPECT_EQ(cli(torus, dir + "/t.msh", "--dim 2").exit_code, 3);  // not a planar domain
  EXPECT_EQ(cli(torus, dir + "/t.msh", "--surface-only --dim 2").exit_code, 2);
  EXPECT_EQ(cli(torus, dir + "/t.msh", "--surface-only --order 1").exit_code, 2);
  EXPECT_EQ(cli(torus, dir + "/t.inp", "--surface-only --partitions 2").exit_code, 2);
  EXPECT_EQ(cli(torus, dir + "/t.msh", "--surface-only --bl-faces 1 --bl-first 0.1").exit_code, 2);
  EXPECT_EQ(cli(kTrefoil, dir + "/t.msh", "--bl-faces 1 --bl-first 0.1").exit_code, 2);  // a square side: no loop
  EXPECT_EQ(cli(kTrefoil, dir + "/t.msh", "--bl-faces 9 --bl-first 0.1").exit_code, 2);  // no such edge
  EXPECT_EQ(cli(kTrefoil, dir + "/t.msh", "--bl-faces 5").exit_code, 2);                 // no height
  EXPECT_EQ(cli(kTrefoil, dir + "/t.msh", "--bl-faces 5 --bl-thickness 30").exit_code, 4);  // through the square
  EXPECT_EQ(count_files(dir), 0);
}

// Every format written (MSH ASCII and binary) for the closed torus meshed as a surface, the 2D plate
// and the layered trefoil, read back by Gmsh and meshio (tests/check_tri_mesh_files.py).
TEST(TriangleFiles, GmshAndMeshioReadEveryFormat) {
  const std::string torus = std::string(CURVEMESH_SAMPLES_DIR) + "/torus.step";
  const std::string script = std::string(CURVEMESH_SOURCE_DIR) + "/tests/check_tri_mesh_files.py";
  for (const auto& [input, options] : {std::pair{torus, std::string("--surface-only")}, std::pair{kPlate, kPlateOptions},
                                       std::pair{kTrefoil, kTrefoilOptions}}) {
    const std::string dir = fresh_temp_dir("tri_files_" + std::filesystem::path(input).stem().string());
    const std::string stem = dir + "/m";
    for (const char* ext : {".msh", ".vtu", ".mesh", ".inp", ".unv"})
      ASSERT_EQ(cli(input, stem + ext, options + " --report " + shell_quote(dir + "/r.json")).exit_code, 0) << ext;
    ASSERT_EQ(cli(input, stem + "_22.msh", options + " --msh-version 2.2").exit_code, 0);
    ASSERT_EQ(cli(input, stem + "_bin.msh", options + " --binary").exit_code, 0);
    ASSERT_EQ(cli(input, stem + "_22_bin.msh", options + " --binary --msh-version 2.2").exit_code, 0);
    const CommandResult check = run_command("/usr/bin/python3 " + shell_quote(script) + " " +
                                            shell_quote(dir + "/r.json") + " " + shell_quote(stem));
    if (check.exit_code == 77) GTEST_SKIP() << check.output;
    EXPECT_EQ(check.exit_code, 0) << check.output;
    const auto report = read_json(dir + "/r.json");
    const std::string inp = read_text(stem + ".inp");
    EXPECT_NE(inp.find(report["mode"] == "2d" ? "TYPE=CPE6" : "TYPE=S6"), std::string::npos);
  }
}

TEST(TriangleFiles, SameBytesForAnyThreadCount) {
  const std::string torus = std::string(CURVEMESH_SAMPLES_DIR) + "/torus.step";
  for (const auto& [input, options] : {std::pair{torus, std::string("--surface-only")}, std::pair{kPlate, kPlateOptions},
                                       std::pair{kTrefoil, kTrefoilOptions}}) {
    const std::string dir = fresh_temp_dir("tri_threads_" + std::filesystem::path(input).stem().string());
    ASSERT_EQ(cli(input, dir + "/one.msh", options + " --threads 1").exit_code, 0);
    ASSERT_EQ(cli(input, dir + "/two.msh", options + " --threads 2").exit_code, 0);
    const std::string one = read_text(dir + "/one.msh");
    EXPECT_GT(one.size(), 1000u);
    EXPECT_EQ(one, read_text(dir + "/two.msh")) << input;
  }
}

TEST(PlanarDomain, DetectedByItselfAndCurvedByTheLoopWhereBoundaryOnlyInverts) {
  const std::string dir = fresh_temp_dir("plate");
  const std::string report = " --report " + shell_quote(dir + "/r.json");
  const CommandResult naive = cli(kPlate, dir + "/naive.msh", kPlateOptions + " --curve boundary-only" + report);
  EXPECT_EQ(naive.exit_code, 5) << naive.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/naive.msh"));
  const auto before = read_json(dir + "/r.json");
  EXPECT_EQ(before["mode"], "2d");
  EXPECT_GT(before["quality"]["certified_invalid"].get<int>(), 0);
  const CommandResult elastic = cli(kPlate, dir + "/plate.msh", kPlateOptions + report);
  ASSERT_EQ(elastic.exit_code, 0) << elastic.output;
  const auto after = read_json(dir + "/r.json");
  EXPECT_EQ(after["curving"]["boundary_only_invalid"], before["quality"]["certified_invalid"]);
  EXPECT_EQ(after["quality"]["certified_invalid"], 0);
  EXPECT_TRUE(after["curving"]["converged"].get<bool>());
  EXPECT_GE(after["curving"]["iterations"].get<int>(), 1);
  EXPECT_EQ(cli(kPlate, dir + "/t.msh", kPlateOptions + " --dim 3").exit_code, 3);  // tets: no solid
}

TEST(PlanarDomain, ElasticMeshCertifiedInThePlaneWithBoundaryNodesOnTheCurves) {
  PipelineOptions o = options_for(kPlate);
  o.surface.segments_per_circle = 0;
  o.default_size_fraction = 0.1;
  const SurfaceRunResult r = run_triangle_pipeline(o, TriangleMode::planar, quiet());
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  int invalid = 0;
  EXPECT_GT(min_ratio(r.mesh, &z, &invalid), 0);
  EXPECT_EQ(invalid, 0);
  EXPECT_EQ(r.mesh.nodes.col(2).cwiseAbs().maxCoeff(), 0);
  // Nodes on CAD edges: on their curve; the curved notch and holes make them differ from chords.
  double worst = 0;
  int off_chord = 0;
  for (Eigen::Index s = 0; s < r.mesh.lines.rows(); ++s) {
    const int mid = r.mesh.lines(s, 2);
    const Eigen::Vector3d x = r.mesh.nodes.row(mid).transpose();
    worst = std::max(worst, project_to_edge(r.cad, r.mesh.line_curve(s), x).distance);
    off_chord += (x - 0.5 * (r.mesh.nodes.row(r.mesh.lines(s, 0)) + r.mesh.nodes.row(r.mesh.lines(s, 1))).transpose())
                     .norm() > 1e-3;
  }
  EXPECT_LT(worst, 1e-9 * r.cad.info.bbox_diagonal);
  EXPECT_GT(off_chord, 10);
  EXPECT_LT(max_distance_to_cad(r.cad, r.mesh), 1e-9);
  // The boundary-only mesh inverted: the loop moved interior nodes.
  EXPECT_GT(r.boundary_only.invalid, 0);
}

// CalculiX on the 2D .inp (CPE6, plane strain): a free uniform temperature rise. Plane strain
// (eps_zz = 0) gives the in-plane strain (1 + nu) alpha dT, a linear field that quadratic
// elements reproduce exactly: ccx must find u = (1 + nu) alpha dT (x - a) + a rigid rotation.
// `elsets`: the element sets the mesh's triangles are in.
void expect_free_expansion(const std::string& input, const std::string& options, const std::vector<std::string>& elsets) {
  const std::string dir = fresh_temp_dir("ccx_" + std::filesystem::path(input).stem().string());
  ASSERT_EQ(cli(input, dir + "/mesh.inp", options).exit_code, 0);
  std::map<int, Eigen::Vector2d> nodes;
  {
    std::istringstream in(read_text(dir + "/mesh.inp"));
    std::string line;
    bool in_nodes = false;
    while (std::getline(in, line)) {
      if (line[0] == '*') {
        in_nodes = line.rfind("*NODE", 0) == 0;
        continue;
      }
      if (!in_nodes) continue;
      std::istringstream f(line);
      int id;
      char c;
      double x, y, zc;
      f >> id >> c >> x >> c >> y >> c >> zc;
      nodes[id] = {x, y};
    }
  }
  ASSERT_GT(nodes.size(), 100u);
  // Support: node a fixed, the node b farthest from it in x fixed in y (stops the rotation).
  const int a = nodes.begin()->first;
  int b = a;
  for (const auto& [id, p] : nodes)
    if (std::abs(p.x() - nodes[a].x()) > std::abs(nodes[b].x() - nodes[a].x())) b = id;
  constexpr double kNu = 0.3, kAlpha = 1e-3;
  std::ofstream job(dir + "/job.inp");
  job << "*INCLUDE, INPUT=mesh.inp\n*MATERIAL, NAME=M\n*ELASTIC\n1000, " << kNu << "\n*EXPANSION\n" << kAlpha << "\n";
  for (const std::string& elset : elsets) job << "*SOLID SECTION, ELSET=" << elset << ", MATERIAL=M\n1.\n";
  job << "*INITIAL CONDITIONS, TYPE=TEMPERATURE\nNALL, 0.\n*BOUNDARY\n" << a << ", 1, 2\n" << b << ", 2, 2\n"
      << "*STEP\n*STATIC\n*TEMPERATURE\nNALL, 1.\n*NODE PRINT, NSET=NALL\nU\n*END STEP\n";
  job.close();
  const auto ccx = run_ccx(dir, "job");
  ASSERT_EQ(ccx.exit_code, 0) << ccx.output;
  std::string lower = ccx.output;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  EXPECT_EQ(lower.find("nonpositive jacobian"), std::string::npos) << ccx.output;
  EXPECT_EQ(ccx.output.find("*ERROR"), std::string::npos) << ccx.output;
  std::map<int, Eigen::Vector2d> u;
  std::istringstream dat(read_text(dir + "/job.dat"));
  std::string line;
  while (std::getline(dat, line)) {
    std::istringstream f(line);
    int id;
    double ux, uy, uz;
    if (f >> id >> ux >> uy >> uz) u[id] = {ux, uy};
  }
  ASSERT_EQ(u.size(), nodes.size());
  const double s = (1 + kNu) * kAlpha;
  const Eigen::Vector2d ab = nodes[b] - nodes[a];
  const double omega = -s * ab.y() / ab.x();  // u_y(b) = 0
  double worst = 0;
  for (const auto& [id, p] : nodes) {
    const Eigen::Vector2d d = p - nodes[a];
    const Eigen::Vector2d exact = s * d + omega * Eigen::Vector2d(-d.y(), d.x());
    worst = std::max(worst, (u[id] - exact).norm() / (s * ab.norm()));
  }
  EXPECT_LT(worst, 1e-5) << "ccx's displacement is not the plane-strain free expansion";
}

TEST(PlanarDomain, CalculixPlaneStrainFreeExpansion) {
  if (!have_program("ccx")) GTEST_SKIP() << "ccx not installed (apt-get install calculix-ccx)";
  expect_free_expansion(kPlate, kPlateOptions, {"face_1"});
}

// The layered trefoil: its thin, stretched first layers (aspect ratio > 100) in their own ELSET.
TEST(PlanarLayer, CalculixPlaneStrainFreeExpansion) {
  if (!have_program("ccx")) GTEST_SKIP() << "ccx not installed (apt-get install calculix-ccx)";
  expect_free_expansion(kTrefoil, kTrefoilOptions, {"face_1", "boundary_layer"});
}

// The layer measured from the mesh alone: each column's nodes straight along one line at heights
// growing by 1.3; curved, the column's first edge leaves the wall within 5 degrees of the CAD
// curve's normal (from the CAD: the projection's parameter, a finite difference) and every column
// edge keeps its length within 8%. Certified in the plane, every node on the CAD.
TEST(PlanarLayer, CertifiedOnTheCadWithTheColumnsKept) {
  PipelineOptions o = options_for(kTrefoil);
  o.size = 8;
  o.surface.segments_per_circle = 16;
  o.boundary_layer_faces = "5";
  o.boundary_layer.layers = 10;
  o.boundary_layer.first_height = 0.05;
  o.boundary_layer.growth = 1.3;
  const SurfaceRunResult r = run_triangle_pipeline(o, TriangleMode::planar, quiet());
  ASSERT_TRUE(r.layer.has_value());
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  int invalid = 0;
  EXPECT_GT(min_ratio(r.mesh, &z, &invalid), 0);
  EXPECT_EQ(invalid, 0);
  EXPECT_LT(max_distance_to_cad(r.cad, r.mesh), 1e-9);
  EXPECT_GT(r.boundary_only.invalid, 0);  // the wall's mid-nodes alone fold the first layer
  const PlanarLayer& l = *r.layer;
  const int columns = static_cast<int>(l.column_base.size());
  ASSERT_GT(columns, 10);
  EXPECT_EQ(l.layer_triangles, 2 * 10 * columns);  // a smooth wall: no fan
  std::map<std::pair<int, int>, int> mid;
  for (Eigen::Index f = 0; f < r.mesh.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      mid[std::minmax(r.mesh.triangles(f, k), r.mesh.triangles(f, (k + 1) % 3))] = r.mesh.triangles(f, 3 + k);
  const Points& straight = r.surface.vertices;
  const Points& x = r.mesh.nodes;
  double worst_angle = 0, worst_length = 0, worst_growth = 0, worst_line = 0;
  for (int c = 0; c < columns; ++c) {
    const int base = l.column_base[c];
    ASSERT_LE(r.mesh.node_dim(base), 1);  // on the trefoil's edge or its vertex
    const Eigen::Vector3d w = straight.row(base).transpose();
    const Eigen::Vector3d d = (straight.row(l.column_nodes(c, 9)).transpose() - w).normalized();
    for (int k = 0; k < 10; ++k) {
      const int a = k == 0 ? base : l.column_nodes(c, k - 1), b = l.column_nodes(c, k);
      const Eigen::Vector3d sa = straight.row(a).transpose(), sb = straight.row(b).transpose();
      worst_line = std::max(worst_line, (sb - w).cross(d).norm() / (sb - w).norm());
      if (k > 0) {
        const double below = (sa - (k == 1 ? w : Eigen::Vector3d(straight.row(l.column_nodes(c, k - 2)).transpose()))).norm();
        worst_growth = std::max(worst_growth, std::abs((sb - sa).norm() / below - 1.3));
      }
      const Eigen::Vector3d x0 = x.row(a).transpose(), xm = x.row(mid.at(std::minmax(a, b))).transpose(), x1 = x.row(b).transpose();
      double length = 0;  // Simpson on |x'(s)| of the P2 edge
      for (int i = 0; i <= 20; ++i) {
        const double s = i / 20.0, weight = (i == 0 || i == 20) ? 1 : (i % 2 ? 4 : 2);
        length += weight / 60.0 * (x0 * (4 * s - 3) + xm * (4 - 8 * s) + x1 * (4 * s - 1)).norm();
      }
      worst_length = std::max(worst_length, std::abs(length / (sb - sa).norm() - 1));
      if (k > 0) continue;
      const EdgePoint on = project_to_edge(r.cad, 5, x0);
      const Eigen::Vector3d tangent = edge_point(r.cad, 5, on.t + 1e-6) - edge_point(r.cad, 5, on.t - 1e-6);
      const Eigen::Vector3d normal = z.cross(tangent).normalized(), leaving = (-3 * x0 + 4 * xm - x1).normalized();
      worst_angle = std::max(worst_angle, std::acos(std::min(1.0, std::abs(leaving.dot(normal)))) * 180 / M_PI);
    }
  }
  EXPECT_LT(worst_line, 1e-9);
  EXPECT_LT(worst_growth, 1e-6);
  EXPECT_LT(worst_angle, 5.0);
  EXPECT_LT(worst_length, 0.08);
  ASSERT_TRUE(r.layer_report.has_value());
  EXPECT_LE(r.layer_report->angle_max_deg, worst_angle + 0.1);  // the report leaves out the CAD vertex's column
}

}  // namespace
}  // namespace curvemesh::testing
