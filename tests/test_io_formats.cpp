// VTU, Abaqus, UNV and Medit writers (+ Medit reader) and the write_mesh dispatch, checked with
// real readers: meshio (vtu, inp, mesh) and Gmsh (unv).
#include <gtest/gtest.h>

#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/io/formats.h"
#include "curvemesh/io/node_ordering.h"
#include "curvemesh/io/units.h"
#include "curvemesh/io/write_mesh.h"
#include "io/real_format.h"
#include "io_test_support.h"

namespace fs = std::filesystem;
using namespace curvemesh;
using io::testing::run_python;

namespace {

std::map<std::string, double> parse_counts(const std::string& out) {
  std::map<std::string, double> r;
  std::istringstream in(out);
  std::string key;
  double value;
  while (in >> key >> value) r[key] += value;
  return r;
}

// meshio: counts per cell type, sums of cell data, and for every tetra/tetra10 the corner
// orientation (VTK corner order = ours) and, for tetra10, the distance of each VTK edge node
// (edges 01 12 20 03 13 23) to its edge's straight midpoint relative to the edge length.
const char* kMeshioCheck = R"(
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
p = m.points
print("nodes", len(p))
edges = [(0,1),(1,2),(2,0),(0,3),(1,3),(2,3)]
for i, c in enumerate(m.cells):
    print("cells_" + c.type, len(c.data))
    if c.type in ("tetra", "tetra10"):
        t = c.data
        a, b, cc, d = (p[t[:, k]] for k in range(4))
        vol = np.einsum("ij,ij->i", np.cross(b - a, cc - a), d - a)
        print("min_volume", vol.min())
        if c.type == "tetra10":
            worst = 0.0
            for e, (u, v) in enumerate(edges):
                mid = 0.5 * (p[t[:, u]] + p[t[:, v]])
                rel = np.linalg.norm(p[t[:, 4 + e]] - mid, axis=1) / np.linalg.norm(p[t[:, v]] - p[t[:, u]], axis=1)
                worst = max(worst, rel.max())
            print("worst_mid", worst)
    for name, data in m.cell_data.items():
        print("sum_%s_%s" % (name, c.type), int(np.sum(data[i])))
)";

const char* kGmshUnvCheck = R"(
import sys, gmsh
gmsh.initialize(["-v", "0"])
gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(sys.argv[1])
tags, coords, _ = gmsh.model.mesh.getNodes()
print("nodes", len(tags))
types, etags, enodes = gmsh.model.mesh.getElements()
for t, e in zip(types, etags):
    print("type%d" % t, len(e))
for t in (4, 11):
    if t in types:
        loc, w = gmsh.model.mesh.getIntegrationPoints(t, "Gauss4")
        jac, det, pts = gmsh.model.mesh.getJacobians(t, loc)
        print("mindet", min(det))
gmsh.finalize()
)";

io::VolumeMeshData quadratic() { return io::to_volume_mesh_data(io::testing::cube_quadratic_mesh(2)); }
io::VolumeMeshData linear() { return io::to_volume_mesh_data(io::testing::cube_tet_mesh(2)); }

long sum_where(const Tags& tags) { return tags.sum(); }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Reads a number written by format_real back the way a FORTRAN or C reader does (D = e).
double read_back(std::string text) {
  for (char& c : text)
    if (c == 'D') c = 'e';
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  EXPECT_EQ(*end, '\0') << text;
  return x;
}

/// Number of characters of the shortest text that reads back exactly.
int shortest_chars(double x) {
  char buf[40];
  return static_cast<int>(std::to_chars(buf, buf + sizeof buf, x).ptr - buf);
}

// Prints every point meshio reads, in file order.
const char* kMeshioPoints = R"(
import sys, meshio
for p in meshio.read(sys.argv[1]).points:
    print("%.17g %.17g %.17g" % tuple(p))
)";

/// The largest difference between `points` (x y z per node) and `nodes`, relative to
/// max(1, |node|); infinity when the counts differ.
double max_point_error(const std::vector<double>& points, const Points& nodes) {
  if (static_cast<Eigen::Index>(points.size()) != 3 * nodes.rows()) return INFINITY;
  double worst = 0;
  for (Eigen::Index v = 0; v < nodes.rows(); ++v) {
    const Eigen::RowVector3d p(points[3 * v], points[3 * v + 1], points[3 * v + 2]);
    worst = std::max(worst, (p - nodes.row(v)).cwiseAbs().maxCoeff() / std::max(1.0, nodes.row(v).norm()));
  }
  return worst;
}


}  // namespace

