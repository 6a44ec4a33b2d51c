// Task map: the text of the metadata that records where a map came from.
#include "geo/taskmap_parts.h"

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace hcpp::geo::taskmap_detail {

std::string isoTime(std::time_t t) {
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return text;
}

void recordFile(std::map<std::string, std::string>& meta, const std::string& key,
                const std::string& path) {
  std::error_code ec;
  meta[key] = std::filesystem::absolute(path, ec).lexically_normal().string();
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0) {
    meta[key + "_size_bytes"] = std::to_string(info.st_size);
    meta[key + "_modified"] = isoTime(info.st_mtime);
  }
}

std::string lonLatText(LonLat p) {
  return number(p.lon) + "," + number(p.lat);
}

}  // namespace hcpp::geo::taskmap_detail
