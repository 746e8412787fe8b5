// Atomic output: a failed write leaves no file, no temporary, and never clobbers the target.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/io/atomic_file.h"
#include "io_test_support.h"

namespace fs = std::filesystem;
using namespace curvemesh;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

size_t entries(const std::string& dir) {
  return static_cast<size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

void expect_io_error(const std::string& path) {
  try {
    io::write_file_atomically(path, [](io::AtomicFile& f) { f.write("hello\n"); });
    FAIL() << "no error for " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.stage(), Stage::io);
    EXPECT_EQ(e.code(), ExitCode::input);
    EXPECT_EQ(std::string(e.what()).rfind("cannot write " + path + ": ", 0), 0u) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace

TEST(IoAtomic, WritesWholeFileAndNoTemporary) {
  const std::string dir = io::testing::temp_dir("atomic_ok");
  const std::string path = dir + "/out.txt";
  std::string big(3 << 20, 'x');  // larger than the internal buffer
  io::write_file_atomically(path, [&](io::AtomicFile& f) {
    f.write("head\n");
    f.write(big);
  });
  EXPECT_EQ(slurp(path), "head\n" + big);
  EXPECT_EQ(entries(dir), 1u);
  fs::remove_all(dir);
}

TEST(IoAtomic, MissingDirectoryGivesErrorAndNoFile) {
  const std::string dir = io::testing::temp_dir("atomic_missing");
  expect_io_error(dir + "/no/such/dir/out.msh");
  fs::remove_all(dir);
}

TEST(IoAtomic, DirectoryThatIsAFileGivesErrorAndNoFile) {
  const std::string dir = io::testing::temp_dir("atomic_notdir");
  { std::ofstream(dir + "/plain") << "x"; }
  expect_io_error(dir + "/plain/out.msh");
  EXPECT_EQ(entries(dir), 1u);
  fs::remove_all(dir);
}

TEST(IoAtomic, UnwritableSystemDirectoryGivesError) {
  // /proc refuses new files even for root (tests here often run as root, so chmod is no test).
  expect_io_error("/proc/curvemesh_io_test.msh");
}

TEST(IoAtomic, TargetIsADirectoryGivesError) {
  const std::string dir = io::testing::temp_dir("atomic_isdir");
  fs::create_directory(dir + "/sub");
  try {
    io::write_file_atomically(dir + "/sub", [](io::AtomicFile& f) { f.write("x"); });
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::input);
  }
  EXPECT_TRUE(fs::is_directory(dir + "/sub"));
  EXPECT_EQ(entries(dir), 1u);
  fs::remove_all(dir);
}

TEST(IoAtomic, FailureDuringWriteKeepsOldFileAndRemovesTemporary) {
  const std::string dir = io::testing::temp_dir("atomic_throw");
  const std::string path = dir + "/out.txt";
  { std::ofstream(path) << "old"; }
  EXPECT_THROW(io::write_file_atomically(path,
                                         [](io::AtomicFile& f) {
                                           f.write("new partial");
                                           throw std::runtime_error("boom");
                                         }),
               std::runtime_error);
  EXPECT_EQ(slurp(path), "old");
  EXPECT_EQ(entries(dir), 1u);
  fs::remove_all(dir);
}
