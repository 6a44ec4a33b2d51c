#include "grid/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "grid/errors.h"

namespace fs = std::filesystem;

namespace hcpp::grid {
namespace {

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hcpp_atomic_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFile, WritesAndReadsBack) {
  const std::string path = (dir_ / "a.txt").string();
  writeTextAtomically(path, "hello\n");
  EXPECT_EQ(readTextFile(path), "hello\n");
}

TEST_F(AtomicFile, FailedWriteLeavesNothingAndKeepsTheOldFile) {
  const std::string path = (dir_ / "a.txt").string();
  writeTextAtomically(path, "old");
  EXPECT_THROW(writeAtomically(path,
                               [](const std::string& temp) {
                                 writeTextAtomically(temp, "half");
                                 throw std::runtime_error("interrupted");
                               }),
               std::runtime_error);
  EXPECT_EQ(readTextFile(path), "old");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST_F(AtomicFile, MissingFolderIsAnInputError) {
  EXPECT_THROW(writeTextAtomically((dir_ / "no" / "a.txt").string(), "x"), InputError);
  EXPECT_THROW(writeTextAtomically(dir_.string(), "x"), InputError);
}

TEST_F(AtomicFile, SameFileSeesThroughDifferentSpellings) {
  const std::string path = (dir_ / "a.txt").string();
  writeTextAtomically(path, "x");
  EXPECT_TRUE(sameFile(path, (dir_ / "." / "a.txt").string()));
  EXPECT_FALSE(sameFile(path, (dir_ / "b.txt").string()));
}

}  // namespace
}  // namespace hcpp::grid
