// The task-map stage: options and work shared by `hcpp taskmap` and `hcpp run`.
#include "cli/taskmap_stage.h"

#include <gdal.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <ostream>
#include <tuple>
#include <type_traits>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/interrupt.h"
#include "cli/option_checks.h"
#include "cli/task_map_loader.h"
#include "cli/version.h"
#include "geo/render.h"
#include "geo/taskmap_builder.h"
#include "geo/taskmap_preview.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "grid/process_memory.h"
#include "grid/taskmap_geotiff.h"
#include "planner/settings.h"

namespace hcpp::cli {

namespace {

double parseNumber(const std::string& text, const std::string& option) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || std::isnan(v)) {
    throw InputError(option + " '" + text + "': give a number");
  }
  return v;
}

// A band option: FILE, FILE:BAND, or a bare band number of INPUT (a multi-band stack).
geo::BandSource bandOption(const std::string& text, const std::string& input,
                           const std::string& option) {
  if (text.empty()) return {};
  if (text.find_first_not_of("0123456789") == std::string::npos) {
    if (input.empty()) {
      throw InputError(option + " " + text + ": a bare band number needs INPUT (the stack)");
    }
    return {input, std::stoi(text)};
  }
  return geo::parseBandSource(text, option);
}

}  // namespace

std::string sl2pFolder(const TaskMapCliOptions& o) {
  if (!o.settings.sl2p_dir.empty()) return o.settings.sl2p_dir;
  const char* env = std::getenv("HCPP_SL2P_DIR");
  return env ? env : "";
}

geo::TaskMapOptions taskMapOptions(const TaskMapCliOptions& o) {
  const TaskMapSettings& s = o.settings;
  geo::TaskMapOptions options;
  options.input = o.input;
  options.band = s.band;
  options.index = geo::parseIndex(s.index);
  options.b4 = bandOption(o.b4, o.input, "--b4");
  options.b5 = bandOption(o.b5, o.input, "--b5");
  options.b6 = bandOption(o.b6, o.input, "--b6");
  options.b8 = bandOption(o.b8, o.input, "--b8");
  options.b8a = bandOption(o.b8a, o.input, "--b8a");
  options.b3 = bandOption(o.b3, o.input, "--b3");
  options.b7 = bandOption(o.b7, o.input, "--b7");
  options.b11 = bandOption(o.b11, o.input, "--b11");
  options.b12 = bandOption(o.b12, o.input, "--b12");
  options.scl = bandOption(o.scl, o.input, "--scl");
  options.sl2p_dir = sl2pFolder(o);
  if (s.ccc_domain != "invalid" && s.ccc_domain != "keep") {
    throw InputError("--ccc-domain '" + s.ccc_domain + "': give invalid or keep");
  }
  options.ccc_keep_out_of_domain = s.ccc_domain == "keep";
  if (!s.satellite.empty()) options.satellite = geo::parseSatellite(s.satellite, "--satellite");
  for (auto [text, field, option] :
       {std::tuple{&s.sun_zenith, &options.sun_zenith, "--sun-zenith"},
        std::tuple{&s.sun_azimuth, &options.sun_azimuth, "--sun-azimuth"},
        std::tuple{&s.view_zenith, &options.view_zenith, "--view-zenith"},
        std::tuple{&s.view_azimuth, &options.view_azimuth, "--view-azimuth"}}) {
    if (!text->empty()) *field = parseNumber(*text, option);
  }
  if (!s.nodata.empty()) options.nodata = parseNumber(s.nodata, "--nodata");
  if (!s.scale.empty()) {
    options.scale = parseNumber(s.scale, "--scale");
    if (*options.scale == 0 || !std::isfinite(*options.scale)) {
      throw InputError("--scale " + s.scale + ": must be a finite, non-zero factor (e.g. 0.004)");
    }
  }
  if (!s.offset.empty()) options.offset = parseNumber(s.offset, "--offset");
  // Not resolved (a caller that skipped resolveTaskMapSettings): the default UAV's swath.
  options.cell_size =
      s.cell_size == 0 && !o.cell_size_given ? planner::UavSettings{}.swath_m : s.cell_size;
  options.crs = s.crs;
  options.resampling = geo::parseResampling(s.resampling);
  options.aoi = o.aoi;
  options.levels = s.levels;
  if (!s.thresholds.empty()) {
    options.thresholds = geo::parseThresholds(s.thresholds, "--thresholds");
  }
  options.quantiles = s.quantiles;
  if (!s.floor.empty()) options.floor = parseNumber(s.floor, "--floor");
  options.invert = s.invert;
  options.min_valid = s.min_valid;
  options.min_patch_cells = s.min_patch_cells;
  options.obstacles = o.obstacles;
  options.obstacle_buffer = s.obstacle_buffer;
  options.station_files = o.station_files;
  for (const std::string& s : o.stations)
    options.stations.push_back(geo::parseLonLat(s, "--station"));
  if (!o.start.empty()) options.start = geo::parseLonLat(o.start, "--start");

  return options;
}

