// Every file of the real CAD corpus (skipped when the folder is absent): bad_* files are rejected
// with ExitCode::input, the others load into >= 1 solid of positive volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/error.h"

using namespace curvemesh;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> corpus_files() {
  std::vector<std::string> out;
  const fs::path dir(CURVEMESH_CAD_REAL_DIR);
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".step" || ext == ".stp" || ext == ".iges" || ext == ".igs")
      out.push_back(entry.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) out.push_back("");  // keeps the suite instantiated
  return out;
}

// Files that close only at a looser sewing tolerance (MANIFEST.md: hammer closes at 1e-4 x diag).
double sew_tolerance_for(const std::string& name) { return name == "hammer_45f.iges" ? 1e-4 : 1e-6; }

class CadReal : public ::testing::TestWithParam<std::string> {};

TEST_P(CadReal, Loads) {
  const std::string name = GetParam();
  if (name.empty() || !fs::is_directory(CURVEMESH_CAD_REAL_DIR)) GTEST_SKIP() << "no cad-real corpus";
  const std::string path = std::string(CURVEMESH_CAD_REAL_DIR) + "/" + name;
  CadOptions options;
  options.sew_tolerance_rel = sew_tolerance_for(name);
  Stopwatch clock;
  if (name.rfind("bad_", 0) == 0) {
    try {
      load_cad(path, options, silent_log());
      FAIL() << name << " should be rejected";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::input);
      EXPECT_NE(std::string(e.what()).find("free edges"), std::string::npos) << e.what();
      std::cout << "[cad-real] " << name << ": rejected (" << clock.seconds() << " s): " << e.what() << "\n";
    }
    return;
  }
  const CadModel m = load_cad(path, options, silent_log());
  EXPECT_GE(m.info.solids, 1);
  EXPECT_GT(m.info.volume, 0);
  EXPECT_EQ(m.info.free_edges, 0);
  EXPECT_GT(m.info.min_edge_length, 0);
  std::cout << "[cad-real] " << name << ": " << m.info.solids << " solids, " << m.info.faces << " faces, units "
            << m.info.units << (m.info.sewn ? ", sewn" : "") << ", volume " << m.info.volume << ", "
            << clock.seconds() << " s\n";
}

INSTANTIATE_TEST_SUITE_P(Corpus, CadReal, ::testing::ValuesIn(corpus_files()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string s = info.param.empty() ? "none" : info.param;
                           for (char& c : s)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

}  // namespace
