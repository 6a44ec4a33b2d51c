#pragma once
// A quick picture of a task map (`hcpp taskmap --preview`), in the paper's colours: dark blue
// obstacles, priority levels in progressively lighter blues, white non-task, red stars for the
// charging stations and a green disc at the start. No OpenCV types in the header.
#include <string>

#include "grid/task_map.h"

namespace hcpp::geo {

// Writes the preview atomically, as PNG (or JPEG for a .jpg name, see geo::checkPictureName);
// cells are drawn square, the longest side at most max_px. Throws InputError.
void writeTaskMapPreview(const std::string& path, const grid::TaskMap& map, int max_px = 1200);

}  // namespace hcpp::geo