namespace {

// A flag that is also the setting taskmap.<field>: parsed into o.settings, and copied over the
// tree's value by resolveTaskMapSettings only when given.
template <class T>
CLI::Option* addSetting(CLI::App& cmd, TaskMapCliOptions& o, const std::string& name,
                        T TaskMapSettings::*field, const std::string& description) {
  CLI::Option* option = nullptr;
  if constexpr (std::is_same_v<T, bool>) {
    option = cmd.add_flag(name, o.settings.*field, description);
  } else {
    option = cmd.add_option(name, o.settings.*field, description);
  }
  o.flags_over_tree.push_back([option, field](const TaskMapSettings& flags, TaskMapSettings& tree) {
    if (option->count() > 0) tree.*field = flags.*field;
  });
  return option;
}

}  // namespace

void resolveTaskMapSettings(TaskMapCliOptions& o, TaskMapSettings& tree, double swath_m) {
  for (const auto& copy : o.flags_over_tree) copy(o.settings, tree);
  if (tree.cell_size == 0 && !o.cell_size_given) tree.cell_size = swath_m;
  o.settings = tree;
}

nlohmann::json taskMapSignature(const TaskMapCliOptions& o, const nlohmann::json& settings) {
  return {{"settings", settings},
          // Each file by the option it came from: the same file as --stations then --obstacles
          // is another task map.
          {"files",
           {{"input", o.input},
            {"aoi", o.aoi},
            {"obstacles", o.obstacles},
            {"station_files", o.station_files}}},
          // the files are among the inputs; FILE:BAND and bare band numbers are here
          {"band_options", {o.b3, o.b4, o.b5, o.b6, o.b7, o.b8, o.b8a, o.b11, o.b12, o.scl}},
          {"stations", o.stations},
          {"start", o.start},
          {"sl2p", sl2pFolder(o)}};  // $HCPP_SL2P_DIR may decide it
}

