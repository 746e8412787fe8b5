// freecad/CurvedMesh.FCMacro run headless with freecadcmd on documents made by FreeCAD itself,
// with the curvemesh binary of this build (CURVEMESH_BIN). Skips when freecadcmd is missing
// (scripts/install-deps.sh --test installs freecad-python3; the CalculiX route is test_freecad_fem.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "freecad_test_support.h"

namespace {

using namespace curvemesh::testing;

const std::string kMacro = std::string(CURVEMESH_SOURCE_DIR) + "/freecad/CurvedMesh.FCMacro";

// Documents: "plate" = a 20 x 10 x 10 mm block with a through hole of radius 3 and an empty FEM
// analysis; "two" = a box and a cylinder; "empty" = no object.
constexpr const char* kMakeDocument = R"PY(
import FreeCAD as App, Part, ObjectsFem
doc = App.newDocument(KIND)
if KIND == "plate":
    plate = doc.addObject("Part::Feature", "Plate")
    plate.Shape = Part.makeBox(20, 10, 10).cut(Part.makeCylinder(3, 10, App.Vector(10, 5, 0)))
    ObjectsFem.makeAnalysis(doc, "Analysis")
elif KIND == "two":
    doc.addObject("Part::Box", "Box")
    cylinder = doc.addObject("Part::Cylinder", "Cyl")
    cylinder.Placement.Base = App.Vector(20, 0, 0)
doc.recompute()
doc.saveAs(PATH)
)PY";

// Prints what the tests check about <solid>_CurvedMesh in a saved document.
constexpr const char* kInspect = R"PY(
import FreeCAD as App, Part
doc = App.openDocument(PATH)
solid = doc.getObject(SOLID)
obj = doc.getObject(SOLID + "_CurvedMesh")
print("#CM# EXISTS %d" % (obj is not None))
print("#CM# MESH_OBJECTS %d" % len([o for o in doc.Objects if o.TypeId == "Fem::FemMeshObject"]))
if obj is not None:
    m = obj.FemMesh
    print("#CM# TYPE %s" % obj.TypeId)
    print("#CM# PART %s" % (obj.Part.Name if getattr(obj, "Part", None) else "-"))
    analyses = [o for o in doc.Objects if o.TypeId == "Fem::FemAnalysis"]
    print("#CM# IN_ANALYSIS %d" % sum(obj in a.Group for a in analyses))
    counts, inverted, linear = {}, 0, 0.0
    for v in m.Volumes:
        nodes = m.getElementNodes(v)
        counts[len(nodes)] = counts.get(len(nodes), 0) + 1
        p = [m.getNodeById(n) for n in nodes[:4]]
        # SMESH corner order: a valid tet has a negative triple product (see test_io_readers.cpp).
        six_v = -(p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0])
        inverted += six_v <= 0
        linear += six_v / 6
    print("#CM# VOLUMES %d" % m.VolumeCount)
    for n, c in sorted(counts.items()):
        print("#CM# NODES_PER_VOLUME %d %d" % (n, c))
    print("#CM# INVERTED %d" % inverted)
    print("#CM# VOLUME %.17g %.17g %.17g" % (m.Volume.Value, linear, solid.Shape.Volume))
    print("#CM# SHAPE_FACES %d" % len(solid.Shape.Faces))
    print("#CM# FEMMESH_GROUPS %d" % m.GroupCount)
    for name, ranges in sorted(obj.ElementGroups.items()):  # "a-b c ..." element id ranges
        ids = [i for r in ranges.split() for i in range(int(r.split("-")[0]), int(r.split("-")[-1]) + 1)]
        types = set(m.getElementType(i) for i in ids)
        worst = -1.0
        if name.startswith("face_"):
            face = solid.Shape.Faces[int(name[5:]) - 1]
            nodes = set()
            for e in ids:
                nodes.update(m.getElementNodes(e))
            worst = max(face.distToShape(Part.Vertex(m.getNodeById(n)))[0] for n in nodes)
        print("#CM# GROUP %s %s %d %.17g" % (name, "/".join(sorted(types)), len(ids), worst))
)PY";

// GUI run under Xvfb: two solids, the cylinder selected, the options dialog accepted by a timer
// with size 1.5. Results go to RESULT (the GUI's stdout is not ours to parse).
constexpr const char* kGuiCheck = R"PY(
import FreeCAD as App, FreeCADGui as Gui, os
from PySide2 import QtCore, QtWidgets
out = open(RESULT, "w")
def log(text):
    out.write("#CM# " + text + "\n")
    out.flush()
