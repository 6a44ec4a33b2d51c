#include "grid/map_format.h"

#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include "grid/atomic_file.h"
#include "grid/errors.h"

namespace hcpp::grid {

namespace {

[[noreturn]] void fail(const std::string& source, int line, int col, const std::string& what) {
  std::string where = source + ":" + std::to_string(line);
  if (col > 0) where += ":" + std::to_string(col);
  throw InputError(where + ": " + what);
}

std::optional<double> parseNumber(const std::string& text) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

// Shortest text that reads back as the same double, so headers round-trip exactly.
std::string formatNumber(double value) {
  char buffer[400];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed);
  return std::string(buffer, ptr);
}

std::vector<std::string> splitWords(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string word; in >> word;) words.push_back(word);
  return words;
}

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

bool isHeaderLine(const std::string& line) { return !line.empty() && line[0] >= 'a' && line[0] <= 'z'; }

std::string describeChar(char c) {
  if (c == ' ') return "' ' (space)";
  if (c == '\t') return "'\\t' (tab)";
  return std::string("'") + c + "'";
}

struct GridRow {
  int line;
  std::string text;
};

}  // namespace

TaskMap parseMap(const std::string& text, const std::string& source) {
  GeoRef geo;
  std::optional<int> declared_levels;
  int levels_line = 0;
  std::vector<GridRow> rows;

  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  bool blank_after_grid = false;
  int blank_line = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) {
      if (!rows.empty()) {
        blank_after_grid = true;
        blank_line = line_number;
      }
      continue;
    }
    if (isHeaderLine(line)) {
      if (!rows.empty()) fail(source, line_number, 1, "header line after the grid rows; move it to the top");
      const std::vector<std::string> words = splitWords(line);
      const std::string& key = words[0];
      const std::string value = line.substr(key.size());
      if (key == "cell_size") {
        std::optional<double> size = words.size() == 2 ? parseNumber(words[1]) : std::nullopt;
        // Finite and below a UTM zone's width: anything else makes every distance meaningless.
        if (!size || !(*size > 0.0) || !(*size <= 1e6)) {
          fail(source, line_number, 0,
               "cell_size needs one positive number of metres, at most 1000000");
        }
        geo.cell_size = *size;
      } else if (key == "crs") {
        // The rest of the line, so a one-line WKT with spaces is accepted too.
        const std::string definition = trim(value);
        if (definition.empty()) fail(source, line_number, 0, "crs needs a value such as EPSG:32651");
        geo.crs_definition = definition;
        geo.crs_wkt = crsToWkt(definition, source + ":" + std::to_string(line_number));
      } else if (key == "origin") {
        std::optional<double> x = words.size() == 3 ? parseNumber(words[1]) : std::nullopt;
        std::optional<double> y = words.size() == 3 ? parseNumber(words[2]) : std::nullopt;
        // Finite: a NaN or infinite origin puts every cell nowhere and does not read back equal
        // (found by fuzzing the parseMap(formatMap(m)) == m round trip).
        // Bounded: no CRS has coordinates of 1e9 (metres or degrees), and a value like 1e300
        // only fails later, in a coordinate transform that quotes it with 300 digits.
        const auto plausible = [](double v) { return std::abs(v) <= 1e9; };
        if (!x || !y || !std::isfinite(*x) || !std::isfinite(*y) || !plausible(*x) ||
            !plausible(*y)) {
          fail(source, line_number, 0,
               "origin needs two numbers: X Y of the top-left corner, each within +-1e9");
        }
        geo.origin_x = *x;
        geo.origin_y = *y;
      } else if (key == "levels") {
        std::optional<double> k = words.size() == 2 ? parseNumber(words[1]) : std::nullopt;
        // The range first: casting 1e300 or NaN to int is undefined (found by fuzzing).
        if (!k || !(*k >= 1 && *k <= kMaxLevels) || *k != static_cast<int>(*k)) {
          fail(source, line_number, 0, "levels needs a whole number from 1 to " + std::to_string(kMaxLevels));
        }
        declared_levels = static_cast<int>(*k);
        levels_line = line_number;
      } else {
        fail(source, line_number, 1,
             "unknown header key '" + key + "' (known: cell_size, crs, origin, levels)");
      }
      continue;
    }
    if (blank_after_grid) fail(source, blank_line, 0, "blank line inside the grid; remove it");
    rows.push_back({line_number, line});
  }

  if (rows.empty()) fail(source, line_number, 0, "no grid rows; the map needs at least one row of cells");
  const int width = static_cast<int>(rows.front().text.size());
  int max_level = 0;
  for (const GridRow& row : rows) {
    if (static_cast<int>(row.text.size()) != width) {
      fail(source, row.line, 0,
           "row has " + std::to_string(row.text.size()) + " cells but the first row (line " +
               std::to_string(rows.front().line) + ") has " + std::to_string(width) +
               "; all rows must be the same length");
    }
    for (int col = 0; col < width; ++col) {
      const char c = row.text[col];
      if (c >= '1' && c <= '0' + kMaxLevels) {
        max_level = std::max(max_level, c - '0');
      } else if (c != '.' && c != '#' && c != 'C' && c != 'S' && c != 'B') {
        fail(source, row.line, col + 1,
             "unknown character " + describeChar(c) + "; use . 1-5 # C S B");
      }
    }
  }
  if (max_level == 0) fail(source, rows.front().line, 0, "no task cell; mark at least one cell 1-5");
  if (declared_levels && *declared_levels < max_level) {
    fail(source, levels_line, 0,
         "levels " + std::to_string(*declared_levels) + " but the grid uses level " +
             std::to_string(max_level));
  }

  TaskMap map(static_cast<int>(rows.size()), width, declared_levels.value_or(max_level));
  map.geo() = geo;
  std::optional<Cell> start;
  int start_line = 0;
  for (int r = 0; r < map.rows(); ++r) {
    for (int c = 0; c < width; ++c) {
      const char ch = rows[r].text[c];
      const Cell cell{r, c};
      if (ch >= '1' && ch <= '9') {
        map.set(cell, CellClass::priority(ch - '0'));
      } else if (ch == '#') {
        map.set(cell, CellClass::obstacle());
      } else if (ch == 'C' || ch == 'B') {
        map.addStation(cell);
      }
      if (ch == 'S' || ch == 'B') {
        if (start) {
          fail(source, rows[r].line, c + 1,
               "second start cell; the first is at line " + std::to_string(start_line) +
                   " column " + std::to_string(start->col + 1) + "; keep one S or B");
        }
        start = cell;
        start_line = rows[r].line;
      }
    }
  }
  if (!start) fail(source, rows.front().line, 0, "no start cell; mark one cell S (or B on a station)");
  map.setStart(*start);
  return map;
}

