#include "grid/atomic_file.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>

#include "../scratch_dir.h"
#include "grid/errors.h"

namespace fs = std::filesystem;

namespace hcpp::grid {
namespace {

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::scratchDirFor("hcpp_atomic_");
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

// A process killed mid-write leaves its hidden temporary file; the next run's clean-up removes
// it, and leaves a live process's and every other file alone.
TEST_F(AtomicFile, TemporaryFilesOfADeadProcessAreRemoved) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  ASSERT_EQ(waitpid(child, nullptr, 0), child);  // its pid now names no process
  const std::string dead = ".route.json.tmp-" + std::to_string(child) + "-0";
  const std::string dead_ext = ".route.geojson.tmp-" + std::to_string(child) + "-2.geojson";
  const std::string live = ".route.json.tmp-" + std::to_string(getpid()) + "-7";
  for (const std::string name :
       {std::string("route.json"), dead, dead_ext, live, std::string(".hidden.tmp-x")}) {
    writeTextAtomically((dir_ / name).string(), "x");
  }
  EXPECT_EQ(removeAbandonedTemporaryFiles(dir_.string()), 2);
  EXPECT_FALSE(fs::exists(dir_ / dead));
  EXPECT_FALSE(fs::exists(dir_ / dead_ext));
  for (const char* kept : {".hidden.tmp-x", "route.json"}) EXPECT_TRUE(fs::exists(dir_ / kept));
  EXPECT_TRUE(fs::exists(dir_ / live));
}

// The next write of the same file clears what a killed write of it left, and only that.
TEST_F(AtomicFile, AWriteRemovesTheAbandonedTemporaryFilesOfItsOwnTarget) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(0);
  ASSERT_EQ(waitpid(child, nullptr, 0), child);
  const std::string own = ".m.plan.tmp-" + std::to_string(child) + "-3";
  const std::string other = ".m_2.plan.tmp-" + std::to_string(child) + "-4";
  for (const std::string& name : {own, other}) {
    std::ofstream((dir_ / name).string()) << "half";
  }
  writeTextAtomically((dir_ / "m.plan").string(), "whole");
  EXPECT_FALSE(fs::exists(dir_ / own));
  EXPECT_TRUE(fs::exists(dir_ / other));
  EXPECT_EQ(readTextFile((dir_ / "m.plan").string()), "whole");
}

TEST_F(AtomicFile, MissingFolderIsAnInputError) {
  EXPECT_THROW(writeTextAtomically((dir_ / "no" / "a.txt").string(), "x"), InputError);
  EXPECT_THROW(writeTextAtomically(dir_.string(), "x"), InputError);
}

// The documented symlink policy: a link is followed to the file it names, which is replaced
// (created when missing); the link stays a link.
TEST_F(AtomicFile, SymbolicLinksAreFollowedAndKept) {
  fs::create_directories(dir_ / "maps");
  writeTextAtomically((dir_ / "maps" / "june.txt").string(), "old");
  fs::create_symlink("maps/june.txt", dir_ / "latest.txt");
  writeTextAtomically((dir_ / "latest.txt").string(), "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "latest.txt")));
  EXPECT_EQ(readTextFile((dir_ / "maps" / "june.txt").string()), "new");
  // A dangling link: the file it names is created.
  fs::create_symlink(dir_ / "maps" / "july.txt", dir_ / "next.txt");
  writeTextAtomically((dir_ / "next.txt").string(), "july");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "next.txt")));
  EXPECT_EQ(readTextFile((dir_ / "maps" / "july.txt").string()), "july");
  // A loop is an error, not a hang.
  fs::create_symlink("loop_b", dir_ / "loop_a");
  fs::create_symlink("loop_a", dir_ / "loop_b");
  EXPECT_THROW(writeTextAtomically((dir_ / "loop_a").string(), "x"), InputError);
}

// A device stays a device: renaming over /dev/null would make it a regular file.
TEST_F(AtomicFile, DevicesAreRefused) {
  EXPECT_THROW(writeTextAtomically("/dev/null", "x"), InputError);
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  fs::create_symlink("/dev/null", dir_ / "sink.txt");
  EXPECT_THROW(writeTextAtomically((dir_ / "sink.txt").string(), "x"), InputError);
}

TEST_F(AtomicFile, SameFileSeesThroughDifferentSpellings) {
  const std::string path = (dir_ / "a.txt").string();
  writeTextAtomically(path, "x");
  EXPECT_TRUE(sameFile(path, (dir_ / "." / "a.txt").string()));
  EXPECT_FALSE(sameFile(path, (dir_ / "b.txt").string()));
}

}  // namespace
}  // namespace hcpp::grid