doc = App.newDocument("G")
doc.addObject("Part::Box", "Box")
cylinder = doc.addObject("Part::Cylinder", "Cyl")
cylinder.Placement.Base = App.Vector(20, 0, 0)
doc.recompute()
Gui.Selection.clearSelection()
Gui.Selection.addSelection(cylinder)
def accept_dialog():
    dialog = QtWidgets.QApplication.activeModalWidget()
    if dialog is None or not hasattr(dialog, "accept"):
        QtCore.QTimer.singleShot(200, accept_dialog)
        return
    log("DIALOG " + dialog.windowTitle().replace(" ", "_"))
    dialog.findChildren(QtWidgets.QDoubleSpinBox)[0].setValue(1.5)
    dialog.accept()
    QtCore.QTimer.singleShot(500, close_message_box)
def close_message_box():  # an error box would block the run
    box = QtWidgets.QApplication.activeModalWidget()
    if isinstance(box, QtWidgets.QMessageBox):
        log("MESSAGE_BOX " + box.text().replace(" ", "_"))
        box.accept()
    QtCore.QTimer.singleShot(500, close_message_box)
QtCore.QTimer.singleShot(300, accept_dialog)
try:
    exec(open(MACRO).read(), {"__file__": MACRO, "__name__": "__main__"})
    for name in ("Box", "Cyl"):
        o = doc.getObject(name + "_CurvedMesh")
        if o is None:
            log("MESH %s 0 0 -" % name)
        else:
            m = o.FemMesh
            tens = sum(len(m.getElementNodes(v)) == 10 for v in m.Volumes)
            log("MESH %s %d %d %s" % (name, m.VolumeCount, tens, o.Part.Name))
except BaseException as error:
    log("EXCEPTION " + repr(error).replace(" ", "_"))
log("DONE")
out.close()
QtCore.QTimer.singleShot(100, lambda: os._exit(0))
)PY";

/// "CM KEY values..." lines as KEY -> list of value strings (later keys with the same name
/// are appended to `multi`).
struct Tagged {
  std::map<std::string, std::vector<std::string>> one;
  std::vector<std::vector<std::string>> groups;
};
Tagged parse(const std::string& output) {
  Tagged t;
  for (const auto& line : tagged_lines(output, "#CM# ")) {
    const auto [key, values] = split_fields(line);
    if (key == "GROUP")
      t.groups.push_back(values);
    else if (key == "NODES_PER_VOLUME")
      t.one[key + "_" + values.at(0)] = {values.at(1)};
    else
      t.one[key] = values;
  }
  return t;
}
int as_int(const Tagged& t, const std::string& key, int i = 0) {
  const auto it = t.one.find(key);
  return it == t.one.end() || static_cast<int>(it->second.size()) <= i ? -1 : std::stoi(it->second[i]);
}
double as_double(const Tagged& t, const std::string& key, int i) { return std::stod(t.one.at(key).at(i)); }

class FreecadMacro : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_program("freecadcmd")) GTEST_SKIP() << "freecadcmd not installed (apt-get install freecad-python3)";
    ASSERT_TRUE(std::filesystem::exists(curvemesh_binary())) << curvemesh_binary();
    dir_ = fresh_temp_dir(std::string("macro_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) std::filesystem::remove_all(dir_);
  }

  std::string document(const std::string& kind) {
    const std::string path = dir_ + "/" + kind + ".FCStd";
    const auto made = run_freecad(dir_, "KIND = '" + kind + "'\nPATH = '" + path + "'\n" + kMakeDocument);
    EXPECT_EQ(made.exit_code, 0) << made.output;
    return path;
  }

  /// freecadcmd DOC CurvedMesh.FCMacro -- ARGS, with `env` (VAR=value ...) added.
  CommandResult run_macro(const std::string& doc, const std::string& args, const std::string& env = "") {
    return run_command("cd " + shell_quote(dir_) + " && " + freecad_env(dir_) +
                       "CURVEMESH_BIN=" + shell_quote(curvemesh_binary()) + " " + env + " freecadcmd " +
                       shell_quote(doc) + " " + shell_quote(kMacro) + " -- " + args);
  }

  Tagged inspect(const std::string& doc, const std::string& solid) {
    const auto run = run_freecad(dir_, "PATH = '" + doc + "'\nSOLID = '" + solid + "'\n" + kInspect);
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return parse(run.output);
  }

  std::string dir_;
};