void addTaskMapOptions(CLI::App& cmd_ref, TaskMapCliOptions& o) {
  CLI::App* cmd = &cmd_ref;
  using S = TaskMapSettings;
  addSetting(*cmd, o, "--band", &S::band, "Band of INPUT holding CCC")->capture_default_str();
  addSetting(*cmd, o, "--index", &S::index,
             "Derive the value instead of reading CCC: cire (B8A/B5-1), ndre, ndvi, mtci, "
             "or ccc (canopy chlorophyll, ug/cm^2, by the SL2P network from L2A bands)");
  cmd->add_option("--b4", o.b4, "Sentinel-2 B4: FILE, FILE:BAND, or a band number of INPUT");
  cmd->add_option("--b5", o.b5, "Sentinel-2 B5 (red edge, 20 m)");
  cmd->add_option("--b6", o.b6, "Sentinel-2 B6 (red edge, 20 m)");
  cmd->add_option("--b8", o.b8, "Sentinel-2 B8 (NIR, 10 m)");
  cmd->add_option("--b8a", o.b8a, "Sentinel-2 B8A (narrow NIR, 20 m)");
  cmd->add_option("--b3", o.b3, "Sentinel-2 B3 (green), for --index ccc");
  cmd->add_option("--b7", o.b7, "Sentinel-2 B7 (red edge, 20 m), for --index ccc");
  cmd->add_option("--b11", o.b11, "Sentinel-2 B11 (SWIR, 20 m), for --index ccc");
  cmd->add_option("--b12", o.b12, "Sentinel-2 B12 (SWIR, 20 m), for --index ccc");
  cmd->add_option("--scl", o.scl,
                  "L2A scene classification (SCL): masks clouds, shadows, snow for --index ccc");
  addSetting(*cmd, o, "--sl2p", &S::sl2p_dir,
             "SL2P coefficient folder (S2A/ and S2B/LAI_Cab, e.g. SNAP's auxdata 3_0); "
             "default: the taskmap.sl2p_dir setting, else $HCPP_SL2P_DIR");
  addSetting(*cmd, o, "--ccc-domain", &S::ccc_domain,
             "Pixels outside the SL2P definition domain: invalid (no CCC) or keep (their "
             "value, counted, as the S2 Toolbox's output band)")
      ->capture_default_str();
  addSetting(*cmd, o, "--satellite", &S::satellite,
             "S2A or S2B, for --index ccc (default: the product's metadata or name)");
  addSetting(*cmd, o, "--sun-zenith", &S::sun_zenith,
             "Mean sun zenith angle, degrees (default: MTD_TL.xml)");
  addSetting(*cmd, o, "--sun-azimuth", &S::sun_azimuth, "Mean sun azimuth angle, degrees");
  addSetting(*cmd, o, "--view-zenith", &S::view_zenith,
             "Mean view (incidence) zenith angle, degrees");
  addSetting(*cmd, o, "--view-azimuth", &S::view_azimuth,
             "Mean view (incidence) azimuth angle, degrees");
  addSetting(*cmd, o, "--nodata", &S::nodata,
             "Nodata value overriding the file's (NaN/inf always are)");
  addSetting(*cmd, o, "--scale", &S::scale,
             "Physical value = stored x SCALE + OFFSET, overriding the band's scale tag "
             "(e.g. 0.004 for NDVI stored x250; 0.0001 for reflectance x10000)");
  addSetting(*cmd, o, "--offset", &S::offset, "Offset added after --scale (the band's offset tag)");
  addSetting(*cmd, o, "--cell-size", &S::cell_size,
             "Cell side in metres (default: the UAV's swath width uav.swath_m, 11 m)")
      ->check(positiveNumber())
      ->each([&o](const std::string&) { o.cell_size_given = true; });
  addSetting(*cmd, o, "--crs", &S::crs, "Task-map CRS: auto (UTM zone of the area) or EPSG:N")
      ->capture_default_str();
  addSetting(*cmd, o, "--resampling", &S::resampling, "average, bilinear or nearest")
      ->capture_default_str();
  cmd->add_option("--aoi", o.aoi, "Field boundary polygons (GeoJSON, shapefile, GPKG, KML)");
  addSetting(*cmd, o, "--levels", &S::levels, "Number of priority levels K (1-5)")
      ->check(CLI::Range(1, grid::kMaxLevels))
      ->capture_default_str();
  addSetting(*cmd, o, "--thresholds", &S::thresholds,
             "K+1 increasing values t0..tK: non-task floor, boundaries, cap (inf for none); "
             "default the paper's 100000,230000,410000,inf");
  addSetting(*cmd, o, "--quantiles", &S::quantiles,
             "Levels from equal-count quantiles of the cells above the floor");
  addSetting(*cmd, o, "--floor", &S::floor, "Non-task floor for --quantiles");
  addSetting(*cmd, o, "--invert", &S::invert, "Lowest values are level 1 (stressed crop first)");
  addSetting(*cmd, o, "--min-valid", &S::min_valid, "Share of valid pixels a cell needs")
      ->capture_default_str();
  addSetting(*cmd, o, "--min-patch-cells", &S::min_patch_cells,
             "Merge priority patches smaller than this (8-connected)");
  cmd->add_option("--obstacles", o.obstacles, "Obstacle vector file (repeatable)");
  addSetting(*cmd, o, "--obstacle-buffer", &S::obstacle_buffer, "Safety margin around obstacles, m")
      ->capture_default_str();
  cmd->add_option("--stations", o.station_files, "Charging-station points file (repeatable)");
  cmd->add_option("--station", o.stations, "Charging station LON,LAT in WGS84 (repeatable)");
  cmd->add_option("--start", o.start, "Start LON,LAT in WGS84 (default: the first station)");
}

