// Regression over the project's samples (cad-samples/) and the shared real-world corpus
// (../shared/cad-real, skipped when absent): every file is meshed at its default size, curved,
// certified and checked against the CAD; bad_* files must fail cleanly with exit code 3.
//
// Each file's verdict is compared with the one recorded in tests/regression_expected.tsv: a
// regression fails when a verdict gets worse. Each run also writes its row to
// build/regression/<file>.tsv and rebuilds the table build/regression.md from all rows present.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/pipeline/pipeline.h"
#include "curvemesh/quality/curved_volume.h"
#include "curvemesh/volume/volume.h"
#include "regression_support.h"

namespace curvemesh::testing {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> corpus_files() {
  std::vector<std::string> files;
  for (const std::string dir : {std::string(CURVEMESH_SAMPLES_DIR), std::string(CURVEMESH_CAD_REAL_DIR)}) {
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string ext = lower_extension(entry.path().string());
      if (ext == ".step" || ext == ".stp" || ext == ".iges" || ext == ".igs") files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return fs::path(a).filename() < fs::path(b).filename();
  });
  return files;
}

class Corpus : public ::testing::TestWithParam<std::string> {};

TEST_P(Corpus, MeshesCurvesAndCertifiesOrFailsCleanly) {
  const std::string path = GetParam();
  const std::string name = fs::path(path).filename().string();
  const bool bad_input = name.rfind("bad_", 0) == 0;

  RegressionRow row;
  row.file = name;
  const ExpectedOutcome expected = expected_outcome(name);
  PipelineOptions options;
  options.input = path;
  apply_options(expected, options);
  Stopwatch watch;
  try {
    const PipelineResult result = run_pipeline_unchecked(options, silent_log());
    row = regression_row(name, result);
    const CadInfo& info = result.cad.info;
    ASSERT_TRUE(result.curving && result.quality && result.fidelity);
    // The linear mesh fills the CAD volume up to the chordal error of the surface (8 segments per
    // circle lose up to 1 - sin(pi/4) * 8 / (2 pi) = 10% of a round section); the curved mesh is closer.
    const double linear_error = std::abs(mesh_volume_sum(result.volume.vertices, result.volume.tets) / info.volume - 1);
    EXPECT_LT(linear_error, 0.11) << name;
    if (row.verdict == "certified") {
      const auto& curved = result.curving->mesh;
      const double curved_error = std::abs(mesh_curved_volume(curved.nodes, curved.tets) / info.volume - 1);
      EXPECT_LT(curved_error, 0.01) << name << ": curved volume off the CAD volume";
      EXPECT_LE(curved_error, linear_error + 1e-9) << name;
    }
    const FidelityReport& fidelity = *result.fidelity;
    std::printf("%s: max deviation curved %.3e / straight %.3e x diagonal = %.3f; worst triangle ratio %.3f\n",
                name.c_str(), fidelity.max_curved_deviation_rel, fidelity.max_straight_deviation_rel,
                fidelity.max_curved_deviation_rel / std::max(fidelity.max_straight_deviation_rel, 1e-300),
                fidelity.max_triangle_deviation_ratio);
    if (row.verdict == "certified") {
      EXPECT_LT(result.fidelity->max_node_distance_rel, kOnCad) << name;
      // Curving brings the boundary at least 4x closer to the CAD than the straight faces (flat
      // models: both deviations are round-off), unless the file's row records a larger share.
      EXPECT_LE(result.fidelity->max_curved_deviation_rel,
                expected.deviation_share * result.fidelity->max_straight_deviation_rel + 1e-12)
          << name << ": curving did not bring the boundary " << 1 / expected.deviation_share << "x closer to the CAD";
    }
  } catch (const Error& e) {
    row.verdict = "error:" + std::to_string(static_cast<int>(e.code()));
    row.message = e.what();
  }
  row.seconds = watch.seconds();
  write_regression_row(row);

  std::printf("%s: %s (%s) tets %ld, iterations %d, min S_J %.3f, invalid %ld, undecided %ld, gap %.2e, %.1f s\n",
              name.c_str(), row.verdict.c_str(), row.message.c_str(), row.tets, row.iterations, row.min_sj,
              row.invalid, row.undecided, row.gap_rel, row.seconds);
  if (bad_input && expected.verdict == "error:3") {
    EXPECT_EQ(row.verdict, "error:3") << name << ": " << row.message;
    EXPECT_NE(row.message.find("free edge"), std::string::npos) << row.message;
  }
  if (row.verdict == "certified" || row.verdict == "held_back")
    EXPECT_GE(row.min_sj, kMinSjKept * expected.min_sj)
        << name << ": min S_J " << row.min_sj << " dropped more than 10% below the recorded " << expected.min_sj;
  EXPECT_TRUE(verdict_meets(row.verdict, expected.verdict))
      << name << ": verdict " << row.verdict << " is worse than the recorded " << expected.verdict << " ("
      << row.message << ")";
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = fs::path(info.param).filename().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Files, Corpus, ::testing::ValuesIn(corpus_files()), test_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(Corpus);

// A file that used to be certified in any way regresses when it fails with any error, and a file
// that must be rejected regresses when it is meshed.
TEST(RegressionVerdict, AnyErrorIsWorseThanAnyCertifiedVerdict) {
  const std::vector<std::string> certified = {"certified", "held_back", "partial", "off_cad"};
  for (const std::string& c : certified) {
    for (const char* error : {"error:2", "error:3", "error:4", "error:5", "crash"})
      EXPECT_FALSE(verdict_meets(error, c)) << error << " vs " << c;
    EXPECT_FALSE(verdict_meets("invalid", c)) << c;
    EXPECT_FALSE(verdict_meets(c, "error:3")) << c;
    EXPECT_TRUE(verdict_meets(c, "off_cad")) << c;
    EXPECT_TRUE(verdict_meets("certified", c)) << c;
  }
  EXPECT_TRUE(verdict_meets("error:3", "error:3"));
  EXPECT_FALSE(verdict_meets("error:5", "error:3"));
  EXPECT_FALSE(verdict_meets("partial", "held_back"));
}

}  // namespace
}  // namespace curvemesh::testing
