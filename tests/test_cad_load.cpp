// load_cad: formats, units, bad inputs, sewing, multi-solid fusion.
#include <IGESControl_Controller.hxx>
#include <BRepBndLib.hxx>
#include <Bnd_Box.hxx>
#include <IGESControl_Reader.hxx>
#include <IGESControl_Writer.hxx>
#include <STEPControl_Reader.hxx>
#include <Interface_Static.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Writer.hxx>
#include <TopExp_Explorer.hxx>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "cad/read.h"
#include "cad_test_shapes.h"
#include "curvemesh/core/error.h"

using namespace curvemesh;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::path(CURVEMESH_BINARY_DIR) / "test_cad_load_tmp";
  fs::create_directories(d);
  return d;
}

std::string write_text(const std::string& name, const std::string& text) {
  const fs::path p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes `shape` as STEP whose length unit is labelled `unit` ("MM", "INCH", ...); OCCT 7.6
// writes the coordinates unchanged, so they are in `unit` in the file.
std::string write_step(const std::string& name, const TopoDS_Shape& shape, const char* unit = "MM") {
  STEPControl_Controller::Init();
  STEPControl_Writer writer;
  Interface_Static::SetCVal("write.step.unit", unit);
  writer.Transfer(shape, STEPControl_AsIs);
  const std::string path = (temp_dir() / name).string();
  EXPECT_EQ(writer.Write(path.c_str()), IFSelect_RetDone);
  Interface_Static::SetCVal("write.step.unit", "MM");
  return path;
}

// IGES with BRep solids (mode 1) or with trimmed faces only (mode 0).
std::string write_iges(const std::string& name, const TopoDS_Shape& shape, int mode) {
  IGESControl_Controller::Init();
  IGESControl_Writer writer("MM", mode);
  writer.AddShape(shape);
  writer.ComputeModel();
  const std::string path = (temp_dir() / name).string();
  EXPECT_TRUE(writer.Write(path.c_str()));
  return path;
}

ExitCode load_error_code(const std::string& path, std::string* message = nullptr,
                         const CadOptions& options = {}) {
  try {
    load_cad(path, options, silent_log());
  } catch (const Error& e) {
    if (message) *message = e.what();
    EXPECT_EQ(e.stage(), Stage::cad);
    return e.code();
  }
  return ExitCode::ok;
}

std::string real(const std::string& name) { return std::string(CURVEMESH_CAD_REAL_DIR) + "/" + name; }
bool have_real(const std::string& name) { return fs::exists(real(name)); }

}  // namespace

TEST(CadLoad, StepRoundTripKeepsMillimetres) {
  const std::string path = write_step("box_mm.STEP", cadtest::box(0, 0, 0, 10, 20, 30));
  const CadModel m = load_cad(path, {}, silent_log());
  EXPECT_EQ(m.info.format, "step");
  EXPECT_EQ(m.info.units, "mm");
  EXPECT_DOUBLE_EQ(m.info.unit_in_meters, 1e-3);
  EXPECT_EQ(m.info.solids, 1);
  EXPECT_EQ(m.info.faces, 6);
  EXPECT_FALSE(m.info.sewn);
  EXPECT_NEAR(m.info.volume, 6000, 1e-6);
  EXPECT_TRUE(m.info.bbox_max.isApprox(Eigen::Vector3d(10, 20, 30), 1e-9));
}

TEST(CadLoad, StepInInchesStaysInInches) {
  const std::string path = write_step("box_in.stp", cadtest::box(0, 0, 0, 1, 2, 3), "INCH");
  ASSERT_NE(read_text(path).find("(0.,0.,3.)"), std::string::npos);  // coordinates as written
  const CadModel m = load_cad(path, {}, silent_log());
  EXPECT_EQ(m.info.units, "in");
  EXPECT_DOUBLE_EQ(m.info.unit_in_meters, 0.0254);
  EXPECT_TRUE(m.info.bbox_max.isApprox(Eigen::Vector3d(1, 2, 3), 1e-9)) << m.info.bbox_max.transpose();
  EXPECT_NEAR(m.info.volume, 6, 1e-9);
  // The process-wide OCCT target unit is restored: a mm file still reads in mm afterwards.
  const CadModel mm = load_cad(write_step("box_mm2.step", cadtest::box(0, 0, 0, 1, 1, 1)), {}, silent_log());
  EXPECT_NEAR(mm.info.volume, 1, 1e-9);
}