std::vector<std::string> taskMapInputFiles(const TaskMapCliOptions& o) {
  const geo::TaskMapOptions options = taskMapOptions(o);
  std::vector<std::string> inputs = {o.input, o.aoi};
  for (const geo::BandSource* b :
       {&options.b4, &options.b5, &options.b6, &options.b8, &options.b8a, &options.b3, &options.b7,
        &options.b11, &options.b12, &options.scl}) {
    if (!b->path.empty()) inputs.push_back(b->path);
  }
  inputs.insert(inputs.end(), o.obstacles.begin(), o.obstacles.end());
  inputs.insert(inputs.end(), o.station_files.begin(), o.station_files.end());
  inputs.erase(std::remove(inputs.begin(), inputs.end(), std::string()), inputs.end());
  return inputs;
}

std::vector<std::string> taskMapSourceFiles(const TaskMapCliOptions& o) {
  return geo::taskMapSourceFiles(taskMapOptions(o));
}

grid::TaskMap runTaskMapStage(const TaskMapCliOptions& o, const TaskMapOutputs& out,
                              Terminal& terminal) {
  const geo::TaskMapOptions options = taskMapOptions(o);
  const std::vector<std::string> inputs = taskMapInputFiles(o);
  refuseToOverwrite(out.tif, inputs, "--output");
  checkOutputPath(out.tif, "--output");
  if (!grid::isGeoTiffPath(out.tif)) {
    throw CLI::ValidationError("--output " + out.tif +
                               ": the task map is a GeoTIFF; give a .tif path");
  }
  const std::string qml = grid::qmlPathFor(out.tif);
  if (out.qml) refuseToOverwrite(qml, inputs, "--output (its .qml)");
  if (!out.preview.empty()) {
    refuseToOverwrite(out.preview, inputs, "--preview");
    // Two outputs on one path: the second written would replace the first.
    for (const std::string& other : {out.tif, qml}) {
      std::error_code ec_a, ec_b;
      // Absolute first: weakly_canonical leaves a relative path none of which exists as it is.
      namespace fs = std::filesystem;
      const fs::path a = fs::weakly_canonical(fs::absolute(out.preview), ec_a);
      const fs::path b = fs::weakly_canonical(fs::absolute(other), ec_b);
      if (!ec_a && !ec_b && a == b) {
        throw InputError("--preview " + out.preview + ": is also the task map's output (" + other +
                         "); give the picture its own path");
      }
    }
    checkOutputPath(out.preview, "--preview");
    asUsageError([&] { geo::checkPictureName(out.preview, "--preview"); });
  }

  // GDAL-style progress ("0...10...20...") only where someone watches it, so scripted runs
  // and error messages stay one line.
  const bool show_progress = out.progress || ::isatty(STDERR_FILENO);
  int printed_tenths = -1;
  // Also how a Ctrl-C reaches the builder: it stops at its next progress report.
  geo::ProgressFn progress = [&terminal, &printed_tenths, show_progress](double fraction,
                                                                         const std::string&) {
    if (interruptFlag().load()) return false;
    if (!show_progress) return true;
    {
      const int tenths = static_cast<int>(fraction * 10.0 + 1e-9);
      while (printed_tenths < tenths) {
        ++printed_tenths;
        terminal.err << (printed_tenths == 0 ? "" : "...") << printed_tenths * 10;
      }
      terminal.err.flush();
      return true;
    }
  };
  // GDAL's block cache defaults to 5% of RAM; the warper streams the source through it once,
  // so a small cache costs no time and keeps the peak memory down. GDAL_CACHEMAX still wins.
  if (!std::getenv("GDAL_CACHEMAX")) GDALSetCacheMax64(std::int64_t{192} << 20);
  // The warper and the block cache allocate and free buffers of a few MB again and again.
  grid::keepFreedMemoryInHeap();
  grid::TaskMap map = [&] {
    try {
      return geo::buildTaskMap(options, progress);
    } catch (...) {
      if (printed_tenths >= 0) terminal.err << "\n";
      throw;
    }
  }();
  if (show_progress) terminal.err << " - done.\n";
  map.metadata()["created_by"] = std::string("hcpp ") + kVersion + " taskmap";
  if (interruptFlag().load()) throw InputError("interrupted: no task map written");

  grid::writeTaskMapGeoTiff(out.tif, map);
  if (out.qml) grid::writeTextAtomically(qml, grid::taskMapQml(map));
  if (!out.preview.empty()) geo::writeTaskMapPreview(out.preview, map);

  const grid::ClassCounts counts = map.counts();
  terminal.out << out.tif << ": " << map.rows() << " x " << map.cols() << " cells of "
               << map.geo().cell_size << " m in " << grid::crsShortName(map.geo().crs_wkt) << ", "
               << counts.task() << " task cells (";
  for (int k = 1; k <= map.levels(); ++k) {
    terminal.out << (k > 1 ? ", " : "") << "level " << k << ": " << counts.per_level[k - 1];
  }
  terminal.out << "), " << counts.obstacle << " obstacle, ";
  if (map.hasExplicitStations()) {
    terminal.out << map.stations().size() << " station(s)";
  } else {
    terminal.out << "no station (the home base below)";
  }
  terminal.out << "; thresholds " << map.metadata().at("thresholds") << "\n";
  terminal.out << "  levels: " << map.metadata()["threshold_method"] << "\n";
  if (map.metadata().count("ccc_pixels")) {
    auto& m = map.metadata();
    const double share = std::stod(m["ccc_invalid_share"]);
    const long long domain = std::stoll(m["ccc_invalid_out_of_range"]) +
                             std::stoll(m["ccc_invalid_outside_hull"]) +
                             std::stoll(m["ccc_kept_out_of_domain"]);
    const long long extreme =
        std::stoll(m["ccc_invalid_output_too_low"]) + std::stoll(m["ccc_invalid_output_too_high"]);
    char percent[32];
    std::snprintf(percent, sizeof percent, "%.1f", 100.0 * share);
    terminal.out << "  CCC (SL2P, " << m["satellite"] << "): " << m["ccc_pixels"] << " pixels "
                 << (m["ccc_pixels_counted"] == "inside the AOI" ? "in the AOI" : "in the bands")
                 << ", " << percent << " % invalid (" << domain << " outside the definition domain"
                 << (m["ccc_kept_out_of_domain"] != "0" ? ", kept (--ccc-domain keep)" : "") << ", "
                 << extreme << " outside the extreme cases, " << m["ccc_invalid_cloud_shadow"]
                 << " cloud/shadow by SCL, " << m["ccc_invalid_nodata"] << " no data)";
    if (m.count("ccc_min")) {
      terminal.out << "; " << m["ccc_min"] << " to " << m["ccc_max"] << " ug/cm^2, mean "
                   << m["ccc_mean"];
    }
    terminal.out << "\n";
  }
  if (map.metadata().count("warning")) {
    terminal.err << "hcpp: warning: " << map.metadata()["warning"] << "\n";
  }
  if (!map.hasExplicitStations()) {
    terminal.out << "  " << map.metadata()["start_source"] << ": row " << map.start().row
                 << ", col " << map.start().col
                 << "; batteries are swapped and the tank refilled there\n";
  }
  return map;
}

}  // namespace hcpp::cli
