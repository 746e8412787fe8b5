// Determinism across thread counts on real CAD: the CLI writes byte-identical .msh files for
// --threads 1 and --threads 2 (surface, volume, curving and quality stages all included), on five
// corpus files of different kinds, at a coarse size. Skips when the corpus is absent.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_support.h"
#include "io_test_support.h"

namespace curvemesh::testing {
namespace {

class CliThreads : public ::testing::TestWithParam<const char*> {};

// A multi-solid assembly, an IGES with trimmed faces, two solids sharing a thin interface, a
// part whose curving takes two iterations with stiffening (~100k CG unknowns), and one whose
// targets are slid along the CAD (about 5 s each at this size).
INSTANTIATE_TEST_SUITE_P(Corpus, CliThreads,
                         ::testing::Values("dm1_assembly_bspline.stp", "model1_trimmed_28f.igs",
                                           "thin_plate_interface.step", "crankshaft_fillets.stp",
                                           "t20_bspline_part.step"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST_P(CliThreads, SameMeshBytesForOneAndTwoThreads) {
  const std::string input = std::string(CURVEMESH_CAD_REAL_DIR) + "/" + GetParam();
  if (!std::filesystem::exists(input)) GTEST_SKIP() << "corpus file not found: " << input;
  const std::string dir = io::testing::temp_dir(std::string("cli_threads_") + GetParam());
  std::string mesh[2];
  for (int threads : {1, 2}) {
    mesh[threads - 1] = dir + "/t" + std::to_string(threads) + ".msh";
    const CommandResult r = run_command(curvemesh_binary() + " " + shell_quote(input) + " -o " +
                                        shell_quote(mesh[threads - 1]) + " -q --relative-size 0.15 --threads " +
                                        std::to_string(threads));
    ASSERT_EQ(r.exit_code, 0) << "--threads " << threads << ": " << r.output;
  }
  const std::string one = read_text(mesh[0]), two = read_text(mesh[1]);
  ASSERT_GT(one.size(), 1000u);
  EXPECT_TRUE(one == two) << GetParam() << ": .msh differs between --threads 1 and --threads 2";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace curvemesh::testing
