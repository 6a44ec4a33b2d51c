#pragma once
// Writing an OpenCV image as the file its name asks for: shared by render, the task-map preview
// and the training plots, so that every picture hcpp writes follows one naming rule. Internal to
// geo/ (OpenCV types); other modules call writePicture, writeTaskMapPreview or writeLinePlot.
#include <string>

#include <opencv2/core.hpp>

namespace hcpp::geo {

// JPEG for .jpg/.jpeg, PNG for .png or a name without an extension; atomically
// (grid::writeTextAtomically). Throws InputError for any other extension or when encoding fails.
void writeImageFile(const std::string& path, const cv::Mat& image);

}  // namespace hcpp::geo