TEST_F(FreecadMacro, MeshesTheOnlySolidIntoCertifiedQuadraticTets) {
  const std::string doc = document("plate");
  const auto run = run_macro(doc, "--size 2.5");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const Tagged t = inspect(doc, "Plate");
  ASSERT_EQ(as_int(t, "EXISTS"), 1) << run.output;
  EXPECT_EQ(t.one.at("TYPE").at(0), "Fem::FemMeshObject");
  EXPECT_EQ(t.one.at("PART").at(0), "Plate");
  EXPECT_EQ(as_int(t, "IN_ANALYSIS"), 1);
  const int volumes = as_int(t, "VOLUMES");
  EXPECT_GT(volumes, 0);
  EXPECT_EQ(as_int(t, "NODES_PER_VOLUME_10"), volumes) << "all volumes are 10-node tets";
  EXPECT_EQ(as_int(t, "INVERTED"), 0);
  // The curved mesh holds the CAD volume better than its straight-sided tets.
  const double fem = as_double(t, "VOLUME", 0), linear = as_double(t, "VOLUME", 1), cad = as_double(t, "VOLUME", 2);
  EXPECT_LT(std::abs(fem - cad), std::abs(linear - cad)) << fem << " " << linear << " " << cad;
  EXPECT_LT(std::abs(fem - cad), 0.01 * cad);
  // One group per CAD face, and group face_<k> lies on FreeCAD's Face<k>, mid nodes included. The
  // groups are on the mesh object, not in the FemMesh (FreeCAD's writer would take them for its own).
  EXPECT_EQ(as_int(t, "FEMMESH_GROUPS"), 0);
  const int shape_faces = as_int(t, "SHAPE_FACES");
  int face_groups = 0, solid_groups = 0;
  for (const auto& g : t.groups) {
    if (g.at(0).rfind("face_", 0) == 0) {
      ++face_groups;
      EXPECT_EQ(g.at(1), "Face");
      EXPECT_GT(std::stoi(g.at(2)), 0);
      EXPECT_LT(std::stod(g.at(3)), 1e-6 * 25) << g.at(0) << " is not on its FreeCAD face";
    } else if (g.at(0).rfind("solid_", 0) == 0) {
      ++solid_groups;
      EXPECT_EQ(g.at(1), "Volume");
      EXPECT_EQ(std::stoi(g.at(2)), volumes);
    }
  }
  EXPECT_EQ(face_groups, shape_faces);
  EXPECT_EQ(solid_groups, 1);
}

// FreeCAD exports STEP in inches when its preference says so; the mesh must still be in mm, the
// size given in mm: the FEM mesh holds the solid's volume in mm^3 (in inches it would be 25.4^3
// times smaller), with about as many tets as from a mm export.
TEST_F(FreecadMacro, MeshIsInMillimetresWhateverTheStepExportUnit) {
  const std::string doc = document("plate");
  const auto mm_run = run_macro(doc, "--size 2.5");
  ASSERT_EQ(mm_run.exit_code, 0) << mm_run.output;
  const int mm_volumes = as_int(inspect(doc, "Plate"), "VOLUMES");
  // Part reads its STEP preferences when it loads: set them in a run of their own.
  const auto set = run_freecad(dir_, "import FreeCAD as App\n"
                                     "App.ParamGet('User parameter:BaseApp/Preferences/Mod/Part/STEP').SetInt('Unit', 2)\n");
  ASSERT_EQ(set.exit_code, 0) << set.output;
  const auto inch_run = run_macro(doc, "--size 2.5 --keep-files");
  ASSERT_EQ(inch_run.exit_code, 0) << inch_run.output;
  const auto kept = inch_run.output.find("files kept in ");
  ASSERT_NE(kept, std::string::npos) << inch_run.output;
  const std::string folder = inch_run.output.substr(kept + 14, inch_run.output.find('\n', kept) - kept - 14);
  std::ifstream report(folder + "/report.json");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"units\": \"in\""), std::string::npos) << "the STEP export was not in inches: " << text;
  EXPECT_NE(text.find("\"scale_from_file\": 25.4"), std::string::npos) << text;
  std::filesystem::remove_all(folder);
  const Tagged t = inspect(doc, "Plate");
  const double fem = as_double(t, "VOLUME", 0), cad = as_double(t, "VOLUME", 2);
  EXPECT_LT(std::abs(fem - cad), 0.01 * cad) << fem << " mm^3 for a solid of " << cad;
  EXPECT_NEAR(as_int(t, "VOLUMES"), mm_volumes, 0.2 * mm_volumes);
}

TEST_F(FreecadMacro, NoSolidFailsClearly) {
  const auto run = run_macro(document("empty"), "");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("CurvedMesh: document 'empty' has no solid to mesh"), std::string::npos) << run.output;
}

