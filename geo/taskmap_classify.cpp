// Task map: thresholds and the merging of small patches.
#include "geo/taskmap_parts.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "grid/errors.h"

namespace hcpp::geo::taskmap_detail {

// Merges priority patches smaller than min_cells (8-connected) into the level most common on
// their border, or drops them to non-task when no priority cell touches them. Repeated because a
// merge can make a patch big enough or leave another one isolated.
int mergeSmallPatches(std::vector<std::uint8_t>& levels_of, int rows, int cols, int levels,
                      int min_cells) {
  int merged = 0;
  for (int pass = 0; pass < 8; ++pass) {
    bool changed = false;
    for (int level = 1; level <= levels; ++level) {
      cv::Mat mask(rows, cols, CV_8U);
      for (int i = 0; i < rows * cols; ++i) mask.data[i] = levels_of[i] == level ? 1 : 0;
      cv::Mat labels, stats, centroids;
      const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
      for (int id = 1; id < count; ++id) {
        if (stats.at<int>(id, cv::CC_STAT_AREA) >= min_cells) continue;
        const int left = stats.at<int>(id, cv::CC_STAT_LEFT);
        const int top = stats.at<int>(id, cv::CC_STAT_TOP);
        const int width = stats.at<int>(id, cv::CC_STAT_WIDTH);
        const int height = stats.at<int>(id, cv::CC_STAT_HEIGHT);
        std::vector<int> votes(levels + 1, 0);
        for (int r = std::max(0, top - 1); r < std::min(rows, top + height + 1); ++r) {
          for (int c = std::max(0, left - 1); c < std::min(cols, left + width + 1); ++c) {
            const int neighbour = levels_of[r * cols + c];
            if (neighbour == 0 || neighbour == level || labels.at<int>(r, c) == id) continue;
            // Only cells that touch the patch vote.
            bool touches = false;
            for (int dr = -1; dr <= 1 && !touches; ++dr) {
              for (int dc = -1; dc <= 1 && !touches; ++dc) {
                const int rr = r + dr, cc = c + dc;
                touches =
                    rr >= 0 && rr < rows && cc >= 0 && cc < cols && labels.at<int>(rr, cc) == id;
              }
            }
            if (touches) ++votes[neighbour];
          }
        }
        int best = 0;
        for (int k = 1; k <= levels; ++k) {
          // Ties go to the level closer to the patch's own, then to the higher priority.
          if (votes[k] > votes[best] || (best != 0 && votes[k] == votes[best] && votes[k] > 0 &&
                                         std::abs(k - level) < std::abs(best - level))) {
            best = k;
          }
        }
        for (int r = top; r < top + height; ++r) {
          for (int c = left; c < left + width; ++c) {
            if (labels.at<int>(r, c) == id)
              levels_of[r * cols + c] = static_cast<std::uint8_t>(best);
          }
        }
        ++merged;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return merged;
}

}  // namespace hcpp::geo::taskmap_detail
