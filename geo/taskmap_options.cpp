// Task map: the option parsers and names of geo/taskmap_builder.h.
#include "geo/taskmap_parts.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "grid/errors.h"

namespace hcpp::geo {

using taskmap_detail::kInf;

namespace taskmap_detail {

// Here, not beside the classifier, so the settings fuzzer links the option checks without
// OpenCV or GDAL.
std::string number(double v, int precision) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream out;
  out.precision(precision);
  out << v;
  return out.str();
}

std::string joinNumbers(const std::vector<double>& values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? "," : "") + number(values[i]);
  return out;
}

void checkThresholds(const std::vector<double>& t, int levels, const std::string& option) {
  if (static_cast<int>(t.size()) != levels + 1) {
    throw InputError(option + ": " + std::to_string(t.size()) + " values given for " +
                     std::to_string(levels) + " levels; give " + std::to_string(levels + 1) +
                     " strictly increasing values (the non-task floor, the level boundaries, "
                     "the upper cap or inf)");
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (std::isnan(t[i]) || (i > 0 && !(t[i] > t[i - 1]))) {
      throw InputError(option + ": values " + joinNumbers(t) +
                       " are not strictly increasing; give them from the non-task floor up");
    }
  }
}

}  // namespace taskmap_detail

std::vector<double> paperThresholds() {
  return {100000.0, 230000.0, 410000.0, kInf};
}

const char* indexName(ChlorophyllIndex index) {
  switch (index) {
    case ChlorophyllIndex::None:
      return "none";
    case ChlorophyllIndex::CIRedEdge:
      return "cire";
    case ChlorophyllIndex::NDRE:
      return "ndre";
    case ChlorophyllIndex::NDVI:
      return "ndvi";
    case ChlorophyllIndex::MTCI:
      return "mtci";
    case ChlorophyllIndex::CCC:
      return "ccc";
  }
  return "none";
}

ChlorophyllIndex parseIndex(const std::string& name) {
  for (ChlorophyllIndex i :
       {ChlorophyllIndex::None, ChlorophyllIndex::CIRedEdge, ChlorophyllIndex::NDRE,
        ChlorophyllIndex::NDVI, ChlorophyllIndex::MTCI, ChlorophyllIndex::CCC}) {
    if (name == indexName(i)) return i;
  }
  throw InputError("--index '" + name + "' is not known; use cire, ndre, ndvi, mtci or ccc");
}

const char* resamplingName(Resampling resampling) {
  switch (resampling) {
    case Resampling::Average:
      return "average";
    case Resampling::Bilinear:
      return "bilinear";
    case Resampling::Nearest:
      return "nearest";
  }
  return "average";
}

Resampling parseResampling(const std::string& name) {
  if (name == "average") return Resampling::Average;
  if (name == "bilinear") return Resampling::Bilinear;
  if (name == "nearest") return Resampling::Nearest;
  throw InputError("--resampling '" + name + "' is not known; use average, bilinear or nearest");
}

BandSource parseBandSource(const std::string& text, const std::string& option) {
  BandSource source{text, 1};
  const std::size_t colon = text.rfind(':');
  if (colon != std::string::npos && colon + 1 < text.size() &&
      text.find_first_not_of("0123456789", colon + 1) == std::string::npos) {
    source.path = text.substr(0, colon);
    source.band = std::stoi(text.substr(colon + 1));
  }
  if (source.path.empty()) {
    throw InputError(option + " '" + text + "': give a raster file or FILE:BAND");
  }
  return source;
}

LonLat parseLonLat(const std::string& text, const std::string& option) {
  LonLat p;
  char comma = 0;
  std::istringstream in(text);
  if (!(in >> p.lon >> comma >> p.lat) || comma != ',' || !(in >> std::ws).eof() ||
      std::abs(p.lon) > 180 || std::abs(p.lat) > 90) {
    // A latitude above 90 that would be a fine longitude is a LAT,LON pair.
    const bool swapped = std::abs(p.lat) > 90 && std::abs(p.lat) <= 180 && std::abs(p.lon) <= 90;
    throw InputError(option + " '" + text +
                     "': give WGS84 longitude,latitude in degrees, e.g. 125.35,43.88" +
                     (swapped ? " (this looks like LAT,LON: give LONGITUDE,LATITUDE)" : ""));
  }
  return p;
}

std::vector<double> parseThresholds(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || std::isnan(v)) {
      throw InputError(option + " '" + text + "': '" + item +
                       "' is not a number; give comma-separated values such as "
                       "100000,230000,410000,inf");
    }
    values.push_back(v);
  }
  return values;
}

std::vector<double> parseThresholdsForLevels(const std::string& text, int levels,
                                             const std::string& option) {
  std::vector<double> values = parseThresholds(text, option);
  taskmap_detail::checkThresholds(values, levels, option);
  return values;
}

int utmEpsgFor(double lon, double lat) {
  const int zone = std::clamp(static_cast<int>(std::floor((lon + 180.0) / 6.0)) + 1, 1, 60);
  return (lat >= 0 ? 32600 : 32700) + zone;
}

}  // namespace hcpp::geo