TEST(CadLoad, IgesSolidAndIgesFacesOnly) {
  const TopoDS_Shape s = cadtest::cylinder(2, 5);
  const CadModel brep = load_cad(write_iges("cyl_brep.IGS", s, 1), {}, silent_log());
  EXPECT_EQ(brep.info.format, "iges");
  EXPECT_EQ(brep.info.units, "mm");
  EXPECT_EQ(brep.info.solids, 1);
  EXPECT_NEAR(brep.info.volume, M_PI * 4 * 5, 1e-6);
  const CadModel faces = load_cad(write_iges("cyl_faces.iges", s, 0), {}, silent_log());
  EXPECT_EQ(faces.info.solids, 1);
  EXPECT_TRUE(faces.info.sewn);
  EXPECT_EQ(faces.info.free_edges, 0);
  EXPECT_NEAR(faces.info.volume, M_PI * 4 * 5, 1e-6);
}

TEST(CadLoad, SewingTolerancesGrowTenfoldUpToTheBound) {
  CadOptions options;  // 1e-6, retries up to 1e-4 x diagonal
  const double d = 1000;
  const auto near = [](const std::vector<double>& got, const std::vector<double>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-9 * want[i]) << i;
  };
  near(cad_detail::sew_tolerances_to_try(options, d, 0), {1e-3, 1e-2, 1e-1});
  // The file's own uncertainty extends the bound when larger, up to 1e-3 x diagonal.
  near(cad_detail::sew_tolerances_to_try(options, d, 0.5), {1e-3, 1e-2, 1e-1, 0.5});
  near(cad_detail::sew_tolerances_to_try(options, d, 100), {1e-3, 1e-2, 1e-1, 1});
  options.sew_retries = false;
  near(cad_detail::sew_tolerances_to_try(options, d, 0.5), {1e-3});
}

TEST(CadLoad, BadInputsAreInputErrors) {
  std::string msg;
  EXPECT_EQ(load_error_code((temp_dir() / "missing.step").string(), &msg), ExitCode::input);
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
  EXPECT_EQ(load_error_code(write_text("empty.step", ""), &msg), ExitCode::input);
  EXPECT_NE(msg.find("empty"), std::string::npos) << msg;
  EXPECT_EQ(load_error_code(write_text("garbage.stp", "hello, this is not CAD\n"), &msg), ExitCode::input);
  EXPECT_EQ(load_error_code(write_text("garbage.igs", std::string(200, 'x')), &msg), ExitCode::input);
  EXPECT_EQ(load_error_code(write_text("model.txt", "ISO-10303-21;\n"), &msg), ExitCode::input);
  const std::string good = read_text(write_step("whole.step", cadtest::box(0, 0, 0, 1, 1, 1)));
  EXPECT_EQ(load_error_code(write_text("truncated.step", good.substr(0, good.size() / 2)), &msg), ExitCode::input);
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  // A STEP file named .igs.
  EXPECT_EQ(load_error_code(write_text("mislabelled.igs", good), &msg), ExitCode::input);
  const std::string iges = read_text(write_iges("whole.igs", cadtest::box(0, 0, 0, 1, 1, 1), 1));
  EXPECT_EQ(load_error_code(write_text("truncated.igs", iges.substr(0, iges.size() / 2)), &msg), ExitCode::input);
}

TEST(CadLoad, OpenSurfaceIsRejectedWithFreeEdges) {
  // A box without its top face, as loose faces in IGES.
  const TopoDS_Shape cut =
      BRepAlgoAPI_Cut(cadtest::box(0, 0, 0, 1, 1, 1), cadtest::box(0.25, 0.25, 0.5, 0.5, 0.5, 1)).Shape();
  // Still a solid (a pocket): loads.
  EXPECT_EQ(load_cad(write_iges("pocket.igs", cut, 0), {}, silent_log()).info.solids, 1);
  // Only the faces of one solid minus one face: open.
  TopoDS_Compound faces;
  BRep_Builder b;
  b.MakeCompound(faces);
  int n = 0;
  for (TopExp_Explorer ex(cadtest::box(0, 0, 0, 1, 1, 1), TopAbs_FACE); ex.More(); ex.Next())
    if (n++ > 0) b.Add(faces, ex.Current());
  std::string msg;
  EXPECT_EQ(load_error_code(write_iges("open_box.igs", faces, 0), &msg), ExitCode::input);
  EXPECT_NE(msg.find("no closed solid (4 free edges"), std::string::npos) << msg;
}

