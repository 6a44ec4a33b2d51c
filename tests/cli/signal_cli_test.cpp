// Signals as users and schedulers send them: Ctrl-C (SIGINT) and SIGTERM stop long work cleanly
// with a checkpoint that --resume continues; SIGKILL, which nothing can catch, still never leaves
// a half-written file at a final path (every output is written to a temporary file and renamed).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

extern char** environ;

namespace hcpp::testing {
namespace {

namespace fs = std::filesystem;

// Starts hcpp with `args` (split on spaces), stdout and stderr to files in `dir`.
pid_t spawnHcpp(const std::string& args, const fs::path& dir) {
  std::vector<std::string> words{HCPP_EXE};
  std::istringstream split(args);
  for (std::string w; split >> w;) words.push_back(w);
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, (dir / "stdout.txt").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, (dir / "stderr.txt").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  EXPECT_EQ(rc, 0) << "cannot start " << HCPP_EXE;
  return pid;
}

// Waits until `file` exists (or the process ended, or `timeout` passed).
void waitForFile(pid_t pid, const fs::path& file, std::chrono::seconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!fs::exists(file) && std::chrono::steady_clock::now() < until) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      ADD_FAILURE() << "the command ended before " << file << " appeared";
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// The exit status; minus the signal's number when the signal killed the process, which is what
// a handled signal must not do.
int waitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

// The CSV without its timing column, so runs can be compared.
std::string withoutSeconds(const std::string& csv) {
  std::istringstream in(csv);
  std::string out, line;
  int seconds_column = -1;
  for (bool header = true; std::getline(in, line); header = false) {
    std::vector<std::string> cells;
    std::stringstream split(line);
    for (std::string cell; std::getline(split, cell, ',');) cells.push_back(cell);
    if (header) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (cells[i].find("seconds") != std::string::npos) seconds_column = int(i);
      }
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (int(i) != seconds_column) out += cells[i] + ",";
    }
    out += "\n";
  }
  return out;
}

class SignalCli : public TempDirTest {
 protected:
  std::string trainArgs(const std::string& name) const {
    return "train " + std::string(HCPP_SOURCE_DIR) +
           "/sample_data/scenarios/two_level.map --preset paper --algo d3qn --steps 1500 "
           "--seed 5 --threads 1 --eval-every 500 -q --set training.checkpoint_every=300 -o " +
           path(name + ".pt") + " --log " + path(name + ".csv");
  }
};

TEST_F(SignalCli, InterruptedTrainingResumesToTheSameRun) {
  const CommandResult whole = runHcppBinary(trainArgs("whole"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;

  for (int signal : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(signal == SIGINT ? "SIGINT" : "SIGTERM");
    fs::remove(path("part.pt.ckpt"));
    const pid_t pid = spawnHcpp(trainArgs("part"), dir_);
    // The first step-based checkpoint shows training is under way.
    waitForFile(pid, path("part.pt.ckpt"), std::chrono::seconds(120));
    kill(pid, signal);
    EXPECT_EQ(waitExit(pid), 128 + signal) << readAll(dir_ / "stderr.txt");
    ASSERT_TRUE(fs::exists(path("part.pt.ckpt")));
    EXPECT_NE(readAll(dir_ / "stdout.txt").find("interrupted: checkpoint"), std::string::npos);

    const CommandResult resumed =
        runHcppBinary(trainArgs("part") + " --resume " + path("part.pt.ckpt"));
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_EQ(withoutSeconds(readAll(path("part.csv"))), withoutSeconds(readAll(path("whole.csv"))));
  }
}

// A final path holds a whole file or nothing, whenever the process dies.
void expectWholeOrAbsent(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    const fs::path p = entry.path();
    const std::string name = p.filename().string();
    if (name.empty() || name[0] == '.' || name == "stdout.txt" || name == "stderr.txt") continue;
    const std::string ext = p.extension().string();
    if (ext == ".json" || ext == ".plan" || ext == ".geojson") {
      EXPECT_TRUE(nlohmann::json::accept(readAll(p))) << p << " is not whole JSON";
    }
    if (name == "taskmap.tif" || name == "route.json") {
      const CommandResult info = runHcppBinary("info " + p.string());
      EXPECT_EQ(info.exit_code, 0) << p << ": " << info.err;
    }
  }
}

TEST_F(SignalCli, KilledAtAnyMomentLeavesNoHalfFile) {
  const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  const std::string run_args = "run " + data + "changchun_ccc.tif --aoi " + data +
                               "field_boundary.geojson --algo tsp -o " + path("out");
  for (int delay_ms : {150, 600, 1500, 3000}) {
    SCOPED_TRACE("killed after " + std::to_string(delay_ms) + " ms");
    fs::remove_all(path("out"));
    const pid_t pid = spawnHcpp(run_args, dir_);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGKILL);
    waitExit(pid);
    if (fs::exists(path("out"))) expectWholeOrAbsent(path("out"));
  }
}

TEST_F(SignalCli, InterruptedTaskmapWritesNothing) {
  const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  // 2 m cells over the whole sample raster: long enough to be interrupted in the warp.
  const pid_t pid = spawnHcpp("taskmap " + data + "changchun_ccc.tif --cell-size 2 --progress -o " +
                                  path("map.tif"),
                              dir_);
  // Progress on stderr shows the build is under way.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (readAll(dir_ / "stderr.txt").find("0") == std::string::npos &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGINT);
  EXPECT_EQ(waitExit(pid), 130) << readAll(dir_ / "stderr.txt");
  EXPECT_EQ(files(), (std::vector<std::string>{"stderr.txt", "stdout.txt"}));
}

}  // namespace
}  // namespace hcpp::testing