TEST(IoFormats, VtuReadByMeshioWithPositiveQuadraticTets) {
  if (!io::testing::python_has("meshio")) GTEST_SKIP() << "python3 meshio not importable";
  const std::string dir = io::testing::temp_dir("vtu");
  for (const io::VolumeMeshData& d : {quadratic(), linear()}) {
    SCOPED_TRACE(d.order);
    const std::string path = dir + "/m" + std::to_string(d.order) + ".vtu";
    io::write_vtu(path, d);
    const auto r = run_python(kMeshioCheck, {path});
    ASSERT_EQ(r.status, 0) << r.output;
    auto c = parse_counts(r.output);
    const std::string tet = d.order == 2 ? "tetra10" : "tetra", tri = d.order == 2 ? "triangle6" : "triangle";
    EXPECT_EQ(c["nodes"], d.nodes.rows());
    EXPECT_EQ(c["cells_" + tet], d.tets.rows());
    EXPECT_EQ(c["cells_" + tri], d.triangles.rows());
    EXPECT_GT(c["min_volume"], 0.0);
    EXPECT_EQ(c["sum_region_" + tet], sum_where(d.tet_region));
    EXPECT_EQ(c["sum_cad_face_" + tri], sum_where(d.triangle_face));
    EXPECT_EQ(c["sum_cad_face_" + tet], 0);
    if (d.order == 2) {
      EXPECT_LT(c["worst_mid"], 0.2) << "VTK edge nodes not on their edges";
    }
  }
  fs::remove_all(dir);
}

TEST(IoFormats, AbaqusReadByMeshioAndSurfacesMatchTriangles) {
  const std::string dir = io::testing::temp_dir("inp");
  const io::VolumeMeshData d = quadratic();
  const std::string path = dir + "/m.inp";
  io::write_abaqus(path, d);
  if (io::testing::python_has("meshio")) {
    const auto r = run_python(kMeshioCheck, {path});
    ASSERT_EQ(r.status, 0) << r.output;
    auto c = parse_counts(r.output);
    EXPECT_EQ(c["nodes"], d.nodes.rows());
    EXPECT_EQ(c["cells_tetra10"], d.tets.rows());
    EXPECT_GT(c["min_volume"], 0.0);
    EXPECT_LT(c["worst_mid"], 0.2) << "C3D10 edge nodes not on their edges";
  }
  // Parse the element-based surfaces back: each (element, S<k>) must be exactly one boundary
  // triangle of that CAD face, and every triangle must be listed once.
  std::map<std::string, std::vector<int>> elsets;
  std::map<int, std::vector<std::pair<std::string, int>>> surfaces;  // face -> (elset, label)
  std::istringstream in(slurp(path));
  std::string line, current_elset;
  int current_surface = 0;
  while (std::getline(in, line)) {
    if (line.rfind("*ELSET, ELSET=", 0) == 0) {
      current_elset = line.substr(14);
      current_surface = 0;
    } else if (line.rfind("*SURFACE, NAME=face_", 0) == 0) {
      current_surface = std::stoi(line.substr(20));
      current_elset.clear();
    } else if (line[0] == '*') {
      current_elset.clear();
      current_surface = 0;
    } else if (!current_elset.empty()) {
      std::istringstream ids(line);
      std::string id;
      while (std::getline(ids, id, ',')) elsets[current_elset].push_back(std::stoi(id));
    } else if (current_surface) {
      const auto comma = line.find(',');
      surfaces[current_surface].push_back({line.substr(0, comma), std::stoi(line.substr(line.find('S', comma) + 1))});
    }
  }
  std::multiset<std::pair<int, std::array<int, 3>>> listed, expected;
  for (const auto& [face, entries] : surfaces)
    for (const auto& [elset, label] : entries)
      for (int e : elsets.at(elset)) {
        std::array<int, 3> tri;
        for (int k = 0; k < 3; ++k) tri[k] = d.tets(e - 1, io::kAbaqusTetFace[label - 1][k]);
        std::sort(tri.begin(), tri.end());
        listed.insert({face, tri});
      }
  for (int f = 0; f < d.triangles.rows(); ++f) {
    std::array<int, 3> tri = {d.triangles(f, 0), d.triangles(f, 1), d.triangles(f, 2)};
    std::sort(tri.begin(), tri.end());
    expected.insert({d.triangle_face(f), tri});
  }
  EXPECT_EQ(listed, expected);
  EXPECT_EQ(surfaces.size(), 7u);
  fs::remove_all(dir);
}