TEST(CadLoad, TwoTouchingSolidsAreFused) {
  const std::string path =
      write_step("two.step", cadtest::compound(cadtest::box(0, 0, 0, 1, 1, 1), cadtest::box(1, 0, 0, 1, 1, 1)));
  const CadModel m = load_cad(path, {}, silent_log());
  EXPECT_EQ(m.info.solids, 2);
  EXPECT_EQ(m.info.faces, 11);
  CadOptions no_fuse;
  no_fuse.fuse_solids = false;
  EXPECT_EQ(load_cad(path, no_fuse, silent_log()).info.faces, 12);
}

TEST(CadLoad, Samples) {
  int loaded = 0;
  for (const auto& entry : fs::directory_iterator(CURVEMESH_SAMPLES_DIR)) {
    if (entry.path().extension() != ".step") continue;
    const CadModel m = load_cad(entry.path().string(), {}, silent_log());
    EXPECT_GE(m.info.solids, 1) << entry.path();
    EXPECT_GT(m.info.volume, 0) << entry.path();
    EXPECT_EQ(m.info.units, "mm") << entry.path();
    ++loaded;
  }
  if (loaded == 0) GTEST_SKIP() << "no samples yet";
}

TEST(CadLoad, SampleFacts) {
  const std::string dir = CURVEMESH_SAMPLES_DIR;
  if (!fs::exists(dir + "/sphere_in_box.step")) GTEST_SKIP() << "no samples yet";
  const CadModel sib = load_cad(dir + "/sphere_in_box.step", {}, silent_log());
  EXPECT_EQ(sib.info.solids, 1);
  EXPECT_NEAR(sib.info.volume, 64000 - 4.0 / 3.0 * M_PI * std::pow(14.0, 3), 1e-6 * 64000);
  const CadModel torus = load_cad(dir + "/torus.step", {}, silent_log());
  EXPECT_NEAR(torus.info.volume, 2 * M_PI * M_PI * 20 * 36, 1e-6 * torus.info.volume);
  const CadModel two = load_cad(dir + "/two_boxes.step", {}, silent_log());
  EXPECT_EQ(two.info.solids, 2);
  int shared = 0;
  for (int f = 1; f <= two.info.faces; ++f) shared += face_solids(two, f).size() == 2;
  EXPECT_EQ(shared, 1);
  EXPECT_NEAR(two.info.volume, 30 * 20 * 20 + 20 * 20 * 20, 1e-6);
  const CadModel ch = load_cad(dir + "/cylinder_hole.step", {}, silent_log());
  EXPECT_EQ(ch.info.solids, 1);
  EXPECT_LT(ch.info.volume, M_PI * 400 * 50);
  EXPECT_GT(ch.info.volume, M_PI * 400 * 50 - M_PI * 16 * 40);
  const CadModel wing = load_cad(dir + "/wing_in_box.step", {}, silent_log());
  EXPECT_EQ(wing.info.solids, 1);
  EXPECT_LT(wing.info.volume, 90.0 * 50 * 50);
  const CadModel bracket = load_cad(dir + "/bracket.step", {}, silent_log());
  EXPECT_EQ(bracket.info.solids, 1);
  EXPECT_LT(bracket.info.volume, (60.0 * 6 * 2 - 36) * 40);
}

// ---- the real corpus (skipped when absent) ----

// Model units are kept: our bbox times the unit equals OCCT's own millimetre bbox.
TEST(CadLoadReal, UnitsMatchOcctMillimetres) {
  for (const char* name : {"box_sides_10solids.step", "tet.step", "box_cyl_hole.stp", "model1_trimmed_28f.igs"}) {
    if (!have_real(name)) GTEST_SKIP() << "no cad-real corpus";
    const CadModel m = load_cad(real(name), {}, silent_log());
    TopoDS_Shape occt_mm;
    if (m.info.format == "step") {
      STEPControl_Reader r;
      ASSERT_EQ(r.ReadFile(real(name).c_str()), IFSelect_RetDone);
      r.TransferRoots();
      occt_mm = r.OneShape();
    } else {
      IGESControl_Reader r;
      ASSERT_EQ(r.ReadFile(real(name).c_str()), IFSelect_RetDone);
      r.TransferRoots();
      occt_mm = r.OneShape();
    }
    Bnd_Box box;
    BRepBndLib::AddOptimal(occt_mm, box, Standard_False, Standard_False);
    double x0, y0, z0, x1, y1, z1;
    box.Get(x0, y0, z0, x1, y1, z1);
    const Eigen::Vector3d size_mm(x1 - x0, y1 - y0, z1 - z0);
    const Eigen::Vector3d ours = (m.info.bbox_max - m.info.bbox_min) * m.info.unit_in_meters * 1e3;
    EXPECT_LT((ours - size_mm).norm(), 1e-6 * size_mm.norm()) << name << " units " << m.info.units;
    std::cout << "[cad] " << name << ": units " << m.info.units << ", bbox " << (m.info.bbox_max - m.info.bbox_min).transpose()
              << "\n";
  }
}