TEST_F(FreecadMacro, TwoSolidsNeedAName) {
  const std::string doc = document("two");
  const auto run = run_macro(doc, "");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("has 2 solids (Box, Cyl): name one with --object NAME"), std::string::npos)
      << run.output;
  EXPECT_EQ(as_int(inspect(doc, "Box"), "EXISTS"), 0);

  // Named by argument: only the cylinder gets a mesh.
  const auto named = run_macro(doc, "--object Cyl --size 1.5");
  ASSERT_EQ(named.exit_code, 0) << named.output;
  const Tagged cyl = inspect(doc, "Cyl");
  ASSERT_EQ(as_int(cyl, "EXISTS"), 1);
  EXPECT_EQ(as_int(cyl, "NODES_PER_VOLUME_10"), as_int(cyl, "VOLUMES"));
  EXPECT_EQ(as_int(cyl, "INVERTED"), 0);
  EXPECT_EQ(as_int(inspect(doc, "Box"), "EXISTS"), 0);

  // Named by environment, linear order.
  const auto linear = run_macro(doc, "--order 1", "CURVEMESH_OBJECT=Box CURVEMESH_SIZE=2");
  ASSERT_EQ(linear.exit_code, 0) << linear.output;
  const Tagged box = inspect(doc, "Box");
  ASSERT_EQ(as_int(box, "EXISTS"), 1);
  EXPECT_GT(as_int(box, "VOLUMES"), 0);
  EXPECT_EQ(as_int(box, "NODES_PER_VOLUME_4"), as_int(box, "VOLUMES"));
  EXPECT_EQ(as_int(box, "INVERTED"), 0);
  EXPECT_EQ(as_int(box, "MESH_OBJECTS"), 2);

  // Running again updates the same object.
  const auto again = run_macro(doc, "--object Box --order 2 --size 2");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  const Tagged box2 = inspect(doc, "Box");
  EXPECT_EQ(as_int(box2, "MESH_OBJECTS"), 2);
  EXPECT_EQ(as_int(box2, "NODES_PER_VOLUME_10"), as_int(box2, "VOLUMES"));
}

TEST_F(FreecadMacro, MesherErrorIsReportedWithCurvemeshsMessage) {
  const std::string doc = document("plate");
  const auto run = run_macro(doc, "--size 1e-9");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("CurvedMesh: curvemesh failed (exit 2): curvemesh: error"), std::string::npos)
      << run.output;
  EXPECT_EQ(as_int(inspect(doc, "Plate"), "EXISTS"), 0) << "a failed run must not add a mesh";
}

TEST_F(FreecadMacro, UsageErrorsExitOne) {
  const std::string doc = document("plate");
  auto run = run_macro(doc, "--order 3");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("order must be 1 or 2"), std::string::npos) << run.output;
  run = run_macro(doc, "--bogus");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("unknown option '--bogus'"), std::string::npos) << run.output;
  run = run_macro(doc, "--object Nothing");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("no object named 'Nothing'"), std::string::npos) << run.output;
  run = run_macro(doc, "", "CURVEMESH_BIN=" + shell_quote(dir_ + "/missing"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("(from CURVEMESH_BIN) is not an executable file"), std::string::npos) << run.output;
}

TEST_F(FreecadMacro, GuiUsesTheSelectionAndTheDialog) {
  if (!have_program("xvfb-run") || !have_program("freecad")) GTEST_SKIP() << "xvfb-run or freecad missing";
  const std::string script = dir_ + "/gui_check.FCMacro", result = dir_ + "/gui_result.txt";
  std::ofstream(script) << "RESULT = '" << result << "'\nMACRO = '" << kMacro << "'\n" << kGuiCheck;
  const auto run = run_command("cd " + shell_quote(dir_) + " && " + freecad_env(dir_) +
                               "QTWEBENGINE_DISABLE_SANDBOX=1 CURVEMESH_BIN=" + shell_quote(curvemesh_binary()) +
                               " timeout 90 xvfb-run -a freecad " + shell_quote(script));
  std::ifstream in(result);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Tagged t = parse(text);
  ASSERT_TRUE(t.one.count("DONE")) << text << run.output;
  EXPECT_FALSE(t.one.count("EXCEPTION")) << text;
  EXPECT_FALSE(t.one.count("MESSAGE_BOX")) << text << run.output;
  EXPECT_EQ(t.one.at("DIALOG").at(0), "Curved_mesh_of_Cyl");
  std::map<std::string, std::vector<std::string>> mesh;
  for (const auto& line : tagged_lines(text, "#CM# MESH ")) {
    auto fields = split_fields(line);
    mesh[fields.key] = std::move(fields.values);
  }
  ASSERT_EQ(mesh["Cyl"].size(), 3u) << text;
  EXPECT_GT(std::stoi(mesh["Cyl"][0]), 0);
  EXPECT_EQ(mesh["Cyl"][1], mesh["Cyl"][0]) << "all tets have 10 nodes";
  EXPECT_EQ(mesh["Cyl"][2], "Cyl");
  EXPECT_EQ(mesh["Box"].at(0), "0") << "only the selected solid is meshed";
}

}  // namespace
