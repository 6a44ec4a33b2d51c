#pragma once
// Runs the built `hcpp` binary the way a user would (or its code in this process, which is
// faster) and captures what it prints.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../scratch_dir.h"
#include "cli/app.h"

namespace hcpp::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string readAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// `args` is appended to the hcpp path verbatim (shell syntax, so quote paths with spaces).
inline CommandResult runHcppBinary(const std::string& args) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto out_path = dir / ("hcpp_cli_out_" + tag);
  const auto err_path = dir / ("hcpp_cli_err_" + tag);
  const std::string command = std::string(HCPP_EXE) + " " + args + " >" + out_path.string() +
                              " 2>" + err_path.string();
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = readAll(out_path);
  result.err = readAll(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return result;
}

// The error contract of docs/usage.md for a refused command: exactly one line on stderr that names
// `names` (the file or option), short, printable (control bytes and invalid UTF-8 escaped), and
// not an internal error. Lines a long command prints while it works (`== stage` of run, `[i/n]`
// of compare and sensitivity) come before it and are not counted; `progress_lines_allowed` says
// whether there may be any.
inline void expectOneErrorLine(const CommandResult& r, const std::string& names,
                               bool progress_lines_allowed = false) {
  std::vector<std::string> lines;
  std::string line;
  for (char c : r.err) {
    if (c == '\n') {
      lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  ASSERT_TRUE(line.empty()) << "stderr does not end with a newline: " << r.err;
  ASSERT_FALSE(lines.empty()) << "nothing on stderr";
  const std::string& error = lines.back();
  if (progress_lines_allowed) {
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
      const bool progress = lines[i].rfind("== ", 0) == 0 || lines[i].rfind("[", 0) == 0;
      EXPECT_TRUE(progress && lines[i].find("hcpp") == std::string::npos)
          << "not a progress line: " << lines[i];
    }
  } else {
    EXPECT_EQ(lines.size(), 1u) << r.err;
  }
  EXPECT_EQ(error.rfind("hcpp", 0), 0u) << error;
  EXPECT_NE(error.find(names), std::string::npos) << "does not name '" << names << "': " << error;
  EXPECT_EQ(error.find("internal error"), std::string::npos) << error;
  EXPECT_LT(error.size(), 400u) << error;
  for (unsigned char ch : error) EXPECT_TRUE(ch >= 0x20 && ch != 0x7f) << error;
}

// `args` split into words as sh would for the subset the tests use: blanks separate words, and
// '...' quotes (any bytes but a quote) into one word.
inline std::vector<std::string> shellWords(const std::string& args) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false, quoted = false;
  for (char c : args) {
    if (quoted) {
      if (c == '\'') {
        quoted = false;
      } else {
        word += c;
      }
    } else if (c == '\'') {
      quoted = in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(word);
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(word);
  return words;
}

// The same command as runHcppBinary, run by cli::runHcpp in this process: what main() does,
// with file descriptors 1 and 2 sent to files for the call, so anything a library prints there
// (a GDAL or PROJ "ERROR 1:" line, a libtorch warning) is captured as the binary's would be.
// Without a process to start (0.7 s, 2 s under AddressSanitizer, most of it loading libtorch),
// a table of hundreds of commands stays cheap.
inline CommandResult runHcppInProcess(const std::string& args) {
  std::vector<std::string> words = shellWords(args);
  words.insert(words.begin(), "hcpp");
  std::vector<const char*> argv;
  for (const std::string& w : words) argv.push_back(w.c_str());
  argv.push_back(nullptr);
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid());
  const auto out_path = dir / ("hcpp_inprocess_out_" + tag);
  const auto err_path = dir / ("hcpp_inprocess_err_" + tag);
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const int saved_out = ::dup(1);
  const int saved_err = ::dup(2);
  const int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::dup2(out_fd, 1);
  ::dup2(err_fd, 2);
  ::close(out_fd);
  ::close(err_fd);
  CommandResult result;
  {
    // Restores the terminal however runHcpp ends.
    struct Restore {
      int out, err;
      ~Restore() {
        std::cout.flush();
        std::cerr.flush();
        std::fflush(nullptr);
        ::dup2(out, 1);
        ::dup2(err, 2);
        ::close(out);
        ::close(err);
      }
    } restore{saved_out, saved_err};
    cli::Terminal terminal{std::cout, std::cerr};
    result.exit_code = cli::runHcpp(static_cast<int>(words.size()), argv.data(), terminal);
  }
  result.out = readAll(out_path);
  result.err = readAll(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return result;
}

// A fresh folder per test (scratch_dir.h).
using TempDirTest = ScratchDirTest;

}  // namespace hcpp::testing