TEST(IoFormats, AbaqusRejectsTriangleWithoutTet) {
  const std::string dir = io::testing::temp_dir("inp_bad");
  io::VolumeMeshData d = linear();
  // Corners 0 and 1 of the grid with the opposite corner: not a face of any tet.
  d.triangles.row(0) << 0, 1, static_cast<int>(d.nodes.rows()) - 1;
  EXPECT_THROW(io::write_abaqus(dir + "/m.inp", d), Error);
  EXPECT_FALSE(fs::exists(dir + "/m.inp"));
  fs::remove_all(dir);
}

// CalculiX reads at most 20 characters of a number; UNV's 1P3D25.16 wants an exponent (a number
// without one would be read divided by 10) and 17 significant digits fit its 24.
TEST(IoFormats, RealFormatKeepsTheMostPrecisionThatFits) {
  const io::detail::RealFormat inp{}, unv{'D', true};
  const double values[] = {-0.1, 0.5, 1.2246467991473532e-16, -1.2246467991473532e-16, 1e-300,
                           -1.2246467991473532e-300, 4.9406564584124654e-324, 1e300, -DBL_MAX,
                           123456789012345678.0, -0.0, 0.0, 1234.5678901234567, -9.8765432109876543e-5};
  for (double x : values) {
    SCOPED_TRACE(x);
    const std::string a(io::detail::format_real(x, 20, inp).view());
    ASSERT_LE(a.size(), 20u) << a;
    const double ax = read_back(a);
    if (shortest_chars(x) <= 20) {
      EXPECT_EQ(ax, x) << a;  // exact when the shortest exact text fits
    } else {
      EXPECT_EQ(a.size(), 20u) << a << ": a digit more would have fitted";
      EXPECT_LE(std::abs(ax - x), 1e-12 * std::abs(x)) << a;  // >= 13 digits
    }
    EXPECT_EQ(std::signbit(ax), std::signbit(x)) << a;
    const std::string u(io::detail::format_real(x, 24, unv).view());
    ASSERT_LE(u.size(), 24u) << u;
    const auto d = u.find('D');
    ASSERT_NE(d, std::string::npos) << u;
    EXPECT_TRUE(u[d + 1] == '+' || u[d + 1] == '-') << u;
    EXPECT_EQ(u.find('.'), x < 0 || std::signbit(x) ? 2u : 1u) << u << ": 1P puts one digit before the point";
    EXPECT_EQ(d - u.find('.') - 1, 16u) << u << ": D25.16 has 16 decimals";
    EXPECT_EQ(read_back(u), x) << u;  // 17 significant digits read back exactly
  }
  EXPECT_EQ(std::string(io::detail::format_real(-0.0, 20, inp).view()), "-0");
  EXPECT_EQ(std::string(io::detail::format_real(-0.1, 24, unv).view()), "-1.0000000000000001D-01");
  for (double bad : {NAN, INFINITY, -INFINITY}) {
    try {
      io::detail::format_real(bad, 20, inp);
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.stage(), Stage::io);
      EXPECT_EQ(e.code(), ExitCode::meshing);
    }
  }
  EXPECT_THROW(io::detail::format_real(-1.5e-300, 4, inp), Error);  // not one digit fits
}