std::string formatMap(const TaskMap& map) {
  std::ostringstream out;
  const GeoRef& geo = map.geo();
  if (geo.cell_size != 1.0) out << "cell_size " << formatNumber(geo.cell_size) << "\n";
  if (geo.hasCrs()) {
    out << "crs " << (geo.crs_definition.empty() ? crsShortName(geo.crs_wkt) : geo.crs_definition)
        << "\n";
  }
  if (geo.origin_x != 0.0 || geo.origin_y != 0.0) {
    out << "origin " << formatNumber(geo.origin_x) << " " << formatNumber(geo.origin_y) << "\n";
  }
  const ClassCounts counts = map.counts();
  int max_level = 0;
  for (int k = 0; k < map.levels(); ++k) {
    if (counts.per_level[k] > 0) max_level = k + 1;
  }
  if (map.levels() != max_level) out << "levels " << map.levels() << "\n";
  for (int r = 0; r < map.rows(); ++r) {
    std::string row(map.cols(), '.');
    for (int c = 0; c < map.cols(); ++c) {
      const Cell cell{r, c};
      if (map.isObstacle(cell)) {
        row[c] = '#';
      } else if (map.isTask(cell)) {
        row[c] = static_cast<char>('0' + map.level(cell));
      } else if (cell == map.start()) {
        row[c] = map.isStation(cell) ? 'B' : 'S';
      } else if (map.isStation(cell)) {
        row[c] = 'C';
      }
    }
    out << row << "\n";
  }
  return out.str();
}

TaskMap readMapFile(const std::string& path) { return parseMap(readTextFile(path), path); }

void writeMapFile(const std::string& path, const TaskMap& map) {
  writeTextAtomically(path, formatMap(map));
}

}  // namespace hcpp::grid
