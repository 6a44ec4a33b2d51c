// The files a task-map build depends on, sidecars and folders included: what a resume rule must
// fingerprint so that an edited .prj or one band of a product folder is a changed input.
#include <algorithm>
#include <filesystem>
#include <set>

#include "geo/gdal_support.h"
#include "geo/taskmap_builder.h"

namespace hcpp::geo {

namespace fs = std::filesystem;

namespace {

// The files of one dataset as GDAL lists them (GDALDataset::GetFileList), the path first.
std::vector<std::string> datasetFiles(const std::string& path) {
  std::vector<std::string> files = {path};
  const detail::QuietGdalErrors quiet;
  const detail::DatasetPtr dataset(GDALDataset::FromHandle(GDALOpenEx(
      path.c_str(), GDAL_OF_RASTER | GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr,
      nullptr)));
  if (!dataset) return files;
  char** list = dataset->GetFileList();
  for (char** f = list; f && *f; ++f) files.push_back(*f);
  CSLDestroy(list);
  return files;
}

// Every regular file below `folder`, sorted.
std::vector<std::string> folderFiles(const fs::path& folder) {
  std::vector<std::string> files;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec)) files.push_back(it->path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

std::vector<std::string> taskMapSourceFiles(const TaskMapOptions& options) {
  GDALAllRegister();
  std::vector<std::string> roots = {options.input, options.aoi};
  for (const BandSource* b : {&options.b4, &options.b5, &options.b6, &options.b8, &options.b8a,
                              &options.b3, &options.b7, &options.b11, &options.b12,
                              &options.scl}) {
    roots.push_back(b->path);
  }
  roots.insert(roots.end(), options.obstacles.begin(), options.obstacles.end());
  roots.insert(roots.end(), options.station_files.begin(), options.station_files.end());
  if (options.index == ChlorophyllIndex::CCC) roots.push_back(options.sl2p_dir);

  std::vector<std::string> files;
  std::set<std::string> seen;
  for (const std::string& root : roots) {
    if (root.empty()) continue;
    std::error_code ec;
    const std::vector<std::string> found =
        fs::is_directory(root, ec) ? folderFiles(root) : datasetFiles(root);
    for (const std::string& f : found) {
      // GDAL names the files as it opened them; one spelling per file.
      const std::string key = fs::weakly_canonical(fs::absolute(f, ec), ec).string();
      if (seen.insert(ec ? f : key).second) files.push_back(f);
    }
  }
  return files;
}

}  // namespace hcpp::geo
