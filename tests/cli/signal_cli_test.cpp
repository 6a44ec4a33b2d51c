// Signals as users and schedulers send them: Ctrl-C (SIGINT) and SIGTERM stop long work cleanly
// with a checkpoint that --resume continues; SIGKILL, which nothing can catch, still never leaves
// a half-written file at a final path (every output is written to a temporary file and renamed).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <ogrsf_frmts.h>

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

// compare keeps each finished run; an interrupted training goes on from its checkpoint, so the
// run it finishes is the uninterrupted one's (its reward curve and route).
TEST_F(SignalCli, InterruptedCompareTrainingGoesOnFromItsCheckpoint) {
  const std::string args = "compare " + std::string(HCPP_SOURCE_DIR) +
                           "/sample_data/scenarios/two_level.map --preset paper --algos d3qn "
                           "--seeds 1 --steps 1500 --threads 1 --set training.checkpoint_every=300 "
                           "-o ";
  const CommandResult whole = runHcppBinary(args + path("whole"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;

  const pid_t pid = spawnHcpp(args + path("part"), dir_);
  const fs::path checkpoint = path("part") + "/models/two_level__d3qn__s0.pt.ckpt";
  waitForFile(pid, checkpoint, std::chrono::seconds(120));
  kill(pid, SIGINT);
  ASSERT_EQ(waitExit(pid), 130) << readAll(dir_ / "stderr.txt");
  ASSERT_TRUE(fs::exists(checkpoint));
  EXPECT_NE(readAll(dir_ / "stderr.txt").find("goes on from its checkpoint"), std::string::npos)
      << readAll(dir_ / "stderr.txt");

  const CommandResult resumed = runHcppBinary(args + path("part"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_FALSE(fs::exists(checkpoint));  // a finished training keeps none
  const auto run = [&](const std::string& folder) {
    return nlohmann::json::parse(readAll(path(folder) + "/runs/two_level__d3qn__s0.json"));
  };
  const nlohmann::json a = run("whole"), b = run("part");
  ASSERT_TRUE(a.contains("curve_rewards")) << a.dump().substr(0, 300);
  EXPECT_EQ(a["curve_steps"], b["curve_steps"]);
  EXPECT_EQ(a["curve_rewards"], b["curve_rewards"]);
  EXPECT_EQ(a["route"]["steps"], b["route"]["steps"]);

  // With other settings the checkpoint is not taken up: that training starts from nothing.
  const pid_t again = spawnHcpp(args + path("other"), dir_);
  const fs::path other_checkpoint = path("other") + "/models/two_level__d3qn__s0.pt.ckpt";
  waitForFile(again, other_checkpoint, std::chrono::seconds(120));
  kill(again, SIGINT);
  ASSERT_EQ(waitExit(again), 130);
  const CommandResult changed =
      runHcppBinary(args + path("other") + " --set training.learning_rate=0.002");
  ASSERT_EQ(changed.exit_code, 0) << changed.err;
  EXPECT_NE(run("other")["curve_rewards"], a["curve_rewards"]);
}

// hcpp run interrupted while it trains exits as an interrupt (not 0) and goes on when run again.
TEST_F(SignalCli, InterruptedRunTrainingExitsAsAnInterrupt) {
  const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  const std::string job = "run " + data + "changchun_ccc.tif --aoi " + data +
                          "parcel_boundary.geojson --preset paper --algo d3qn --steps 1500 "
                          "--threads 1 --set training.checkpoint_every=300 -o " +
                          path("job");
  const pid_t pid = spawnHcpp(job, dir_);
  waitForFile(pid, path("job") + "/model.pt.ckpt", std::chrono::seconds(120));
  kill(pid, SIGINT);
  ASSERT_EQ(waitExit(pid), 130) << readAll(dir_ / "stderr.txt");
  EXPECT_FALSE(fs::exists(path("job") + "/route.json"));
  const CommandResult resumed = runHcppBinary(job);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(resumed.err.find("training from the start"), std::string::npos) << resumed.err;
  EXPECT_TRUE(fs::exists(path("job") + "/route.json"));
  EXPECT_FALSE(fs::exists(path("job") + "/model.pt.ckpt"));

  // A checkpoint left by a run with other training settings does not go on under these (on a
  // resume the checkpoint's own settings would win): that training starts again, with a note.
  const pid_t other = spawnHcpp(job + " --set training.learning_rate=0.002", dir_);
  waitForFile(other, path("job") + "/model.pt.ckpt", std::chrono::seconds(120));
  kill(other, SIGINT);
  ASSERT_EQ(waitExit(other), 130) << readAll(dir_ / "stderr.txt");
  const CommandResult again = runHcppBinary(job);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("was made with other settings or inputs; training from the start"),
            std::string::npos)
      << again.err;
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

// Kills `pid` with SIGKILL the first time a file whose name starts with `prefix` is in `dir`
// (polled every millisecond), or not at all if the process ends first. Returns whether it was
// seen: a temporary file (".NAME.tmp-PID") being there means the kill lands during that write.
bool killWhenSeen(pid_t pid, const fs::path& dir, const std::string& prefix) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (std::chrono::steady_clock::now() < until) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().filename().string().rfind(prefix, 0) == 0) {
        kill(pid, SIGKILL);
        waitExit(pid);
        return true;
      }
    }
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  kill(pid, SIGKILL);
  waitExit(pid);
  return false;
}

bool endsWith(const std::string& text, const std::string& tail) {
  return text.size() >= tail.size() &&
         text.compare(text.size() - tail.size(), tail.size(), tail) == 0;
}

// libtorch writes models and checkpoints as zip archives: a whole one ends with the 22-byte
// end-of-central-directory record (signature PK 5 6, no comment); a cut one does not.
bool isWholeZip(const std::string& bytes) {
  return bytes.size() >= 22 && bytes.compare(bytes.size() - 22, 4, "PK\x05\x06") == 0;
}

// A whole CSV: ends with a newline and every line has the header's number of fields.
bool isWholeCsv(const std::string& text) {
  if (text.empty() || text.back() != '\n') return false;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  const auto commas = std::count(line.begin(), line.end(), ',');
  while (std::getline(in, line)) {
    if (std::count(line.begin(), line.end(), ',') != commas) return false;
  }
  return true;
}

// A PNG ends with its IEND chunk (4-byte length 0, "IEND", CRC ae 42 60 82).
bool isWholePng(const std::string& bytes) {
  return endsWith(bytes, "IEND\xae\x42\x60\x82");
}

TEST_F(SignalCli, KilledTrainingLeavesNoHalfFile) {
  const std::string map = std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/two_level.map";
  // Checkpoints every 100 steps, the model and the log (and its plot) at the end.
  const std::string args = "train " + map +
                           " --preset paper --algo d3qn --steps 300 --seed 5 --threads 1 "
                           "--eval-every 150 -q --set training.checkpoint_every=100 -o " +
                           path("m.pt") + " --log " + path("m.csv");
  // While a checkpoint is written, just after one is in place, while the model is written, and
  // while the log is written (if the poll catches that small file being written at all).
  for (const std::string moment : {".m.pt.ckpt.tmp-", "m.pt.ckpt", ".m.pt.tmp-", ".m.csv.tmp-"}) {
    SCOPED_TRACE("killed at the first sight of " + moment);
    for (const std::string& name : files()) {
      if (name != "stdout.txt" && name != "stderr.txt") fs::remove(path(name));
    }
    const pid_t pid = spawnHcpp(args, dir_);
    const bool seen = killWhenSeen(pid, dir_, moment);
    if (!seen) std::cout << "note: " << moment << " not seen before training ended\n";
    for (const std::string& name : files()) {
      if (name[0] == '.' || name == "stdout.txt" || name == "stderr.txt") continue;
      const std::string bytes = readAll(path(name));
      if (name == "m.pt" || name == "m.pt.ckpt") {
        EXPECT_TRUE(isWholeZip(bytes)) << name << " is cut (" << bytes.size() << " bytes)";
      } else if (name == "m.csv") {
        EXPECT_TRUE(isWholeCsv(bytes)) << name << " is cut:\n" << bytes;
      } else if (name == "m.png") {
        EXPECT_TRUE(isWholePng(bytes)) << name << " is cut";
      } else {
        ADD_FAILURE() << "unexpected file " << name;
      }
    }
    if (seen && moment == ".m.pt.ckpt.tmp-") {
      // Killed inside the first checkpoint's write: nothing is at a final path yet.
      EXPECT_FALSE(fs::exists(path("m.pt.ckpt")));
      EXPECT_FALSE(fs::exists(path("m.pt")));
    }
  }
  // The model left by the last kill (after it was renamed into place) plans.
  if (fs::exists(path("m.pt"))) {
    const CommandResult plan =
        runHcppBinary("plan " + map + " --preset paper --algo d3qn --model " + path("m.pt") +
                      " --allow-incomplete -o " + path("r.json"));
    EXPECT_EQ(plan.exit_code, 0) << plan.err;
  }
}

// A field of 90 x 90 task cells: a route of thousands of steps, so that each export takes long
// enough to be killed while it writes.
std::string largeFieldMap() {
  std::string text = "cell_size 11\ncrs EPSG:32651\norigin 500000 4800000\n";
  for (int r = 0; r < 90; ++r) {
    std::string row(90, r < 45 ? '1' : '2');
    if (r == 0) row[0] = 'B';
    text += row + "\n";
  }
  return text;
}

TEST_F(SignalCli, KilledExportLeavesNoHalfFile) {
  write("field.map", largeFieldMap());
  const CommandResult planned =
      runHcppBinary("plan " + path("field.map") + " --allow-incomplete -o " + path("route.json"));
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  ASSERT_GT(nlohmann::json::parse(readAll(path("route.json")))["steps"].size(), 5000u);
  fs::create_directory(path("out"));
  for (const std::string name : {"r.geojson", "r.kml", "r.gpkg", "r.plan"}) {
    SCOPED_TRACE(name);
    fs::remove_all(path("out"));
    fs::create_directory(path("out"));
    const std::string args = "export " + path("route.json") +
                             " --footprints --allow-incomplete -o " +
                             (fs::path(path("out")) / name).string();
    const pid_t pid = spawnHcpp(args, dir_);
    // While the file is being written; a .plan of a route with recharges is one file per sortie,
    // r.sortie-NN.plan, each written the same way.
    const bool seen = killWhenSeen(pid, path("out"), "." + fs::path(name).stem().string());
    if (!seen) std::cout << "note: no temporary file of " << name << " seen before export ended\n";
    for (const auto& entry : fs::directory_iterator(path("out"))) {
      const std::string file = entry.path().filename().string();
      if (file[0] == '.') continue;  // a temporary file SIGKILL left: never at a final path
      const std::string bytes = readAll(entry.path());
      const std::string ext = entry.path().extension().string();
      if (ext == ".geojson" || ext == ".plan") {
        EXPECT_TRUE(nlohmann::json::accept(bytes)) << file << " is not whole JSON";
      } else if (ext == ".kml") {
        EXPECT_NE(bytes.find("</kml>"), std::string::npos) << file << " is cut";
      } else if (ext == ".qml") {
        EXPECT_NE(bytes.find("</qgis>"), std::string::npos) << file << " is cut";
      } else if (ext == ".gpkg") {
        // A whole GeoPackage opens and holds the route's features.
        GDALAllRegister();
        GDALDataset* gpkg = GDALDataset::FromHandle(GDALOpenEx(
            entry.path().c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
        ASSERT_NE(gpkg, nullptr) << file << " does not open";
        EXPECT_GT(gpkg->GetLayerCount(), 0) << file;
        if (gpkg->GetLayerCount() > 0) {
          EXPECT_GT(gpkg->GetLayer(0)->GetFeatureCount(), 0) << file;
        }
        GDALClose(gpkg);
      } else {
        ADD_FAILURE() << "unexpected file " << file;
      }
    }
  }
}

// A rerun with another battery, interrupted while it plans: the earlier route's missions and
// summary are gone before planning starts, so none an operator might fly is left beside the job.
TEST_F(SignalCli, AnInterruptedReplanLeavesNoEarlierMission) {
  const std::string data = std::string(HCPP_SOURCE_DIR) + "/sample_data/";
  const std::string job = "run " + data + "changchun_ccc.tif --aoi " + data +
                          "field_boundary.geojson --algo swath -o " + path("job");
  const CommandResult first = runHcppBinary(job + " --set uav.battery_wh=3000");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto missions = [&] {
    int count = 0;
    for (const auto& entry : fs::directory_iterator(path("job"))) {
      count += entry.path().extension() == ".plan";
    }
    return count;
  };
  ASSERT_GT(missions(), 1);
  const pid_t pid = spawnHcpp(job, dir_);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (readAll(dir_ / "stderr.txt").find("== route (") == std::string::npos &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGINT);
  const int code = waitExit(pid);
  const std::string err = readAll(dir_ / "stderr.txt");
  if (code == 0) {
    std::cout << "note: the rerun finished before the interrupt; nothing to check\n";
    return;
  }
  EXPECT_EQ(code, 130) << err;
  EXPECT_EQ(missions(), 0) << err;
  EXPECT_FALSE(fs::exists(path("job") + "/summary.md"));
  EXPECT_FALSE(fs::exists(path("job") + "/route.json"));
  EXPECT_TRUE(fs::exists(path("job") + "/taskmap.tif"));  // the stage that stands stays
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
