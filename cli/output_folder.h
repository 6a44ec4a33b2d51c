#pragma once
// The output folder of run, compare, sensitivity and generate: created with its parents, and
// removed again (with the parents it created) when the command ends in an error (an exception
// leaves the scope) before anything was written into it, so a refused command leaves no trace.
// A folder with files in it is never removed: run's finished stages and compare's finished runs
// are kept for the next call to continue.
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "grid/errors.h"

namespace hcpp::cli {

class OutputFolder {
 public:
  // Throws InputError naming `-o` when `dir` is a file or cannot be created.
  explicit OutputFolder(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
      throw InputError("-o " + dir + ": is a file; give a folder");
    }
    // The folders that do not exist yet, outermost last, so they are removed innermost first.
    for (fs::path p = fs::absolute(dir, ec); !p.empty() && !fs::exists(p, ec);
         p = p.parent_path()) {
      created_.push_back(p);
      if (p == p.parent_path()) break;
    }
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
      removeEmpty();
      throw InputError("-o " + dir + ": cannot create the folder" +
                       (ec ? " (" + ec.message() + ")" : std::string()));
    }
  }
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  ~OutputFolder() {
    if (std::uncaught_exceptions() > exceptions_) removeEmpty();
  }

 private:
  void removeEmpty() {
    std::error_code ec;
    for (const std::filesystem::path& p : created_) {
      // remove() refuses a folder that is not empty, which is what is wanted.
      if (!std::filesystem::is_empty(p, ec) || !std::filesystem::remove(p, ec)) break;
    }
  }
  std::vector<std::filesystem::path> created_;
  int exceptions_ = std::uncaught_exceptions();
};

}  // namespace hcpp::cli
