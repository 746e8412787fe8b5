// Robustness of the CLI on geometry that is damaged or hard: sewing at larger tolerances, the scale
// check, and --time-limit. Each failure: the documented exit code, one error line, the report's
// error, and no mesh file.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "cli_support.h"
#include "io_test_support.h"

namespace curvemesh::testing {
namespace {

using io::testing::temp_dir;

std::string sample(const std::string& name) { return std::string(CURVEMESH_SAMPLES_DIR) + "/" + name; }
std::string real(const std::string& name) { return std::string(CURVEMESH_CAD_REAL_DIR) + "/" + name; }

struct CliRun {
  CommandResult result;
  nlohmann::json report;
  bool mesh_written = false;
  double seconds = 0;
};

CliRun run_cli(const std::string& name, const std::string& input, const std::string& options) {
  const std::string dir = temp_dir("robust_" + name);
  CliRun run;
  const auto start = std::chrono::steady_clock::now();
  run.result = run_command(curvemesh_binary() + " " + shell_quote(input) + " " + options + " -q -o " +
                           shell_quote(dir + "/out.msh") + " --report " + shell_quote(dir + "/report.json"));
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.mesh_written = std::filesystem::exists(dir + "/out.msh");
  if (std::filesystem::exists(dir + "/report.json")) run.report = nlohmann::json::parse(std::ifstream(dir + "/report.json"));
  return run;
}

void expect_clean_failure(const CliRun& run, int code, const std::string& text) {
  EXPECT_EQ(run.result.exit_code, code) << run.result.output;
  EXPECT_NE(run.result.output.find("curvemesh: error"), std::string::npos) << run.result.output;
  EXPECT_NE(run.result.output.find(text), std::string::npos) << run.result.output;
  EXPECT_FALSE(run.mesh_written);
  ASSERT_TRUE(run.report.contains("error")) << run.report.dump();
  EXPECT_EQ(run.report["error"]["exit_code"].get<int>(), code);
}

// `input` with the coordinates of every `every`-th CARTESIAN_POINT multiplied by `factor`.
std::string scaled_copy(const std::string& input, int every, double factor, const std::string& name) {
  std::ifstream in(input);
  std::ostringstream out;
  const std::regex number(R"(-?\d+\.\d*(?:[eE][-+]?\d+)?)");
  int points = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.find("CARTESIAN_POINT") != std::string::npos && points++ % every == 0) {
      std::string scaled;
      auto last = line.cbegin();
      for (std::sregex_iterator it(line.begin(), line.end(), number), end; it != end; ++it) {
        scaled.append(last, line.cbegin() + it->position());
        std::ostringstream value;
        value.precision(17);
        value << std::stod(it->str()) * factor;
        scaled += value.str().find_first_of(".e") == std::string::npos ? value.str() + "." : value.str();
        last = line.cbegin() + it->position() + it->length();
      }
      line = scaled.append(last, line.cend());
    }
    out << line << "\n";
  }
  const std::string path = temp_dir("scaled_" + name) + "/" + name + ".step";
  std::ofstream(path) << out.str();
  return path;
}

TEST(CliRobust, CoordinatesScaledBy1e12Exit3WithTheFigures) {
  // The issue's case: box_cyl_hole with some points scaled by 1e12 ran > 3 min in the surface stage.
  const std::string input = std::filesystem::exists(real("box_cyl_hole.stp")) ? real("box_cyl_hole.stp")
                                                                               : sample("cylinder_hole.step");
  const CliRun run = run_cli("scaled", scaled_copy(input, 3, 1e12, "scaled"), "");
  expect_clean_failure(run, 3, "absurd scale");
  EXPECT_NE(run.result.output.find("shortest edge"), std::string::npos) << run.result.output;
  EXPECT_LT(run.seconds, 30);
}

TEST(CliRobust, TimeLimitEndsTheRunWithTheStage) {
  const CliRun run = run_cli("time", sample("torus.step"), "--time-limit 0.001");
  expect_clean_failure(run, 4, "time limit of 0.001 s reached in the cad stage");
}

TEST(CliRobust, TimeLimitInALaterStageNamesIt) {
  // Enough time for the CAD, surface and volume of a coarse torus, not for curving a fine one:
  // whatever stage the limit falls in, the run ends near it with that stage's code.
  const CliRun run = run_cli("time_late", sample("torus.step"), "--relative-size 0.008 --time-limit 1.5");
  ASSERT_NE(run.result.exit_code, 0) << "the fine torus meshed within 1.5 s: choose a finer size";
  const std::string stage = run.report["error"]["stage"].get<std::string>();
  expect_clean_failure(run, stage == "curving" || stage == "quality" ? 5 : 4, "time limit of 1.5 s reached in the " + stage);
  EXPECT_LT(run.seconds, 1.5 + 3);
}

TEST(CliRobust, SewingTriesLargerTolerancesAndReportsTheOne) {
  if (!std::filesystem::exists(real("bad_t106_blade_surfaces.step"))) GTEST_SKIP() << "no cad-real corpus";
  const CliRun run = run_cli("t106", real("bad_t106_blade_surfaces.step"), "--order 1 --relative-size 0.2");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.output;
  EXPECT_TRUE(run.mesh_written);
  const auto& cad = run.report["cad"];
  EXPECT_TRUE(cad["sewn"].get<bool>());
  EXPECT_GE(cad["sew_attempts"].get<int>(), 2);
  EXPECT_GT(cad["sew_tolerance_rel"].get<double>(), 1e-6);
  EXPECT_LE(cad["sew_tolerance_rel"].get<double>(), 1e-4 * (1 + 1e-6));
  // A given tolerance is the only one tried.
  expect_clean_failure(run_cli("t106_forced", real("bad_t106_blade_surfaces.step"), "--order 1 --sew-tolerance 1e-6"),
                       3, "free edges");
}

}  // namespace
}  // namespace curvemesh::testing
