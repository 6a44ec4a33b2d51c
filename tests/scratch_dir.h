#pragma once
// Scratch folders for tests. Under $TMPDIR (std::filesystem::temp_directory_path(), /tmp when it
// is not set), named after the test *and* the process, so two suites on one machine (a normal and
// a sanitized run, two worktrees, two users) never share or delete each other's folder: ctest
// runs every test in a process of its own, and no two live processes have the same id.
#include <unistd.h>

#include <filesystem>
#include <string>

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

}  // namespace hcpp::testing
