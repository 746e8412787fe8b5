// Curving a linear mesh made elsewhere (PipelineOptions::input_mesh, the CLI's --mesh): Gmsh meshes
// cad-samples and corpus files in each input format; the curved mesh must be certified valid, have
// every boundary node on the CAD, the CAD's volume more closely than the linear mesh, the input's
// tets (3 per prism), its groups; a node moved off the CAD and a mesh in another unit are refused.
// Skips when gmsh (or, for the corpus cases, ../shared/cad-real) is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "curvemesh/io/formats.h"
#include "curvemesh/io/msh.h"
#include "curvemesh/pipeline/pipeline.h"
#include "curvemesh/quality/curved_volume.h"
#include "gmsh_mesh_support.h"
#include "pipeline/classify_mesh.h"
#include "pipeline/input_mesh.h"

namespace curvemesh::testing {
namespace {

constexpr double kOnCad = 1e-9;  // x diagonal, as the regression suite

std::string sample(const std::string& name) { return std::string(CURVEMESH_SAMPLES_DIR) + "/" + name; }
std::string corpus(const std::string& name) { return std::string(CURVEMESH_CAD_REAL_DIR) + "/" + name; }

Log silent() {
  Log log;
  log.level = LogLevel::quiet;
  return log;
}

PipelineResult curve(const std::string& cad, const std::string& mesh, int threads = 2, bool allow_off_cad = false) {
  PipelineOptions options;
  options.input = cad;
  options.input_mesh = mesh;
  options.threads = threads;
  options.curving.allow_partial = allow_off_cad;
  return run_pipeline(options, silent());
}

// The properties every curved input mesh must have.
void expect_curved_on_cad(const PipelineResult& r, long long input_tets, const std::string& what) {
  ASSERT_TRUE(r.curving && r.quality && r.fidelity && r.input_mesh) << what;
  EXPECT_EQ(r.quality->certified_invalid, 0) << what;
  EXPECT_EQ(r.quality->undecided, 0) << what;
  EXPECT_EQ(r.curving->mesh.tets.rows(), input_tets) << what;
  EXPECT_EQ(r.curving->report.relaxed_edges, 0) << what << ": boundary nodes held back";
  EXPECT_LT(r.fidelity->max_node_distance_rel, kOnCad) << what;
  const double cad_volume = r.cad.info.volume;
  const double linear = std::abs(mesh_volume_sum(r.volume.vertices, r.volume.tets) / cad_volume - 1);
  const double curved = std::abs(mesh_curved_volume(r.curving->mesh.nodes, r.curving->mesh.tets) / cad_volume - 1);
  EXPECT_LT(curved, 0.01) << what;
  EXPECT_LE(curved, linear + 1e-9) << what;
  EXPECT_EQ(r.input_mesh->triangles_by_tag + r.input_mesh->triangles_by_projection, r.volume.boundary_triangles.rows());
}

// Curving `mesh` fails with exit 3 and a message holding `expected`.
void expect_refused(const std::string& cad, const std::string& mesh, const std::string& expected) {
  try {
    curve(cad, mesh);
    ADD_FAILURE() << mesh << " was curved";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::input) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

long long msh_tets(const std::string& path) { return io::read_msh(path).mesh.tets.rows(); }

#define SKIP_WITHOUT_GMSH() \
  if (!have_gmsh()) GTEST_SKIP() << kGmshBinary << " absent"

TEST(InputMesh, GmshMeshesOfSamplesInEveryFormat) {
  SKIP_WITHOUT_GMSH();
  const std::string dir = gmsh_work_dir("formats");
  struct Case {
    std::string step, format, file;
    bool binary;
  };
  for (const Case& c : {Case{"cylinder_hole.step", "msh22", "a.msh", false}, Case{"sphere_in_box.step", "msh41", "b.msh", true},
                        Case{"wing_in_box.step", "mesh", "c.mesh", false}}) {
    const std::string mesh = dir + "/" + c.file;
    ASSERT_EQ(gmsh_linear(sample(c.step), mesh, c.format, c.binary).exit_code, 0) << c.step;
    const long long tets = c.format == "mesh" ? io::read_medit(mesh).tets.rows() : msh_tets(mesh);
    const PipelineResult r = curve(sample(c.step), mesh);
    expect_curved_on_cad(r, tets, c.step + " " + c.format);
    // Gmsh's entity tags (Medit: its refs) of a STEP file it meshed are our CAD face ids.
    EXPECT_EQ(r.input_mesh->triangles_by_projection, 0) << c.step;
  }
}

TEST(InputMesh, TwoTouchingSolidsMeshedConformally) {
  SKIP_WITHOUT_GMSH();
  const std::string dir = gmsh_work_dir("two_boxes");
  write_text(dir + "/two.geo", fragment_geo(sample("two_boxes.step")));
  ASSERT_EQ(gmsh_linear(dir + "/two.geo", dir + "/two.msh", "msh41").exit_code, 0);
  const PipelineResult r = curve(sample("two_boxes.step"), dir + "/two.msh");
  expect_curved_on_cad(r, msh_tets(dir + "/two.msh"), "two_boxes");
  std::set<int> regions(r.volume.tet_region.data(), r.volume.tet_region.data() + r.volume.tet_region.size());
  EXPECT_EQ(regions, (std::set<int>{1, 2}));
  bool interface = false;  // triangles on the shared face, between the two solids
  for (Eigen::Index f = 0; f < r.volume.boundary_face.size(); ++f)
    interface = interface || face_solids(r.cad, r.volume.boundary_face(f)).size() == 2;
  EXPECT_TRUE(interface);
}

TEST(InputMesh, WithoutFragmentingTheSolidsTheMeshIsRefused) {
  SKIP_WITHOUT_GMSH();
  const std::string dir = gmsh_work_dir("two_boxes_apart");
  ASSERT_EQ(gmsh_linear(sample("two_boxes.step"), dir + "/two.msh", "msh22").exit_code, 0);
  expect_refused(sample("two_boxes.step"), dir + "/two.msh", "no tets on one side of CAD face");
}

TEST(InputMesh, CorpusFilesInTheirOwnUnits) {
  SKIP_WITHOUT_GMSH();
  if (!std::filesystem::is_directory(CURVEMESH_CAD_REAL_DIR)) GTEST_SKIP() << "corpus absent";
  const std::string dir = gmsh_work_dir("corpus");
  // t20: B-spline faces (mm); cube_cylinder: two solids in m, so Gmsh must write metres.
  write_text(dir + "/cc.geo", fragment_geo(corpus("cube_cylinder_2solids.step"), "M"));
  struct Case {
    std::string step, source, mesh;
  };
  for (const Case& c : {Case{"t20_bspline_part.step", corpus("t20_bspline_part.step"), dir + "/t20.msh"},
                        Case{"cube_cylinder_2solids.step", dir + "/cc.geo", dir + "/cc.msh"}}) {
    ASSERT_EQ(gmsh_linear(c.source, c.mesh, "msh41", true).exit_code, 0) << c.step;
    expect_curved_on_cad(curve(corpus(c.step), c.mesh), msh_tets(c.mesh), c.step);
  }
}

// crankshaft_fillets (inches): the 3D curves of some edges stray 0.008 in from their faces (their
// OpenCASCADE tolerance), and Gmsh puts its edge nodes on those curves. Every triangle still goes
// on the face its Gmsh tag names, and the nodes are on our edges exactly. Gmsh's default size is
// coarse at the fillets: curving holds some nodes back, which the report must say.
TEST(InputMesh, EdgeNodesWithinTheCadsOwnToleranceOfTheirFaces) {
  SKIP_WITHOUT_GMSH();
  if (!std::filesystem::is_directory(CURVEMESH_CAD_REAL_DIR)) GTEST_SKIP() << "corpus absent";
  const std::string dir = gmsh_work_dir("crankshaft");
  write_text(dir + "/in.geo", "SetFactory(\"OpenCASCADE\");\nGeometry.OCCTargetUnit = \"INCH\";\nMerge \"" +
                                  corpus("crankshaft_fillets.stp") + "\";\n");
  ASSERT_EQ(gmsh_linear(dir + "/in.geo", dir + "/in.msh", "msh41", true).exit_code, 0);
  const PipelineResult r = curve(corpus("crankshaft_fillets.stp"), dir + "/in.msh", 2, true);
  ASSERT_TRUE(r.quality && r.fidelity && r.input_mesh);
  EXPECT_EQ(r.quality->certified_invalid + r.quality->undecided, 0);
  EXPECT_EQ(r.curving->mesh.tets.rows(), msh_tets(dir + "/in.msh"));
  EXPECT_EQ(r.input_mesh->triangles_by_tag, r.volume.boundary_triangles.rows());
  EXPECT_LT(r.input_mesh->max_snap_rel, 1e-9);
  EXPECT_EQ(r.curving->report.relaxed_edges == 0, r.fidelity->max_node_distance_rel < kOnCad);
}

// 18 solids (as1_assembly, mm), fragmented by Gmsh (Coherence) and sized by curvature (16 per
// circle: at Gmsh's plain size, curving holds nodes back at the bolts): curved, certified, on the
// CAD, and each of Gmsh's 18 volumes is one CAD solid and keeps its tag as its group.
TEST(InputMesh, EighteenSolidsMeshedByGmshKeepTheirVolumes) {
  SKIP_WITHOUT_GMSH();
  if (!std::filesystem::is_directory(CURVEMESH_CAD_REAL_DIR)) GTEST_SKIP() << "corpus absent";
  const std::string dir = gmsh_work_dir("as1"), mesh = dir + "/as1.msh";
  write_text(dir + "/as1.geo", fragment_geo(corpus("as1_assembly_18solids.stp")) +
                                   "Mesh.CharacteristicLengthMax = 12;\nMesh.MeshSizeFromCurvature = 16;\n");
  ASSERT_EQ(gmsh_linear(dir + "/as1.geo", mesh, "msh41", true).exit_code, 0);
  const io::MshReadResult in = io::read_msh(mesh);
  const PipelineResult r = curve(corpus("as1_assembly_18solids.stp"), mesh);
  expect_curved_on_cad(r, in.mesh.tets.rows(), "as1_assembly");
  ASSERT_EQ(r.output_tet_group.size(), in.mesh.tets.rows());
  std::map<int, std::set<int>> solids_of_volume;
  std::set<int> solids;
  for (Eigen::Index t = 0; t < in.mesh.tets.rows(); ++t) {
    EXPECT_EQ(r.output_tet_group(t), in.mesh.tet_region(t)) << "tet " << t;
    solids_of_volume[in.mesh.tet_region(t)].insert(r.volume.tet_region(t));
    solids.insert(r.volume.tet_region(t));
  }
  EXPECT_EQ(solids_of_volume.size(), 18u);
  EXPECT_EQ(solids.size(), 18u);
  for (const auto& [volume, in_solids] : solids_of_volume) EXPECT_EQ(in_solids.size(), 1u) << "volume " << volume;
}

// A wall triangle at the wing's sharp trailing edge, as Gmsh's layer makes them: the edge vertex,
// a node 4e-5 off the upper side 0.1 upstream, and the first node of the wake; 2e-7 off the wall
// (z = 0.3), as Gmsh's extrusion writes them. The straight edge along the convex upper side puts
// its centroid in the wall's hole, as near the wing's face 8 as the wall's face 9: the triangle is
// on the wall by its nodes and its sagitta to the wall's plane.
TEST(InputMesh, AWallTriangleWhoseCentroidIsInTheWallsHoleIsOnTheWall) {
  if (!std::filesystem::is_directory(CURVEMESH_CAD_REAL_DIR)) GTEST_SKIP() << "corpus absent";
  const CadModel cad = load_cad(corpus("naca0012_wing_in_box.stp"), {}, silent());
  const Eigen::Vector3d wall_offset(0, 0, 2e-7);
  Points nodes(3, 3);
  const Eigen::Vector3d upper = project_to_edge(cad, 21, Eigen::Vector3d(0.9, 0.015, 0.3)).point;
  nodes.row(0) = Eigen::Vector3d(1, 0, 0.3) + wall_offset;
  nodes.row(1) = upper + Eigen::Vector3d(0, 4e-5, 0) + wall_offset;
  nodes.row(2) = Eigen::Vector3d(1 + 4e-5, -1.4e-6, 0.3) + wall_offset;
  Tris tris(1, 3);
  tris << 0, 1, 2;
  const Eigen::Vector3d centroid = nodes.colwise().mean().transpose();
  ASSERT_GT(project_to_face(cad, 9, centroid).distance, 1e-4) << "the centroid is not in the wall's hole";
  const std::vector<double> h = pipeline_detail::local_edge_length(nodes, tris);
  const pipeline_detail::FaceClassification fit = pipeline_detail::classify_faces(cad, nodes, tris, h, {0}, 1);
  EXPECT_EQ(fit.face[0], 9) << "misfit " << fit.misfit[0];
}

// Gmsh's own boundary layer on the corpus's wing (bench/gmsh_boundary_layer.py: its 2D field on
// the box wall's section, extruded from wall to wall). Its wall triangles at the sharp trailing
// edge join the wing's chord to the first layer node: their centroids fall in the wall's hole,
// as near the wing's face as the wall's, so they must be put on the wall by their nodes and by the
// sagitta to the wall's plane. Then the layered mesh is curved, certified and on the CAD.
TEST(InputMesh, GmshBoundaryLayerOnTheWingIsCurvedOnTheCad) {
  SKIP_WITHOUT_GMSH();
  if (!std::filesystem::is_directory(CURVEMESH_CAD_REAL_DIR)) GTEST_SKIP() << "corpus absent";
  if (!have_python_gmsh()) GTEST_SKIP() << "python3-gmsh absent";
  const std::string dir = gmsh_work_dir("gmsh_layer"), mesh = dir + "/wing.msh";
  constexpr double kFirst = 0.001;  // m; 10 layers at 1.2, on wing chords of about 0.05 and spans of 0.1
  const CommandResult made =
      gmsh_boundary_layer(corpus("naca0012_wing_in_box.stp"), 5, "6,7,8", kFirst, 3, 0.05, 32, "M", mesh);
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const PipelineResult r = curve(corpus("naca0012_wing_in_box.stp"), mesh);
  expect_curved_on_cad(r, msh_tets(mesh), "naca0012 with Gmsh's layer");
  EXPECT_GT(r.input_mesh->triangles_by_projection, 0);  // the extruded surfaces' tags are not CAD faces
  // The mesh has its layer: tets on the wing faces (6, 7, 8) as thin as the first layer.
  const Points& x = r.volume.vertices;
  double thinnest = std::numeric_limits<double>::infinity();
  for (Eigen::Index t = 0; t < r.volume.tets.rows(); ++t) {
    int on_wing = 0;
    for (int k = 0; k < 4; ++k) {
      const int v = r.volume.tets(t, k);
      on_wing += r.volume.vertex_on.dim(v) == 2 && r.volume.vertex_on.entity(v) >= 6 && r.volume.vertex_on.entity(v) <= 8;
    }
    if (on_wing < 3) continue;
    const Eigen::Vector3d p[4] = {x.row(r.volume.tets(t, 0)), x.row(r.volume.tets(t, 1)), x.row(r.volume.tets(t, 2)),
                                  x.row(r.volume.tets(t, 3))};
    const double volume = std::abs((p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0]))) / 6;
    double area = 0;
    for (int k = 0; k < 4; ++k)
      area = std::max(area, 0.5 * (p[(k + 1) % 4] - p[k]).cross(p[(k + 2) % 4] - p[k]).norm());
    thinnest = std::min(thinnest, 3 * volume / area);
  }
  EXPECT_LT(thinnest, 1.01 * kFirst);
}

TEST(InputMesh, ALayerOfPrismsUnderTetsIsSplitThreeTetsPerPrism) {
  SKIP_WITHOUT_GMSH();
  const std::string dir = gmsh_work_dir("prisms");
  // The CAD: an OCC cylinder (r 10, h 5), one solid. The mesh (Gmsh's built-in kernel, the same
  // circle): a triangulated disc extruded in 2 layers of prisms up to z = 2 (Recombine keeps them
  // prisms), then a second volume of tets up to z = 5 on the prisms' top triangles. Two volumes
  // of the mesh in one CAD solid: the faces between them are not boundary.
  write_text(dir + "/cad.geo", "SetFactory(\"OpenCASCADE\");\nCylinder(1) = {0, 0, 0, 0, 0, 5, 10};\n");
  ASSERT_EQ(run_command(kGmshBinary + " " + shell_quote(dir + "/cad.geo") + " -0 -v 0 -o " +
                        shell_quote(dir + "/cylinder.step")).exit_code, 0);
  write_text(dir + "/prisms.geo",
             "Point(1) = {0, 0, 0, 3}; Point(2) = {10, 0, 0, 3}; Point(3) = {0, 10, 0, 3};\n"
             "Point(4) = {-10, 0, 0, 3}; Point(5) = {0, -10, 0, 3};\n"
             "Circle(1) = {2, 1, 3}; Circle(2) = {3, 1, 4}; Circle(3) = {4, 1, 5}; Circle(4) = {5, 1, 2};\n"
             "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
             "layer[] = Extrude {0, 0, 2} { Surface{1}; Layers{2}; Recombine; };\n"
             "Extrude {0, 0, 3} { Surface{layer[0]}; }\n");
  ASSERT_EQ(gmsh_linear(dir + "/prisms.geo", dir + "/prisms.msh", "msh41").exit_code, 0);
  const io::MshReadResult read = io::read_msh(dir + "/prisms.msh");
  ASSERT_GT(read.mixed.prisms.rows(), 0);
  ASSERT_GT(read.mesh.tets.rows(), 0);
  const PipelineResult r = curve(dir + "/cylinder.step", dir + "/prisms.msh");
  expect_curved_on_cad(r, read.mesh.tets.rows() + 3 * read.mixed.prisms.rows(), "prisms");
  EXPECT_EQ(r.input_mesh->prisms, read.mixed.prisms.rows());
  // The tags are those of Gmsh's built-in model, not of the STEP file: they are checked, and the
  // triangles they do not place are found by projection.
  EXPECT_GT(r.input_mesh->triangles_by_projection, 0);
}

TEST(InputMesh, PhysicalGroupsAreTheOutputGroups) {
  SKIP_WITHOUT_GMSH();
  const std::string dir = gmsh_work_dir("groups");
  write_text(dir + "/groups.geo", "SetFactory(\"OpenCASCADE\");\nMerge \"" + sample("cylinder_hole.step") +
                                      "\";\nPhysical Surface(\"wall\", 100) = {1, 2};\n"
                                      "Physical Volume(\"body\", 7) = {1};\n");
  ASSERT_EQ(gmsh_linear(dir + "/groups.geo", dir + "/groups.msh", "msh22").exit_code, 0);
  const io::MshReadResult read = io::read_msh(dir + "/groups.msh");
  const PipelineResult r = curve(sample("cylinder_hole.step"), dir + "/groups.msh");
  ASSERT_EQ(r.output_tet_group.size(), r.volume.tets.rows());
  EXPECT_TRUE((r.output_tet_group.array() == 7).all());
  long long walls = 0;
  for (Eigen::Index f = 0; f < r.output_triangle_group.size(); ++f) walls += r.output_triangle_group(f) == 100;
  ASSERT_GT(read.mesh.triangles.rows(), 0);
  EXPECT_EQ(walls, read.mesh.triangles.rows());  // Gmsh saved exactly the triangles of "wall"
  EXPECT_GT(r.volume.boundary_triangles.rows(), walls);
}

TEST(InputMesh, ANodeMovedOffTheCadIsRefused) {
  SKIP_WITHOUT_GMSH();
  const std::string dir = gmsh_work_dir("moved");
  ASSERT_EQ(gmsh_linear(sample("sphere_in_box.step"), dir + "/in.mesh", "mesh").exit_code, 0);
  io::VolumeMeshData data = io::read_medit(dir + "/in.mesh");
  // A corner of the first boundary triangle, moved along its normal by 0.3 x its longest edge.
  const Eigen::Vector3d a = data.nodes.row(data.triangles(0, 0)), b = data.nodes.row(data.triangles(0, 1)),
                        c = data.nodes.row(data.triangles(0, 2));
  const double edge = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
  data.nodes.row(data.triangles(0, 0)) += 0.3 * edge * (b - a).cross(c - a).normalized().transpose();
  io::write_medit(dir + "/moved.mesh", data);
  expect_refused(sample("sphere_in_box.step"), dir + "/moved.mesh", "lie on no CAD face");
  expect_refused(sample("sphere_in_box.step"), dir + "/moved.mesh", "the first at (");
}

TEST(InputMesh, AMeshInAnotherUnitIsRefused) {
  SKIP_WITHOUT_GMSH();
  const std::string dir = gmsh_work_dir("units");
  ASSERT_EQ(gmsh_linear(sample("bracket.step"), dir + "/m.msh", "msh41", false,
                        "-setstring Geometry.OCCTargetUnit M").exit_code, 0);
  expect_refused(sample("bracket.step"), dir + "/m.msh", "the CAD file's unit (mm");
}

// Two elements sharing a quadrilateral face cut it by the same diagonal, whatever the numbering.
TEST(InputMesh, SplitsAreConformingAcrossSharedQuads) {
  using curvemesh::split_prism;
  using curvemesh::split_pyramid;
  // Prism A = (0 1 2 / 3 4 5), prism B = (1 6 2 / 4 7 5) share the quad (1 2 5 4); pyramid C on
  // A's quad (0 1 4 3) with apex 8.
  std::vector<int> ids(9);
  std::mt19937 random(20261217);
  for (int seed = 0; seed < 500; ++seed) {
    std::iota(ids.begin(), ids.end(), 0);
    std::shuffle(ids.begin(), ids.end(), random);  // every numbering of the 9 vertices, in effect
    auto g = [&](std::initializer_list<int> local) {
      std::vector<int> v;
      for (int i : local) v.push_back(ids[i]);
      return v;
    };
    const auto a = g({0, 1, 2, 3, 4, 5}), b = g({1, 6, 2, 4, 7, 5}), c = g({0, 1, 4, 3, 8});
    // The diagonal each split uses on a quad: the quad's pair of opposite corners that share a tet edge.
    auto diagonal = [](const Tets& tets, int p, int q, int r, int s) {
      int pr = 0, qs = 0;
      for (Eigen::Index t = 0; t < tets.rows(); ++t) {
        std::set<int> v(tets.row(t).data(), tets.row(t).data() + 4);
        pr += v.count(p) && v.count(r);
        qs += v.count(q) && v.count(s);
      }
      EXPECT_TRUE((pr > 0) != (qs > 0)) << "one diagonal per quad";
      return pr > 0 ? 0 : 1;
    };
    const Tets ta = split_prism(a.data()), tb = split_prism(b.data()), tc = split_pyramid(c.data());
    EXPECT_EQ(diagonal(ta, ids[1], ids[2], ids[5], ids[4]), diagonal(tb, ids[1], ids[2], ids[5], ids[4])) << seed;
    EXPECT_EQ(diagonal(ta, ids[0], ids[1], ids[4], ids[3]), diagonal(tc, ids[0], ids[1], ids[4], ids[3])) << seed;
  }
}

}  // namespace
}  // namespace curvemesh::testing
