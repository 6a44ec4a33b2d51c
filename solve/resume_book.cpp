#include "solve/resume_book.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "grid/atomic_file.h"
#include "grid/checksum.h"

namespace fs = std::filesystem;

namespace hcpp::solve {

namespace {

// Newest modification time among `paths` (a missing file counts as the newest possible).
fs::file_time_type newest(const std::vector<std::string>& paths) {
  fs::file_time_type t = fs::file_time_type::min();
  std::error_code ec;
  for (const std::string& p : paths) {
    if (p.empty()) continue;
    const auto w = fs::last_write_time(p, ec);
    t = ec ? fs::file_time_type::max() : std::max(t, w);
  }
  return t;
}

// Each input's content, so that a file replaced by another whose modification time is older
// (`mv`, `cp -p`, `tar x` and `rsync -a` keep the source's) is still seen as changed.
nlohmann::json fingerprints(const std::vector<std::string>& paths) {
  nlohmann::json prints = nlohmann::json::object();
  for (const std::string& p : paths) {
    if (!p.empty()) prints[p] = grid::fileFingerprint(p);
  }
  return prints;
}

nlohmann::json readBook(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return nlohmann::json::object();
  try {
    nlohmann::json book = nlohmann::json::parse(grid::readTextFile(path));
    if (book.is_object()) return book;
  } catch (const std::exception&) {
    // unreadable bookkeeping only costs a re-run
  }
  return nlohmann::json::object();
}

// An exclusive flock on the book's folder while an entry is added: the book itself is replaced
// by a rename, so its own descriptor would not stay the same file.
class FolderLock {
 public:
  explicit FolderLock(const std::string& book_path) {
    fs::path dir = fs::path(book_path).parent_path();
    if (dir.empty()) dir = ".";
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }

 private:
  int fd_ = -1;
};

}  // namespace

bool ResumeBook::upToDate(const std::string& name, const nlohmann::json& signature,
                          const std::vector<std::string>& inputs,
                          const std::vector<std::string>& outputs) const {
  const nlohmann::json book = readBook(path_);
  if (!book.contains(name) || !book[name].is_object() ||
      book[name].value("signature", nlohmann::json()) != signature ||
      book[name].value("inputs", nlohmann::json()) != fingerprints(inputs)) {
    return false;
  }
  std::error_code ec;
  fs::file_time_type oldest_output = fs::file_time_type::max();
  for (const std::string& o : outputs) {
    if (!fs::exists(o, ec)) return false;
    oldest_output = std::min(oldest_output, fs::last_write_time(o, ec));
  }
  return newest(inputs) <= oldest_output;
}

void ResumeBook::done(const std::string& name, const nlohmann::json& signature,
                      const std::vector<std::string>& inputs) const {
  const nlohmann::json entry = {{"signature", signature}, {"inputs", fingerprints(inputs)}};
  const FolderLock lock(path_);
  nlohmann::json book = readBook(path_);
  book[name] = entry;
  grid::writeTextAtomically(path_, book.dump(2) + "\n");
}

}  // namespace hcpp::solve