// A rotated mesh has coordinates like 1.2246467991473532e-16: every .inp number stays within 20
// characters and meshio reads them back to 13 digits; every .unv field keeps its column and Gmsh
// reads the coordinates back exactly. A NaN coordinate is an error, and no file is left.
TEST(IoFormats, InpAndUnvNumbersFitTheirFieldsOnARotatedMesh) {
  const std::string dir = io::testing::temp_dir("fields");
  const QuadraticTetMesh q = io::testing::quarter_turned(io::testing::cube_quadratic_mesh(2));
  int long_shortest = 0;
  for (Eigen::Index v = 0; v < q.nodes.rows(); ++v)
    for (int k = 0; k < 3; ++k) long_shortest += shortest_chars(q.nodes(v, k)) > 20;
  ASSERT_GT(long_shortest, 10) << "the test mesh has no coordinate that needs shortening";

  io::write_mesh(dir + "/m.inp", q);
  std::istringstream inp(slurp(dir + "/m.inp"));
  std::string line;
  bool in_nodes = false;
  int node_lines = 0;
  while (std::getline(inp, line)) {
    if (line[0] == '*') {
      in_nodes = line.rfind("*NODE", 0) == 0;
      continue;
    }
    if (!in_nodes) continue;
    ++node_lines;
    std::istringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) {
      while (!field.empty() && field[0] == ' ') field.erase(0, 1);
      EXPECT_LE(field.size(), 20u) << line;
    }
  }
  EXPECT_EQ(node_lines, q.nodes.rows());
  if (io::testing::python_has("meshio")) {
    const auto r = run_python(kMeshioPoints, {dir + "/m.inp"});
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_LE(max_point_error(io::testing::numbers_in(r.output), q.nodes), 1e-13);
  }

  io::write_mesh(dir + "/m.unv", q);
  std::istringstream unv(slurp(dir + "/m.unv"));
  ASSERT_TRUE(std::getline(unv, line) && std::getline(unv, line));
  ASSERT_EQ(line, "  2411");
  for (Eigen::Index v = 0; v < q.nodes.rows(); ++v) {
    ASSERT_TRUE(std::getline(unv, line));
    EXPECT_EQ(line.size(), 40u) << "4I10: " << line;
    ASSERT_TRUE(std::getline(unv, line));
    ASSERT_EQ(line.size(), 75u) << "3D25.16: " << line;
    for (int k = 0; k < 3; ++k) {
      const std::string field = line.substr(25 * k, 25);
      EXPECT_EQ(field[0], ' ') << line;
      EXPECT_EQ(read_back(field.substr(field.find_first_not_of(' '))), q.nodes(v, k)) << field;
    }
  }
  ASSERT_TRUE(std::getline(unv, line));
  EXPECT_EQ(line, "    -1");
  if (io::testing::python_has("gmsh")) {
    EXPECT_EQ(max_point_error(io::testing::gmsh_node_coordinates(dir + "/m.unv"), q.nodes), 0.0);
  }

  QuadraticTetMesh broken = q;
  broken.nodes(3, 1) = NAN;
  for (const std::string ext : {".inp", ".unv"}) {
    try {
      io::write_mesh(dir + "/nan" + ext, broken);
      FAIL() << ext;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::meshing) << e.what();
      EXPECT_NE(std::string(e.what()).find("nan"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir + "/nan" + ext));
  }
  fs::remove_all(dir);
}

// --units: the written coordinates are the file's times the unit ratio, exactly 1 for the file's
// own unit.
TEST(IoFormats, MeshUnitScalesFromTheFileUnit) {
  EXPECT_EQ(io::mesh_unit("file", "in", 0.0254).scale_from_file, 1.0);
  EXPECT_EQ(io::mesh_unit("file", "in", 0.0254).name, "in");
  EXPECT_EQ(io::mesh_unit("mm", "mm", 1e-3).scale_from_file, 1.0);
  EXPECT_EQ(io::mesh_unit("m", "mm", 1e-3).scale_from_file, 1e-3);
  EXPECT_DOUBLE_EQ(io::mesh_unit("mm", "in", 0.0254).scale_from_file, 25.4);
  EXPECT_DOUBLE_EQ(io::mesh_unit("in", "m", 1).scale_from_file, 1 / 0.0254);
  EXPECT_EQ(io::mesh_unit("mm", "m", 1).name, "mm");
  EXPECT_THROW(io::mesh_unit("cm", "mm", 1e-3), Error);
  EXPECT_EQ(io::mesh_unit_names(), (std::vector<std::string>{"file", "mm", "m", "in"}));

  const std::string dir = io::testing::temp_dir("scale");
  const QuadraticTetMesh q = io::testing::cube_quadratic_mesh(2);
  io::WriteOptions options;
  options.scale = 25.4;
  io::write_mesh(dir + "/m.inp", q, options);
  if (io::testing::python_has("meshio")) {
    const auto r = run_python(kMeshioPoints, {dir + "/m.inp"});
    ASSERT_EQ(r.status, 0) << r.output;
    const Points scaled = q.nodes * 25.4;
    EXPECT_LE(max_point_error(io::testing::numbers_in(r.output), scaled), 1e-13);
  }
  fs::remove_all(dir);
}

