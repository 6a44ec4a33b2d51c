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

// Paths in the book name files, not how they were typed: `-o ./run` after `-o run`, an absolute
// --aoi after a relative one, or the run folder moved, are the same files. A file inside the
// book's folder is keyed relative to it, with this prefix (so a moved or copied folder still
// resumes); any other, absolute with links, "." and ".." resolved.
constexpr const char* kInFolder = "{book folder}/";

class PathKeys {
 public:
  explicit PathKeys(const std::string& book_path) {
    std::error_code ec;
    fs::path dir = fs::path(book_path).parent_path();
    if (dir.empty()) dir = ".";
    folder_ = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  }

  // `text` as a key: itself unless it names an existing file or folder (or is a key already).
  std::string key(const std::string& text) const {
    if (text.empty() || text == "." || text == ".." || text.rfind(kInFolder, 0) == 0) return text;
    std::error_code ec;
    if (!fs::exists(text, ec) || ec) return text;
    const fs::path file = fs::weakly_canonical(fs::absolute(text, ec), ec);
    if (ec) return text;
    const fs::path inside = file.lexically_relative(folder_);
    if (!folder_.empty() && !inside.empty() && *inside.begin() != "..") {
      return kInFolder + inside.generic_string();
    }
    return file.string();
  }

  // A signature with every string that names a file replaced by its key: books written before
  // keys were made this way compare as the files they named.
  nlohmann::json keyed(const nlohmann::json& value) const {
    if (value.is_string()) return key(value.get<std::string>());
    if (value.is_array()) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& v : value) out.push_back(keyed(v));
      return out;
    }
    if (value.is_object()) {
      nlohmann::json out = nlohmann::json::object();
      for (const auto& [k, v] : value.items()) out[k] = keyed(v);
      return out;
    }
    return value;
  }

  // Recorded fingerprints, keyed by file.
  nlohmann::json keyedPrints(const nlohmann::json& prints) const {
    nlohmann::json out = nlohmann::json::object();
    if (!prints.is_object()) return prints;
    for (const auto& [k, v] : prints.items()) out[key(k)] = v;
    return out;
  }

 private:
  fs::path folder_;
};

// Each input's content, so that a file replaced by another whose modification time is older
// (`mv`, `cp -p`, `tar x` and `rsync -a` keep the source's) is still seen as changed.
nlohmann::json fingerprints(const std::vector<std::string>& paths, const PathKeys& keys) {
  nlohmann::json prints = nlohmann::json::object();
  for (const std::string& p : paths) {
    if (!p.empty()) prints[keys.key(p)] = grid::fileFingerprint(p);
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
  const PathKeys keys(path_);
  if (!book.contains(name) || !book[name].is_object() ||
      keys.keyed(book[name].value("signature", nlohmann::json())) != keys.keyed(signature) ||
      keys.keyedPrints(book[name].value("inputs", nlohmann::json())) !=
          fingerprints(inputs, keys)) {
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
  const PathKeys keys(path_);
  const nlohmann::json entry = {{"signature", keys.keyed(signature)},
                                {"inputs", fingerprints(inputs, keys)}};
  const FolderLock lock(path_);
  nlohmann::json book = readBook(path_);
  book[name] = entry;
  grid::writeTextAtomically(path_, book.dump(2) + "\n");
}

}  // namespace hcpp::solve
