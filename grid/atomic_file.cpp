#include "grid/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "grid/errors.h"

namespace fs = std::filesystem;

namespace hcpp::grid {

namespace {

std::string temporaryPathFor(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path target(path);
  const std::string name = "." + target.filename().string() + ".tmp-" + std::to_string(getpid()) +
                           "-" + std::to_string(counter++);
  return (target.parent_path() / name).string();
}

}  // namespace

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
  const fs::path target(path);
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError(path + ": output folder '" + folder.string() +
                     "' does not exist; create it or choose another path");
  }
  if (fs::is_directory(target, ec)) {
    throw InputError(path + ": is a folder; give a file name for the output");
  }
  if (access(folder.c_str(), W_OK) != 0) {
    throw InputError(path + ": output folder '" + folder.string() +
                     "' is not writable; choose another path");
  }
  const std::string temp = temporaryPathFor(path);
  try {
    write(temp);
    fs::rename(temp, target);
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
}

void writeTextAtomically(const std::string& path, const std::string& content) {
  writeAtomically(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    out << content;
    out.close();
    if (!out) throw InputError(path + ": could not write the file (disk full?)");
  });
}

std::string readTextFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": file not found; check the path");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be read; check its permissions");
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

bool sameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

}  // namespace hcpp::grid