TEST(IoFormats, UnvReadByGmsh) {
  if (!io::testing::python_has("gmsh")) GTEST_SKIP() << "python3 gmsh not importable";
  const std::string dir = io::testing::temp_dir("unv");
  for (const io::VolumeMeshData& d : {quadratic(), linear()}) {
    SCOPED_TRACE(d.order);
    const std::string path = dir + "/m" + std::to_string(d.order) + ".unv";
    io::write_unv(path, d);
    const auto r = run_python(kGmshUnvCheck, {path});
    ASSERT_EQ(r.status, 0) << r.output;
    auto c = parse_counts(r.output);
    EXPECT_EQ(c["nodes"], d.nodes.rows());
    EXPECT_EQ(c[d.order == 2 ? "type11" : "type4"], d.tets.rows());
    EXPECT_EQ(c[d.order == 2 ? "type9" : "type2"], d.triangles.rows());
    EXPECT_GT(c["mindet"], 0.0) << "Gmsh sees an inverted element (UNV node order?)";
  }
  // Groups: one per CAD face with exactly its triangles.
  const std::string text = slurp(dir + "/m2.unv");
  const io::VolumeMeshData d = quadratic();
  for (int f = 1; f <= 7; ++f) {
    const auto at = text.find("\nface_" + std::to_string(f) + "\n");
    ASSERT_NE(at, std::string::npos) << f;
    const auto line_start = text.rfind('\n', at - 1) + 1;
    std::istringstream header(text.substr(line_start, at - line_start));
    long v, count = 0;
    for (int k = 0; k < 8 && header >> v; ++k) count = v;
    EXPECT_EQ(count, (d.triangle_face.array() == f).count()) << f;
  }
  fs::remove_all(dir);
}

TEST(IoFormats, MeditLinearReadByMeshioAndRoundTrip) {
  const std::string dir = io::testing::temp_dir("medit_lin");
  const io::VolumeMeshData d = linear();
  io::write_medit(dir + "/m.mesh", d);
  if (io::testing::python_has("meshio")) {
    const auto r = run_python(kMeshioCheck, {dir + "/m.mesh"});
    ASSERT_EQ(r.status, 0) << r.output;
    auto c = parse_counts(r.output);
    EXPECT_EQ(c["nodes"], d.nodes.rows());
    EXPECT_EQ(c["cells_tetra"], d.tets.rows());
    EXPECT_EQ(c["cells_triangle"], d.triangles.rows());
    EXPECT_GT(c["min_volume"], 0.0);
    EXPECT_EQ(c["sum_medit:ref_triangle"], sum_where(d.triangle_face));
  }
  const io::VolumeMeshData back = io::read_medit(dir + "/m.mesh");
  EXPECT_EQ(back.order, 1);
  EXPECT_TRUE(back.nodes == d.nodes);
  EXPECT_TRUE(back.tets == d.tets);
  EXPECT_TRUE(back.triangles == d.triangles);
  EXPECT_TRUE(back.tet_region == d.tet_region);
  EXPECT_TRUE(back.triangle_face == d.triangle_face);
  fs::remove_all(dir);
}

TEST(IoFormats, MeditQuadraticRoundTripAndHeader) {
  const std::string dir = io::testing::temp_dir("medit_p2");
  const io::VolumeMeshData d = quadratic();
  io::write_medit(dir + "/m.mesh", d);
  const std::string text = slurp(dir + "/m.mesh");
  EXPECT_NE(text.find("Order 2\n"), std::string::npos);
  const int corners = static_cast<int>(io::testing::cube_tet_mesh(2).vertices.rows());
  EXPECT_NE(text.find("NumberOfP1Dofs " + std::to_string(corners) + "\n"), std::string::npos);
  const io::VolumeMeshData back = io::read_medit(dir + "/m.mesh");
  EXPECT_EQ(back.order, 2);
  EXPECT_TRUE(back.nodes == d.nodes);
  EXPECT_TRUE(back.tets == d.tets);
  EXPECT_TRUE(back.triangles == d.triangles);
  EXPECT_TRUE(back.tet_region == d.tet_region);
  EXPECT_TRUE(back.triangle_face == d.triangle_face);

  // A file declaring another node order (here Gmsh's) through TetrahedraP2Ordering.
  std::ostringstream gm;
  gm << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << d.nodes.rows() << "\n";
  for (int v = 0; v < d.nodes.rows(); ++v) gm << d.nodes(v, 0) << ' ' << d.nodes(v, 1) << ' ' << d.nodes(v, 2) << " 0\n";
  gm << "TetrahedraP2Ordering\n10\n2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 2\n1 1 0 0\n0 1 1 0\n1 0 1 0\n"
        "1 0 0 1\n0 0 1 1\n0 1 0 1\nTetrahedraP2\n" << d.tets.rows() << "\n";
  for (int t = 0; t < d.tets.rows(); ++t) {
    for (int k = 0; k < 10; ++k) gm << d.tets(t, k) + 1 << ' ';
    gm << d.tet_region(t) << "\n";
  }
  gm << "End\n";
  { std::ofstream(dir + "/gmsh_order.mesh") << gm.str(); }
  const io::VolumeMeshData reordered = io::read_medit(dir + "/gmsh_order.mesh");
  EXPECT_TRUE(reordered.tets == d.tets);
  fs::remove_all(dir);
}

