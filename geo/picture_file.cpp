#include "geo/picture_file.h"

#include <cctype>
#include <filesystem>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "geo/render.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"

namespace hcpp::geo {

namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

bool isJpegName(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".jpg" || ext == ".jpeg";
}

}  // namespace

void checkPictureName(const std::string& path, const std::string& option) {
  const std::string ext = lowerExtension(path);
  // A name with no extension (or a device) gets PNG; any other extension would give a file whose
  // name says one format and whose bytes are another.
  if (!ext.empty() && ext != ".png" && !isJpegName(path)) {
    throw InputError((option.empty() ? "" : option + " ") + path +
                     ": cannot write a picture as '" + ext +
                     "'; name the file .png (or .jpg for JPEG)");
  }
}

void writeImageFile(const std::string& path, const cv::Mat& image) {
  checkPictureName(path, "");
  std::vector<unsigned char> bytes;
  // PNG at maximum zlib compression: the pictures are flat colours and go into docs and reports.
  // JPEG at high quality, as its artefacts show on flat colours and thin route lines.
  const bool jpeg = isJpegName(path);
  const bool encoded = jpeg ? cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, 95})
                            : cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 9});
  if (!encoded) {
    throw InputError(path + ": OpenCV could not encode the picture as " + (jpeg ? "JPEG" : "PNG"));
  }
  grid::writeTextAtomically(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace hcpp::geo
