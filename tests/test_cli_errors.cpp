// Bad input and bad options: a clear one-line error, the documented exit code, and no output file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "io_test_support.h"

namespace curvemesh::testing {
namespace {

using io::testing::temp_dir;

struct FreshDirRun {
  CommandResult result;
  int files_left = 0;         // files other than the report (a mesh, a temporary)
  int report_exit_code = -1;  // error.exit_code of the report; -1: no report or no error in it
};

// Runs curvemesh with `arguments` and an output in a fresh directory.
FreshDirRun run_into_fresh_dir(const std::string& name, const std::string& arguments, const std::string& output_name) {
  const std::string dir = temp_dir("cli_" + name);
  FreshDirRun run;
  run.result = run_command(curvemesh_binary() + " " + arguments + " -o " + shell_quote(dir + "/" + output_name) +
                           " --report " + shell_quote(dir + "/report.json"));
  const std::string report = dir + "/report.json";
  run.files_left = count_files(dir) - (std::filesystem::exists(report) ? 1 : 0);
  if (std::filesystem::exists(report)) {
    const nlohmann::json json = nlohmann::json::parse(std::ifstream(report));
    if (json.contains("error")) run.report_exit_code = json["error"]["exit_code"].get<int>();
  }
  return run;
}

void expect_one_line_error(const CommandResult& result) {
  ASSERT_FALSE(result.output.empty());
  EXPECT_NE(result.output.find("curvemesh: error"), std::string::npos) << result.output;
  // The error is the last line; progress lines may precede it.
  const std::string last = result.output.substr(result.output.rfind("curvemesh: error"));
  EXPECT_EQ(last.find('\n'), last.size() - 1) << "error message is not one line: " << last;
}

std::string sample(const std::string& name) { return std::string(CURVEMESH_SAMPLES_DIR) + "/" + name; }

TEST(Cli, NoArgumentsIsUsageError) {
  const CommandResult r = run_command(curvemesh_binary());
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(Cli, VersionAndHelpExitZero) {
  EXPECT_EQ(run_command(curvemesh_binary() + " --version").exit_code, 0);
  const CommandResult help = run_command(curvemesh_binary() + " --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--size"), std::string::npos);
}

TEST(Cli, MissingInputExits3WithNoOutput) {
  const FreshDirRun run = run_into_fresh_dir("missing", "/nonexistent/part.step", "out.msh");
  EXPECT_EQ(run.result.exit_code, 3) << run.result.output;
  expect_one_line_error(run.result);
  EXPECT_EQ(run.files_left, 0);
  EXPECT_EQ(run.report_exit_code, 3) << "the report names the failure";
}

TEST(Cli, GarbageAndEmptyInputsExit3) {
  const std::string dir = temp_dir("cli_garbage_inputs");
  const std::string garbage = dir + "/garbage.step", empty = dir + "/empty.igs";
  std::ofstream(garbage) << "this is not a STEP file\n\x01\x02\x03";
  std::ofstream{empty};
  for (const std::string& input : {garbage, empty}) {
    const FreshDirRun run = run_into_fresh_dir("garbage", shell_quote(input), "out.msh");
    EXPECT_EQ(run.result.exit_code, 3) << input << ": " << run.result.output;
    expect_one_line_error(run.result);
    EXPECT_EQ(run.files_left, 0) << input;
    EXPECT_EQ(run.report_exit_code, 3) << input;
  }
}

TEST(Cli, UnknownOutputExtensionIsUsageError) {
  const FreshDirRun run = run_into_fresh_dir("ext", shell_quote(sample("bracket.step")), "out.xyz");
  EXPECT_EQ(run.result.exit_code, 2) << run.result.output;
  expect_one_line_error(run.result);
  EXPECT_EQ(run.files_left, 0);
}

TEST(Cli, UnwritableOutputExits3) {
  const CommandResult r =
      run_command(curvemesh_binary() + " " + shell_quote(sample("bracket.step")) + " -o /nonexistent-dir/out.msh");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  expect_one_line_error(r);
}

TEST(Cli, AbsurdSizesAreUsageErrors) {
  for (const std::string size : {"-1", "0.000000001", "1e9", "nan"}) {
    const FreshDirRun run = run_into_fresh_dir("size", shell_quote(sample("bracket.step")) + " --size " + size, "out.msh");
    EXPECT_EQ(run.result.exit_code, 2) << "size " << size << ": " << run.result.output;
    EXPECT_EQ(run.files_left, 0) << "size " << size;
  }
}

TEST(Cli, BadOrderIsUsageError) {
  const FreshDirRun run = run_into_fresh_dir("order", shell_quote(sample("bracket.step")) + " --order 5", "out.msh");
  EXPECT_EQ(run.result.exit_code, 2) << run.result.output;
}

// The corpus's invalid inputs (surface-only models): exit 3, a message naming free edges, no output.
TEST(Cli, SurfaceOnlyCorpusFilesExit3) {
  const std::string corpus = CURVEMESH_CAD_REAL_DIR;
  if (!std::filesystem::is_directory(corpus)) GTEST_SKIP() << "no corpus at " << corpus;
  int seen = 0;
  for (const auto& entry : std::filesystem::directory_iterator(corpus)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("bad_", 0) != 0) continue;
    if (name == "bad_t106_blade_surfaces.step") continue;  // closable by sewing (MANIFEST): test_cli_robust
    ++seen;
    const FreshDirRun run = run_into_fresh_dir("bad", shell_quote(entry.path().string()), "out.msh");
    EXPECT_EQ(run.result.exit_code, 3) << name << ": " << run.result.output;
    expect_one_line_error(run.result);
    EXPECT_NE(run.result.output.find("free edge"), std::string::npos) << name << ": " << run.result.output;
    EXPECT_EQ(run.files_left, 0) << name;
    EXPECT_EQ(run.report_exit_code, 3) << name;
    std::printf("%s: exit %d, %s", name.c_str(), run.result.exit_code,
                run.result.output.substr(run.result.output.rfind("curvemesh: error")).c_str());
  }
  EXPECT_GE(seen, 2);
}

}  // namespace
}  // namespace curvemesh::testing