TEST(IoFormats, MeditRenumbersWhenCornersAreNotFirst) {
  const std::string dir = io::testing::temp_dir("medit_renum");
  io::VolumeMeshData d = quadratic();
  // Reverse the node numbering so mid-edge nodes come first.
  const int n = static_cast<int>(d.nodes.rows());
  io::VolumeMeshData r = d;
  for (int v = 0; v < n; ++v) r.nodes.row(n - 1 - v) = d.nodes.row(v);
  r.tets = (n - 1) - d.tets.array();
  r.triangles = (n - 1) - d.triangles.array();
  io::write_medit(dir + "/m.mesh", r);
  const io::VolumeMeshData back = io::read_medit(dir + "/m.mesh");
  ASSERT_EQ(back.tets.rows(), r.tets.rows());
  for (int t = 0; t < r.tets.rows(); ++t)
    for (int k = 0; k < 10; ++k) ASSERT_TRUE(back.nodes.row(back.tets(t, k)) == r.nodes.row(r.tets(t, k)));
  const int corners = static_cast<int>(io::testing::cube_tet_mesh(2).vertices.rows());
  EXPECT_LT(back.tets.leftCols(4).maxCoeff(), corners);
  fs::remove_all(dir);
}

TEST(IoFormats, WriteMeshDispatchesByExtension) {
  const std::string dir = io::testing::temp_dir("dispatch");
  const QuadraticTetMesh q = io::testing::cube_quadratic_mesh(2);
  const auto exts = io::supported_extensions();
  EXPECT_EQ(exts, (std::vector<std::string>{".msh", ".vtu", ".inp", ".unv", ".mesh"}));
  for (const auto& ext : exts) {
    io::write_mesh(dir + "/m" + ext, q);
    EXPECT_GT(fs::file_size(dir + "/m" + ext), 1000u) << ext;
  }
  EXPECT_EQ(slurp(dir + "/m.msh").substr(0, 20), "$MeshFormat\n4.1 0 8\n");
  EXPECT_EQ(slurp(dir + "/m.vtu").substr(0, 5), "<?xml");
  EXPECT_EQ(slurp(dir + "/m.inp").substr(0, 8), "*HEADING");
  EXPECT_EQ(slurp(dir + "/m.unv").substr(0, 12), "    -1\n  241");
  EXPECT_EQ(slurp(dir + "/m.mesh").substr(0, 22), "MeshVersionFormatted 2");
  io::WriteOptions v22;
  v22.msh = {io::MshVersion::v22, true};
  io::write_mesh(dir + "/UPPER.MSH", q, v22);
  EXPECT_EQ(slurp(dir + "/UPPER.MSH").substr(0, 20), "$MeshFormat\n2.2 1 8\n");
  io::write_mesh(dir + "/lin.inp", io::testing::cube_tet_mesh(2));
  EXPECT_NE(slurp(dir + "/lin.inp").find("TYPE=C3D4"), std::string::npos);
  for (const std::string bad : {"/m.stl", "/m", "/m.msh.bak"}) {
    try {
      io::write_mesh(dir + bad, q);
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.stage(), Stage::io);
      EXPECT_EQ(e.code(), ExitCode::usage);
    }
    EXPECT_FALSE(fs::exists(dir + bad));
  }
  for (const auto& ext : exts) {
    const std::string path = dir + "/missing/m" + ext;
    try {
      io::write_mesh(path, q);
      FAIL() << ext;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::input) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("cannot write " + path, 0), 0u) << e.what();
    }
    EXPECT_FALSE(fs::exists(path));
  }
  fs::remove_all(dir);
}
