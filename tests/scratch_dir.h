#pragma once
// Scratch folders for tests. Under $TMPDIR (std::filesystem::temp_directory_path(), /tmp when it
// is not set), named after the test *and* the process, so two suites on one machine (a normal and
// a sanitized run, two worktrees, two users) never share or delete each other's folder: ctest
// runs every test in a process of its own, and no two live processes have the same id.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace hcpp::testing {

// `prefix` + suite + "_" + test + "_" + pid, for the test being run. Not created.
inline std::filesystem::path scratchDirFor(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = prefix;
  if (info) name += std::string(info->test_suite_name()) + "_" + info->name();
  // A parameterised test's name has '/' in it.
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

// A file name of its own in $TMPDIR, for a test that needs one file and no folder.
inline std::filesystem::path scratchFile(const std::string& name) {
  return std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
}

// The one scratch-folder fixture: a fresh folder per test (scratchDirFor), removed afterwards
// unless HCPP_KEEP_TEST_FILES is set.
class ScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratchDirFor("hcpp_");
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!std::getenv("HCPP_KEEP_TEST_FILES")) std::filesystem::remove_all(dir_);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // The folder's file names, sorted: compared before and after a refused command to show that
  // nothing was left behind.
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  // Every file and folder below the test's folder, hidden ones (a `.NAME.tmp-*` left by an
  // interrupted write) included, as sorted relative paths; folders end in '/'.
  std::vector<std::string> tree() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir_)) {
      std::string name = std::filesystem::relative(entry.path(), dir_).string();
      if (entry.is_directory()) name += "/";
      names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  std::string write(const std::string& name, const std::string& content) const {
    std::ofstream(dir_ / name, std::ios::binary) << content;
    return path(name);
  }
  std::filesystem::path dir_;
};

}  // namespace hcpp::testing
