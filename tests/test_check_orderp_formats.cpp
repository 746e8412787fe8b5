// Writers of order 3 and 4 (issue 15): Gmsh's own P3/P4 mesh of the torus sample, read by
// read_msh, written as MSH 4.1/2.2 (ASCII and binary), VTU and Medit, and read back by real
// readers: Gmsh (same element types, same node coordinates per element), VTK (its Lagrange cells
// evaluate where our own map does), meshio (cell counts), our reader (byte-identical re-write),
// and curvemesh-check (the same verdict as on Gmsh's file). Abaqus and UNV refuse order 3.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "curvemesh/bezier/order_p.h"
#include "curvemesh/core/error.h"
#include "curvemesh/io/formats.h"
#include "curvemesh/io/msh.h"
#include "curvemesh/io/write_mesh.h"
#include "io_test_support.h"

namespace fs = std::filesystem;
using namespace curvemesh;
using curvemesh::testing::read_text;
using curvemesh::testing::run_command;
using curvemesh::testing::shell_quote;

namespace {

const std::string kGmsh = "/usr/bin/gmsh";

fs::path work_dir(const std::string& name) {
  const fs::path dir = fs::path(CURVEMESH_BINARY_DIR) / "test_check_orderp_formats" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Gmsh's unoptimised order-p mesh of the torus sample (one thread, fixed seed: deterministic).
fs::path gmsh_torus(const fs::path& dir, int p) {
  const fs::path out = dir / "gmsh.msh";
  const std::string command = kGmsh + " " + shell_quote(std::string(CURVEMESH_SAMPLES_DIR) + "/torus.step") +
                              " -3 -order " + std::to_string(p) +
                              " -nt 1 -v 1 -format msh41 -setnumber Mesh.RandomSeed 1 -o " + shell_quote(out.string());
  const auto r = run_command(command);
  EXPECT_EQ(r.exit_code, 0) << command << "\n" << r.output;
  return out;
}

// Per Gmsh element type: count, and the largest coordinate difference between the two files'
// elements once each file's elements (rows of node coordinates in element order) are sorted.
const char* kGmshCompare = R"(
import sys, json, gmsh, numpy as np
def elements(path):
    gmsh.initialize(["-v", "0"]); gmsh.option.setNumber("General.Terminal", 0); gmsh.open(path)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    at = {int(t): coords[3 * i:3 * i + 3] for i, t in enumerate(tags)}
    out = {}
    types, _, nodes = gmsh.model.mesh.getElements()
    for t, n in zip(types, nodes):
        k = gmsh.model.mesh.getElementProperties(t)[3]
        rows = np.array([np.concatenate([at[int(v)] for v in n[e * k:(e + 1) * k]]) for e in range(len(n) // k)])
        out[int(t)] = rows[np.lexsort(np.round(rows, 9).T[::-1])]
    gmsh.finalize()
    return out
a, b = elements(sys.argv[1]), elements(sys.argv[2])
print(json.dumps({str(t): [len(a[t]), len(b.get(t, [])), float(np.abs(a[t] - b[t]).max()) if t in b and len(b[t]) == len(a[t]) else -1.0] for t in a}))
)";

// Every cell of a .vtu: its VTK type and where VTK's own interpolation puts the parametric point
// (0.1, 0.2, 0.3) (tets) or (0.2, 0.3) (triangles).
const char* kVtkEvaluate = R"(
import sys, vtk
r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName(sys.argv[1]); r.Update()
g = r.GetOutput()
for c in range(g.GetNumberOfCells()):
    cell = g.GetCell(c)
    pc = [0.1, 0.2, 0.3] if cell.GetCellDimension() == 3 else [0.2, 0.3, 0.0]
    x = [0.0, 0.0, 0.0]; w = [0.0] * cell.GetNumberOfPoints()
    cell.EvaluateLocation(vtk.reference(0), pc, x, w)
    print(g.GetCellType(c), "%.17g %.17g %.17g" % tuple(x))
)";

// VTK's own node order of its Lagrange tet and triangle, orders 1..8: "tet|tri p a0 a1 a2 a3" per node.
const char* kVtkLattices = R"(
import vtk
for p in range(1, 9):
    n = (p + 1) * (p + 2) * (p + 3) // 6
    t = vtk.vtkLagrangeTetra(); t.GetPointIds().SetNumberOfIds(n); t.GetPoints().SetNumberOfPoints(n); t.Initialize()
    for i in range(n):
        b = [0, 0, 0, 0]; t.ToBarycentricIndex(i, b)
        print("tet", p, b[3], b[0], b[1], b[2])  # VTK's corners 0 1 2 3 carry b3 b0 b1 b2
    m = (p + 1) * (p + 2) // 2
    f = vtk.vtkLagrangeTriangle(); f.GetPointIds().SetNumberOfIds(m); f.GetPoints().SetNumberOfPoints(m); f.Initialize()
    pc = f.GetParametricCoords()
    for i in range(m):
        u, v = pc[3 * i], pc[3 * i + 1]
        print("tri", p, round((1 - u - v) * p), round(u * p), round(v * p), 0)
)";

nlohmann::json check_report(const fs::path& msh) {
  const fs::path report = msh.parent_path() / (msh.filename().string() + "_check.json");
  const auto r = run_command(shell_quote(std::string(CURVEMESH_BINARY_DIR) + "/bin/curvemesh-check") + " " +
                             shell_quote(msh.string()) + " -q --report " + shell_quote(report.string()));
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  std::ifstream in(report);
  return in.good() ? nlohmann::json::parse(in) : nlohmann::json::object();
}

class OrderP : public ::testing::TestWithParam<int> {};

TEST_P(OrderP, GmshMeshRewrittenInEveryFormatReadsBackTheSame) {
  if (!fs::exists(kGmsh)) GTEST_SKIP() << "gmsh absent";
  const int p = GetParam();
  const fs::path dir = work_dir("p" + std::to_string(p));
  const fs::path source = gmsh_torus(dir, p);
  const io::VolumeMeshData d = io::read_msh(source.string()).mesh;
  ASSERT_EQ(d.order, p);
  ASSERT_GT(d.tets.rows(), 0);
  const nlohmann::json gmsh_check = check_report(source);
  ASSERT_TRUE(gmsh_check.contains("quality"));

  // MSH: every variant reads back to the same mesh and re-writes byte-identically; Gmsh reads the
  // same elements (types 29/30, 21/23) at the same coordinates; curvemesh-check gives Gmsh's verdict.
  for (const auto version : {io::MshVersion::v41, io::MshVersion::v22})
    for (const bool binary : {false, true}) {
      const std::string name = std::string(version == io::MshVersion::v41 ? "v41" : "v22") + (binary ? "_bin" : "");
      const fs::path out = dir / (name + ".msh"), again = dir / (name + "_again.msh");
      io::write_msh(out.string(), d, {version, binary});
      const io::VolumeMeshData back = io::read_msh(out.string()).mesh;
      EXPECT_EQ(back.order, p);
      EXPECT_EQ(back.nodes, d.nodes) << name;
      EXPECT_EQ(back.tets, d.tets) << name;
      EXPECT_EQ(back.triangles, d.triangles) << name;
      io::write_msh(again.string(), back, {version, binary});
      EXPECT_EQ(read_text(out.string()), read_text(again.string())) << name << ": re-write differs";

      if (io::testing::python_has("gmsh")) {
        const auto r = io::testing::run_python(kGmshCompare, {source.string(), out.string()});
        ASSERT_EQ(r.status, 0) << r.output;
        const auto j = nlohmann::json::parse(r.output);
        for (const int type : {gmsh_tet_type(p), gmsh_tri_type(p)}) {
          ASSERT_TRUE(j.contains(std::to_string(type))) << name << " type " << type << ": " << r.output;
          const auto& e = j[std::to_string(type)];
          EXPECT_GT(e[0].get<long>(), 0);
          EXPECT_EQ(e[0].get<long>(), e[1].get<long>()) << name << " type " << type;
          EXPECT_EQ(e[2].get<double>(), 0.0) << name << " type " << type;
        }
      }
      if (io::testing::python_has("meshio")) {
        const auto r = io::testing::run_python(
            "import sys, meshio\nm = meshio.read(sys.argv[1])\nprint(len(m.points), sum(len(c.data) for c in m.cells if c.type == sys.argv[2]),"
            " sum(len(c.data) for c in m.cells if c.type == sys.argv[3]))\n",
            {out.string(), p == 3 ? "tetra20" : "tetra35", p == 3 ? "triangle10" : "triangle15"});
        EXPECT_EQ(io::testing::numbers_in(r.output),
                  (std::vector<double>{double(d.nodes.rows()), double(d.tets.rows()), double(d.triangles.rows())}))
            << name << ": " << r.output;
      }
      const nlohmann::json ours = check_report(out);
      ASSERT_TRUE(ours.contains("quality")) << name;
      EXPECT_EQ(ours["mesh"]["order"], p);
      EXPECT_EQ(ours["mesh"]["tetrahedra"], gmsh_check["mesh"]["tetrahedra"]);
      EXPECT_EQ(ours["invalid_elements"].size(), gmsh_check["invalid_elements"].size()) << name;
      EXPECT_EQ(ours["quality"]["certified_invalid"], gmsh_check["quality"]["certified_invalid"]) << name;
      EXPECT_EQ(ours["quality"]["certified_valid"], gmsh_check["quality"]["certified_valid"]) << name;
      EXPECT_EQ(ours["quality"]["undecided"], gmsh_check["quality"]["undecided"]) << name;
      EXPECT_EQ(ours["quality"]["min_scaled_jacobian"], gmsh_check["quality"]["min_scaled_jacobian"]) << name;
    }

  // VTU: VTK's Lagrange cells evaluate where our own map of the same element does.
  const fs::path vtu = dir / "m.vtu";
  io::write_mesh(vtu.string(), d);
  if (io::testing::python_has("vtk")) {
    const auto r = io::testing::run_python(kVtkEvaluate, {vtu.string()});
    ASSERT_EQ(r.status, 0);
    const std::vector<double> v = io::testing::numbers_in(r.output);
    ASSERT_EQ(v.size(), static_cast<std::size_t>(4 * (d.tets.rows() + d.triangles.rows())));
    const TetBasis tet = make_tet_basis(p);
    const SimplexConversion tri = make_tri_conversion(p);
    double worst = 0, size = (d.nodes.colwise().maxCoeff() - d.nodes.colwise().minCoeff()).norm();
    for (Eigen::Index c = 0; c < d.tets.rows() + d.triangles.rows(); ++c) {
      const bool is_tet = c < d.tets.rows();
      const SimplexConversion& conv = is_tet ? tet.conversion : tri;
      const ElementPoints control =
          to_bezier(conv, gather_element(d.nodes, is_tet ? d.tets : d.triangles, is_tet ? c : c - d.tets.rows()));
      const Eigen::Vector4d lambda = is_tet ? Eigen::Vector4d(0.4, 0.1, 0.2, 0.3) : Eigen::Vector4d(0.5, 0.2, 0.3, 0);
      const Eigen::Vector3d x = eval_map(conv.nodes, control, lambda);
      const std::size_t at = static_cast<std::size_t>(4 * c);
      EXPECT_EQ(v[at], is_tet ? 71 : 69);
      worst = std::max(worst, (x - Eigen::Vector3d(v[at + 1], v[at + 2], v[at + 3])).norm());
    }
    EXPECT_LT(worst, 1e-12 * size) << "VTK places the nodes elsewhere";
    std::printf("[vtk] P%d: %ld tets, %ld triangles, largest VTK - ours %.3g (mesh size %.3g)\n", p,
                static_cast<long>(d.tets.rows()), static_cast<long>(d.triangles.rows()), worst, size);
  }
  if (io::testing::python_has("meshio")) {
    const auto r = io::testing::run_python(
        "import sys, meshio\nm = meshio.read(sys.argv[1])\n"
        "print(len(m.points), sum(len(c.data) for c in m.cells if c.type == 'VTK_LAGRANGE_TETRAHEDRON'),"
        " sum(len(c.data) for c in m.cells if c.type == 'VTK_LAGRANGE_TRIANGLE'))\n",
        {vtu.string()});
    EXPECT_EQ(io::testing::numbers_in(r.output),
              (std::vector<double>{double(d.nodes.rows()), double(d.tets.rows()), double(d.triangles.rows())}))
        << r.output;
  }

  // Medit: TetrahedraP<p> in the internal order, named by its ordering keyword.
  const fs::path mesh = dir / "m.mesh";
  io::write_mesh(mesh.string(), d);
  const std::string text = read_text(mesh.string());
  const std::string pk = std::to_string(p);
  EXPECT_NE(text.find("\nOrder " + pk + "\n"), std::string::npos);
  EXPECT_NE(text.find("\nTetrahedraP" + pk + "Ordering\n" + std::to_string(tet_node_count(p)) + "\n"), std::string::npos);
  EXPECT_NE(text.find("\nTetrahedraP" + pk + "\n" + std::to_string(d.tets.rows()) + "\n"), std::string::npos);
  EXPECT_NE(text.find("\nTrianglesP" + pk + "\n" + std::to_string(d.triangles.rows()) + "\n"), std::string::npos);
  const io::VolumeMeshData medit = io::read_medit(mesh.string());  // nodes renumbered corners first
  ASSERT_EQ(medit.order, p);
  ASSERT_EQ(medit.tets.rows(), d.tets.rows());
  ASSERT_EQ(medit.triangles.rows(), d.triangles.rows());
  EXPECT_EQ(medit.tet_region, d.tet_region);
  EXPECT_EQ(medit.triangle_face, d.triangle_face);
  double medit_gap = 0;
  for (Eigen::Index t = 0; t < d.tets.rows(); ++t)
    for (Eigen::Index k = 0; k < d.tets.cols(); ++k)
      medit_gap = std::max(medit_gap, (medit.nodes.row(medit.tets(t, k)) - d.nodes.row(d.tets(t, k))).norm());
  for (Eigen::Index f = 0; f < d.triangles.rows(); ++f)
    for (Eigen::Index k = 0; k < d.triangles.cols(); ++k)
      medit_gap = std::max(medit_gap, (medit.nodes.row(medit.triangles(f, k)) - d.nodes.row(d.triangles(f, k))).norm());
  EXPECT_EQ(medit_gap, 0.0);
  // Without the ordering keyword the node order is unknown: refused.
  const std::string keyword = "TetrahedraP" + pk + "Ordering";
  const std::size_t at = text.find(keyword);
  { std::ofstream(dir / "unordered.mesh") << text.substr(0, at) << "Unused" << text.substr(at + keyword.size()); }
  try {
    io::read_medit((dir / "unordered.mesh").string());
    ADD_FAILURE() << "read a TetrahedraP" << p << " without its ordering";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("without its " + keyword), std::string::npos) << e.what();
  }

  // Abaqus and UNV have no tetrahedron above order 2: a usage error, no file.
  for (const char* ext : {".inp", ".unv"}) {
    const fs::path out = dir / (std::string("m") + ext);
    try {
      io::write_mesh(out.string(), d);
      ADD_FAILURE() << ext << " accepted order " << p;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::usage);
      EXPECT_NE(std::string(e.what()).find("no tetrahedron of order " + pk), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(out));
  }
}

INSTANTIATE_TEST_SUITE_P(P3P4, OrderP, ::testing::Values(3, 4), [](const auto& info) {
  return "P" + std::to_string(info.param);
});

TEST(OrderPFormats, VtkLagrangeOrderIsVtksOwn) {
  if (!io::testing::python_has("vtk")) GTEST_SKIP() << "python3-vtk9 absent";
  const auto r = io::testing::run_python(kVtkLattices);
  ASSERT_EQ(r.status, 0);
  std::istringstream in(r.output);
  std::map<std::pair<std::string, int>, std::vector<MultiIndex>> vtk;
  std::string kind;
  for (int p; in >> kind >> p;) {
    MultiIndex a;
    in >> a[0] >> a[1] >> a[2] >> a[3];
    vtk[{kind, p}].push_back(a);
  }
  for (int p = 1; p <= 8; ++p) {
    EXPECT_EQ(vtk_tet_lattice(p), (vtk[{"tet", p}])) << "P" << p;
    EXPECT_EQ(tri_lattice(p), (vtk[{"tri", p}])) << "P" << p;
  }
}

}  // namespace
