#include "grid/gdal_support.h"

namespace hcpp::grid {

std::string lastGdalMessage() {
  std::string message = CPLGetLastErrorMsg();
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return message.empty() ? "unknown GDAL error" : message;
}

}  // namespace hcpp::grid
