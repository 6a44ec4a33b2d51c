#include "grid/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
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

// Where a write to `path` lands. A symbolic link is followed to the file it names (so a link
// such as `latest.tif -> maps/2026-06-01.tif` keeps pointing at the refreshed file), even when
// that file does not exist yet; renaming over the link itself would replace it with a file.
fs::path resolvedTarget(const std::string& path) {
  fs::path target(path);
  std::error_code ec;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    if (hops == 40) throw InputError(path + ": too many levels of symbolic links");
    const fs::path next = fs::read_symlink(target, ec);
    if (ec) throw InputError(path + ": cannot read the symbolic link: " + ec.message());
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  return target;
}

}  // namespace

int removeAbandonedTemporaryFiles(const std::string& folder, const std::string& target_name) {
  int removed = 0;
  std::error_code ec;
  const std::string prefix = target_name.empty() ? "." : "." + target_name + ".tmp-";
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    const std::size_t tag = name.rfind(".tmp-");
    if (name.rfind(prefix, 0) != 0 || tag == std::string::npos) continue;
    // .NAME.tmp-PID-N, maybe with the target's extension after N.
    std::size_t digits = tag + 5, end = digits;
    while (end < name.size() && std::isdigit(static_cast<unsigned char>(name[end]))) ++end;
    if (end == digits || end >= name.size() || name[end] != '-') continue;
    const long pid = std::stol(name.substr(digits, end - digits));
    if (pid <= 0 || pid == getpid()) continue;
    if (kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or unknown
    std::error_code remove_ec;
    if (fs::is_regular_file(entry.path(), remove_ec) && fs::remove(entry.path(), remove_ec)) {
      ++removed;
    }
  }
  return removed;
}

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
  const fs::path target = resolvedTarget(path);
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError(path + ": output folder '" + folder.string() +
                     (fs::exists(folder, ec) ? "' is a file, not a folder"
                                             : "' does not exist; create it") +
                     " or choose another path");
  }
  if (fs::is_directory(target, ec)) {
    throw InputError(path + ": is a folder; give a file name for the output");
  }
  const fs::file_status status = fs::status(target, ec);
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    throw InputError(path + ": is not a regular file (a device or pipe); give a file path");
  }
  if (access(folder.c_str(), W_OK) != 0) {
    throw InputError(path + ": output folder '" + folder.string() +
                     "' is not writable; choose another path");
  }
  // A write of this file that a second Ctrl-C or SIGKILL cut off left its temporary file here;
  // the next write of the same file is where a user would otherwise find it lying about.
  removeAbandonedTemporaryFiles(folder.string(), target.filename().string());
  const std::string temp = temporaryPathFor(target.string());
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

std::ifstream openInputFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": file not found; check the path");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be read; check its permissions");
  return in;
}

std::string readTextFile(const std::string& path) {
  std::ifstream in = openInputFile(path);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

bool sameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

}  // namespace hcpp::grid