TEST(CadLoadReal, FaceOnlyIgesSewsIntoOneSolid) {
  for (const char* name : {"cube_6bspline_faces.igs", "model1_trimmed_28f.igs"}) {
    if (!have_real(name)) GTEST_SKIP() << "no cad-real corpus";
    const CadModel m = load_cad(real(name), {}, silent_log());
    EXPECT_EQ(m.info.solids, 1) << name;
    EXPECT_TRUE(m.info.sewn) << name;
    EXPECT_EQ(m.info.free_edges, 0) << name;
  }
  const CadModel cube = load_cad(real("cube_6bspline_faces.igs"), {}, silent_log());
  EXPECT_NEAR(cube.info.volume, 500.0 * 500 * 500, 1e-6 * 1.25e8);  // a 500 mm cube
}

TEST(CadLoadReal, HammerClosesAtALargerSewingTolerance) {
  if (!have_real("hammer_45f.iges")) GTEST_SKIP() << "no cad-real corpus";
  CadOptions once;  // the default tolerance alone leaves it open
  once.sew_retries = false;
  std::string msg;
  try {
    load_cad(real("hammer_45f.iges"), once, silent_log());
  } catch (const Error& e) {
    msg = e.what();
    EXPECT_EQ(e.code(), ExitCode::input);
  }
  EXPECT_NE(msg.find("free edges"), std::string::npos) << msg;
  const CadModel m = load_cad(real("hammer_45f.iges"), {}, silent_log());
  EXPECT_EQ(m.info.solids, 1);
  EXPECT_GT(m.info.volume, 0);
  EXPECT_EQ(m.info.free_edges, 0);
  EXPECT_GT(m.info.sew_attempts, 1);
  EXPECT_GT(m.info.sew_tolerance, CadOptions{}.sew_tolerance_rel * m.info.bbox_diagonal);
  EXPECT_LE(m.info.sew_tolerance, CadOptions{}.max_sew_tolerance_rel * 1.01 * m.info.bbox_diagonal);
}

TEST(CadLoadReal, MultiSolidCountsAndFusedVolume) {
  const std::pair<const char*, int> files[] = {{"as1_assembly_18solids.stp", 18},
                                                {"box_sides_10solids.step", 10},
                                                {"cube_cylinder_2solids.step", 2}};
  for (const auto& [name, count] : files) {
    if (!have_real(name)) GTEST_SKIP() << "no cad-real corpus";
    CadOptions no_fuse;
    no_fuse.fuse_solids = false;
    const CadModel separate = load_cad(real(name), no_fuse, silent_log());
    const CadModel fused = load_cad(real(name), {}, silent_log());
    EXPECT_EQ(separate.info.solids, count) << name;
    EXPECT_EQ(fused.info.solids, count) << name;
    int interfaces = 0;
    for (int f = 1; f <= fused.info.faces; ++f) interfaces += face_solids(fused, f).size() == 2;
    std::cout << "[cad] " << name << ": " << fused.info.solids << " solids, " << interfaces
              << " interface faces, volume " << fused.info.volume << " (separate " << separate.info.volume << ")\n";
    if (std::string(name) == "box_sides_10solids.step") {
      // Its parts interfere (screws overlap plates): each overlap is counted once.
      EXPECT_LT(fused.info.volume, separate.info.volume);
      EXPECT_NEAR(fused.info.volume, separate.info.volume, 1e-3 * separate.info.volume);
    } else {
      EXPECT_NEAR(fused.info.volume, separate.info.volume, 1e-6 * separate.info.volume) << name;
    }
  }
}
