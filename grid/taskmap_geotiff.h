#pragma once
// Task maps as single-band UInt8 GeoTIFFs, the format `hcpp taskmap` writes and every planner
// command reads. The class codes, metadata keys and the QGIS style are documented in
// docs/formats.md ("Task-map GeoTIFF").
#include <cstdint>
#include <string>

#include "grid/task_map.h"

namespace hcpp::grid {

// Class codes in the GeoTIFF band. Stations and the start get codes of their own so a GIS shows
// them; for planning they are non-task cells.
inline constexpr std::uint8_t kTiffNonTask = 0;         // 1..5: priority level
inline constexpr std::uint8_t kTiffStation = 250;       // charging station
inline constexpr std::uint8_t kTiffStart = 251;         // start
inline constexpr std::uint8_t kTiffStartStation = 252;  // start on a charging station
inline constexpr std::uint8_t kTiffObstacle = 255;

inline constexpr const char* kTaskMapSchema = "hcpp-taskmap";
inline constexpr int kTaskMapSchemaVersion = 1;

// True for a path whose extension is .tif or .tiff (any case).
bool isGeoTiffPath(const std::string& path);

// Writes the map (which must be georeferenced) atomically: class codes, colour table, CRS,
// geotransform, and in the GDAL metadata of the file: levels, stations (in order), start, the
// exact CRS definition and every map.metadata() entry. Throws InputError.
void writeTaskMapGeoTiff(const std::string& path, const TaskMap& map);

// Reads a task-map GeoTIFF back into the TaskMap that was written (operator== and metadata).
// GeoTIFFs made elsewhere work too when they hold one Byte band of the codes above on a
// north-up grid of square cells. Throws InputError naming the file and what to do.
TaskMap readTaskMapGeoTiff(const std::string& path);

// A QGIS layer style (.qml) with the task map's palette and class names, so QGIS shows the
// GeoTIFF styled when the .qml sits beside it with the same base name.
std::string taskMapQml(const TaskMap& map);

// "field.tif" -> "field.qml".
std::string qmlPathFor(const std::string& tiff_path);

// Colour of a class code as 0xRRGGBB, the palette of the paper's Figure 2: dark blue obstacles,
// priority levels in progressively lighter blues, white non-task, red stations, green start.
std::uint32_t taskMapColour(std::uint8_t code, int levels);
// Human-readable class name, e.g. "priority I", "obstacle".
std::string taskMapClassName(std::uint8_t code);

}  // namespace hcpp::grid
