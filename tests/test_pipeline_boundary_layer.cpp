// Boundary layers made by curvemesh (--bl-*): on cad-samples/cylinder_in_box.step (a cylinder across
// a box, wall to wall), layers on the cylinder: each column has the asked heights and stays in the
// walls' plane where it meets them, the first layer's aspect ratio is >= 100, the layer and the core
// conform (every internal face of exactly two tets), the layer group reaches Gmsh's reader, and the
// curved mesh is certified with its boundary nodes on the CAD. Bad face lists are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>

#include "curvemesh/io/write_mesh.h"
#include "curvemesh/pipeline/pipeline.h"
#include "curvemesh/pipeline/report.h"
#include "io_test_support.h"
#include "pipeline/stages.h"

namespace curvemesh::testing {
namespace {

constexpr int kLayers = 10;
constexpr double kGrowth = 1.2;

std::string cylinder() { return std::string(CURVEMESH_SAMPLES_DIR) + "/cylinder_in_box.step"; }

Log silent() {
  Log log;
  log.level = LogLevel::quiet;
  return log;
}

// The cylinder's face: the one whose box is 10 x 10 (radius 5) across the 20 high box.
int cylinder_face(const CadModel& cad) {
  for (int f = 1; f <= cad.info.faces; ++f) {
    const Eigen::AlignedBox3d box = face_bounding_box(cad, f);
    if (std::abs(box.sizes().x() - 10) < 1e-3 && std::abs(box.sizes().y() - 10) < 1e-3) return f;
  }
  return 0;
}

SurfaceMesh default_surface(const CadModel& cad) {
  SurfaceOptions so;
  so.size = 0.05 * cad.info.bbox_diagonal;
  return mesh_surface(cad, so, silent());
}

std::vector<std::vector<int>> all_face_solids(const CadModel& cad) {
  std::vector<std::vector<int>> solids(cad.info.faces);
  for (int f = 1; f <= cad.info.faces; ++f) solids[f - 1] = face_solids(cad, f);
  return solids;
}

BoundaryLayerOptions cylinder_layer(int face) {  // heights left to the test
  BoundaryLayerOptions o;
  o.faces = {face};
  o.layers = kLayers;
  o.growth = kGrowth;
  return o;
}

PipelineOptions layered(const std::string& faces, double first, int order, int segments_per_circle) {
  PipelineOptions o;
  o.input = cylinder();
  o.order = order;
  o.threads = 2;
  o.surface.segments_per_circle = segments_per_circle;
  o.boundary_layer_faces = faces;
  o.boundary_layer.layers = kLayers;
  o.boundary_layer.first_height = first;
  o.boundary_layer.growth = kGrowth;
  return o;
}

TEST(BoundaryLayer, ColumnsHaveTheAskedHeightsAlongTheCadNormal) {
  const CadModel cad = load_cad(cylinder(), {}, silent());
  const int face = cylinder_face(cad);
  ASSERT_GT(face, 0);
  const SurfaceMesh s = default_surface(cad);
  BoundaryLayerOptions o = cylinder_layer(face);
  o.first_height = 0.02;
  const BoundaryLayer l = extrude_boundary_layer(s, all_face_solids(cad), o, silent());
  EXPECT_TRUE(l.shrunk.empty());
  ASSERT_EQ(static_cast<int>(l.heights.size()), kLayers);
  const int vs = static_cast<int>(s.vertices.rows());
  std::vector<double> angles;
  int on_walls = 0;
  for (size_t c = 0; c < l.column_base.size(); ++c) {
    const Eigen::RowVector3d base = s.vertices.row(l.column_base[c]);
    double height = 0;
    for (int k = 1; k <= kLayers; ++k) {
      height += l.heights[k - 1];
      const Eigen::RowVector3d p = l.nodes.row(vs + static_cast<int>(c) * kLayers + k - 1);
      EXPECT_NEAR((p - base).norm(), height * l.scale(c), 1e-12) << "column " << c << " layer " << k;
      if (base.z() == 0 || base.z() == 20) EXPECT_NEAR(p.z(), base.z(), 1e-9) << "a wall column leaves the wall";
    }
    on_walls += base.z() == 0 || base.z() == 20;
    if (base.z() == 0 || base.z() == 20) EXPECT_EQ(l.column_dim(c), 2);
    // The CAD normal into the fluid is radial.
    const Eigen::Vector3d radial(base.x(), base.y(), 0);
    angles.push_back(std::acos(std::clamp(radial.normalized().dot(l.direction.row(c).transpose()), -1.0, 1.0)) * 180 / M_PI);
  }
  EXPECT_EQ(on_walls, l.side_columns);
  EXPECT_GT(l.side_columns, 0);
  std::sort(angles.begin(), angles.end());
  EXPECT_LE(angles[angles.size() / 2], 5.0);
  EXPECT_LE(angles.back(), 20.0);
  // First layer: every wall-parallel edge over the first height.
  for (Eigen::Index f = 0; f < s.triangles.rows(); ++f) {
    if (s.triangle_face(f) != face) continue;
    for (int k = 0; k < 3; ++k)
      EXPECT_GE((s.vertices.row(s.triangles(f, k)) - s.vertices.row(s.triangles(f, (k + 1) % 3))).norm() / l.heights[0], 100);
  }
  EXPECT_EQ(l.tets.rows(), 3 * kLayers * std::count(s.triangle_face.data(), s.triangle_face.data() + s.triangle_face.size(), face));
}

// A layer thicker than the room between the cylinder and the box's walls (8 against 15): each
// column takes at most 0.4 of the free distance along its ray, and the report names the face.
TEST(BoundaryLayer, ColumnsFacingAWallAreLowered) {
  const CadModel cad = load_cad(cylinder(), {}, silent());
  const int face = cylinder_face(cad);
  const SurfaceMesh s = default_surface(cad);
  BoundaryLayerOptions o = cylinder_layer(face);
  o.thickness = 8;
  const BoundaryLayer l = extrude_boundary_layer(s, all_face_solids(cad), o, silent());
  ASSERT_EQ(l.shrunk.size(), 1u);
  EXPECT_EQ(l.shrunk[0].face, face);
  EXPECT_GT(l.shrunk[0].gap, 0);
  int lowered = 0;
  for (size_t c = 0; c < l.column_base.size(); ++c) {
    const Eigen::Vector3d p = s.vertices.row(l.column_base[c]).transpose(), d = l.direction.row(c).transpose();
    double free = 1e300;  // along the ray to the box's walls x = -20, 60 and y = -20, 20
    for (int axis = 0; axis < 2; ++axis)
      for (double wall : axis == 0 ? std::array<double, 2>{-20, 60} : std::array<double, 2>{-20, 20})
        if ((wall - p(axis)) * d(axis) > 0) free = std::min(free, (wall - p(axis)) / d(axis));
    EXPECT_LE(l.scale(c) * o.thickness, 0.4 * free + 1e-9) << "column " << c;
    lowered += l.scale(c) < 1;
  }
  EXPECT_GT(lowered, 0);
  EXPECT_LT(lowered, static_cast<int>(l.column_base.size()));  // the columns toward x = 60 keep 8
}

TEST(BoundaryLayer, LinearMeshConformsAndGmshReadsTheLayerGroup) {
  const CadModel cad = load_cad(cylinder(), {}, silent());
  const int face = cylinder_face(cad);
  const PipelineResult r = run_pipeline(layered(std::to_string(face), 0.02, 1, 8), silent());
  ASSERT_TRUE(r.boundary_layer);
  const BoundaryLayerReport& b = *r.boundary_layer;
  EXPECT_EQ(b.layers, kLayers);
  EXPECT_EQ(b.lowered_columns, 0);
  EXPECT_GT(b.side_columns, 0);
  EXPECT_GE(b.min_first_aspect, 100);
  EXPECT_NEAR(b.min_thickness, b.thickness, 1e-9);
  const nlohmann::json report = report_json(r, "");
  EXPECT_EQ(report["boundary_layer"]["layers"], kLayers);
  EXPECT_EQ(report["boundary_layer"]["prisms"], b.prisms);
  EXPECT_EQ(report["boundary_layer"]["faces"], nlohmann::json(std::vector<int>{face}));
  const TetMesh& m = r.volume;
  ASSERT_EQ(r.tet_layer.size(), m.tets.rows());
  for (int k = 1; k <= kLayers; ++k)
    EXPECT_EQ(std::count(r.tet_layer.data(), r.tet_layer.data() + r.tet_layer.size(), k), 3 * b.prisms / kLayers);
  EXPECT_GT((tet_volumes(m.vertices, m.tets).array()).minCoeff(), 0);
  // Conformity: each face of one tet is a boundary triangle, every other face is of exactly two.
  std::map<std::array<int, 3>, int> count;
  for (Eigen::Index t = 0; t < m.tets.rows(); ++t)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> f;
      for (int k = 0, j = 0; k < 4; ++k)
        if (k != skip) f[j++] = m.tets(t, k);
      std::sort(f.begin(), f.end());
      ++count[f];
    }
  long long once = 0;
  for (const auto& [f, n] : count) {
    EXPECT_LE(n, 2);
    once += n == 1;
  }
  EXPECT_EQ(once, m.boundary_triangles.rows());
  // The layer's nodes on the walls are classified on them; the boundary nodes are on the CAD.
  for (Eigen::Index f = 0; f < m.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = m.boundary_triangles(f, k);
      ASSERT_LE(m.vertex_on.dim(v), 2) << "boundary vertex " << v << " is classified inside";
      if (m.vertex_on.dim(v) == 2) {
        const Eigen::Vector3d p = m.vertices.row(v).transpose();
        EXPECT_LT(project_to_face(cad, m.vertex_on.entity(v), p).distance, 1e-9 * cad.info.bbox_diagonal);
      }
    }
  // MSH with the layer's group, read by Gmsh.
  if (!io::testing::python_has("gmsh")) GTEST_SKIP() << "python3-gmsh absent";
  io::VolumeMeshData data = io::to_volume_mesh_data(m);
  data.tet_region = r.output_tet_group;
  data.region_names = r.output_region_names;
  const std::string path = io::testing::temp_dir("bl") + "/layer.msh";
  io::write_mesh(path, data);
  const auto out = io::testing::run_python(R"(
import sys, gmsh
gmsh.initialize(["-v", "0"])
gmsh.open(sys.argv[1])
for dim, tag in gmsh.model.getPhysicalGroups(3):
    n = sum(len(gmsh.model.mesh.getElements(dim, e)[1][0]) for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag))
    print(gmsh.model.getPhysicalName(dim, tag), n)
gmsh.finalize()
)", {path});
  EXPECT_NE(out.output.find("boundary_layer " + std::to_string(b.layer_tets) + "\n"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("solid_1 " + std::to_string(b.core_tets) + "\n"), std::string::npos) << out.output;
}

// Wall triangles about twice the layer's thickness (size 1): the wall's vertices ahead of the
// columns move, and no column is lowered (without the move, 112 of 874 were).
TEST(BoundaryLayer, SideFaceVerticesMakeRoomForTheLayer) {
  const CadModel cad = load_cad(cylinder(), {}, silent());
  PipelineOptions o = layered(std::to_string(cylinder_face(cad)), 0.02, 1, 8);
  o.size = 1;
  const PipelineResult r = run_pipeline(o, silent());
  ASSERT_TRUE(r.boundary_layer);
  EXPECT_EQ(r.boundary_layer->lowered_columns, 0);
  EXPECT_NEAR(r.boundary_layer->min_thickness, r.boundary_layer->thickness, 1e-9);
  const TetMesh& m = r.volume;
  EXPECT_GT(tet_volumes(m.vertices, m.tets).minCoeff(), 0);
  int moved = 0;
  for (Eigen::Index v = 0; v < r.surface.vertices.rows(); ++v) {
    if ((m.vertices.row(v) - r.surface.vertices.row(v)).norm() == 0) continue;
    ++moved;
    ASSERT_EQ(m.vertex_on.dim(v), 2);
    EXPECT_LT(project_to_face(cad, m.vertex_on.entity(v), m.vertices.row(v).transpose()).distance, 1e-9 * cad.info.bbox_diagonal);
    EXPECT_LT((face_point(cad, m.vertex_on.entity(v), m.vertex_on.param.row(v).transpose()) - m.vertices.row(v).transpose()).norm(),
              1e-9 * cad.info.bbox_diagonal);
  }
  EXPECT_GT(moved, 0);
}

// 16 segments per circle: the wall's sagitta (0.096) is 8 first layers; at 8 (sagitta 0.4, about
// the whole layer) the elastic loop stalls and boundary nodes stay off the CAD (README).
TEST(BoundaryLayer, CurvedLayersOnTheCylinderAreCertifiedOnTheCad) {
  const CadModel cad = load_cad(cylinder(), {}, silent());
  const PipelineResult r = run_pipeline(layered(std::to_string(cylinder_face(cad)), 0.012, 2, 16), silent());
  ASSERT_TRUE(r.boundary_layer && r.quality && r.fidelity && r.curving);
  EXPECT_GE(r.boundary_layer->min_first_aspect, 100);
  EXPECT_EQ(r.quality->certified_invalid, 0);
  EXPECT_EQ(r.quality->undecided, 0);
  EXPECT_EQ(r.curving->report.relaxed_edges, 0);
  EXPECT_LT(r.fidelity->max_node_distance_rel, 1e-9);
  EXPECT_EQ(r.curving->mesh.tets.rows(), r.volume.tets.rows());
}

// The corpus wing through its box: layers on the wing's faces,
// lowered at the sharp trailing edge only, in the walls' plane where the wing meets them.
TEST(BoundaryLayer, LinearLayersOnTheCorpusWing) {
  const std::string wing = std::string(CURVEMESH_CAD_REAL_DIR) + "/naca0012_wing_in_box.stp";
  if (!std::filesystem::exists(wing)) GTEST_SKIP() << "corpus absent";
  const CadModel cad = load_cad(wing, {}, silent());
  std::string faces;
  Eigen::Vector3d model = Eigen::Vector3d::Zero();
  for (int f = 1; f <= cad.info.faces; ++f) model = model.cwiseMax(face_bounding_box(cad, f).sizes());
  for (int f = 1; f <= cad.info.faces; ++f)  // the wing's faces: small in two directions, unlike any wall
    if ((face_bounding_box(cad, f).sizes().array() < 0.6 * model.array()).count() >= 2)
      faces += (faces.empty() ? "" : ",") + std::to_string(f);
  PipelineOptions o = layered(faces, 4e-5, 1, 32);
  o.input = wing;
  const PipelineResult r = run_pipeline(o, silent());
  ASSERT_TRUE(r.boundary_layer);
  const BoundaryLayerReport& b = *r.boundary_layer;
  EXPECT_EQ(b.faces.size(), 3u);
  EXPECT_GE(b.min_first_aspect, 100);
  EXPECT_GT(b.side_columns, 0);
  EXPECT_NEAR(b.max_thickness, b.thickness, 1e-12);
  EXPECT_LT(b.min_thickness, b.thickness);  // lowered at the trailing edge
  ASSERT_FALSE(b.shrunk.empty());
  for (const LayerShrink& s : b.shrunk) EXPECT_EQ(s.gap + s.side + s.flat, 0) << "face " << s.face;
  // The side nodes lie on the walls they are classified on.
  const TetMesh& m = r.volume;
  for (Eigen::Index v = r.surface.vertices.rows(); v < m.vertices.rows(); ++v)
    if (m.vertex_on.dim(v) == 2)
      EXPECT_LT(project_to_face(cad, m.vertex_on.entity(v), m.vertices.row(v).transpose()).distance,
                1e-9 * cad.info.bbox_diagonal);
  EXPECT_GT(tet_volumes(m.vertices, m.tets).minCoeff(), 0);
}

TEST(BoundaryLayer, BadFaceListsAreRefused) {
  const CadModel cad = load_cad(cylinder(), {}, silent());
  for (const std::string spec : {"99", "0", "solid:2", "x", "3,,4", ""}) {
    try {
      pipeline_detail::boundary_layer_faces(spec, cad);
      ADD_FAILURE() << "accepted --bl-faces '" << spec << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::usage) << spec;
    }
  }
  EXPECT_EQ(pipeline_detail::boundary_layer_faces("all", cad).size(), 7u);
  EXPECT_EQ(pipeline_detail::boundary_layer_faces("solid:1", cad).size(), 7u);
  EXPECT_EQ(pipeline_detail::boundary_layer_faces("3,1,3", cad), (std::vector<int>{1, 3}));
  PipelineOptions o = layered("1", 0.02, 1, 8);
  o.input_mesh = "any.msh";
  EXPECT_THROW(run_pipeline(o, silent()), Error);
}

}  // namespace
}  // namespace curvemesh::testing
