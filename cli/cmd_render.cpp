// `hcpp render MAP [--route route.json] -o fig.png`: a picture of a task map, optionally with a
// planned route over it, in the style of the paper's Figures 5-6.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <ostream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/option_checks.h"
#include "cli/task_map_loader.h"
#include "geo/export_legs.h"
#include "geo/render.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "grid/route.h"

namespace hcpp::cli {

namespace {

struct RenderCommandOptions {
  std::string map_path;
  std::string route_path;
  std::string output;
  std::string title;
  int max_cell_px = 40;
  int max_map_px = 1600;
  bool no_legend = false;
};

}  // namespace

CommandRunner registerRenderCommand(CLI::App& app) {
  auto options = std::make_shared<RenderCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Draw a task map, optionally with a route, as a PNG (or JPEG) picture");
  cmd->add_option("MAP", options->map_path, "Task map (.map or task-map GeoTIFF)")->required();
  cmd->add_option("--route", options->route_path, "route.json planned on MAP to draw over it");
  cmd->add_option("-o,--output", options->output, "Picture to write: .png, or .jpg for JPEG")
      ->required();
  cmd->add_option("--title", options->title, "First caption line (default: the file names)");
  cmd->add_option("--cell-px", options->max_cell_px, "Pixels per cell for small maps")
      ->capture_default_str()
      ->check(CLI::Range(2, 200));
  cmd->add_option("--max-px", options->max_map_px, "Longest side of the map area in pixels")
      ->capture_default_str()
      ->check(CLI::Range(50, 20000));
  cmd->add_flag("--no-legend", options->no_legend, "Leave out the legend");
  return [options](Terminal& terminal) {
    refuseToOverwrite(options->output, {options->map_path, options->route_path});
    asUsageError([&] { geo::checkPictureName(options->output, "-o"); });
    const grid::TaskMap map = loadTaskMap(options->map_path);
    geo::RenderOptions render_options;
    render_options.max_cell_px = options->max_cell_px;
    render_options.max_map_px = options->max_map_px;
    render_options.legend = !options->no_legend;
    const auto file_name = [](const std::string& path) {
      return std::filesystem::path(path).filename().string();
    };
    render_options.title =
        options->title.empty()
            ? file_name(options->map_path) +
                  (options->route_path.empty() ? "" : " + " + file_name(options->route_path))
            : options->title;
    geo::Picture picture;
    if (options->route_path.empty()) {
      picture = geo::renderTaskMap(map, render_options);
    } else {
      const grid::Route route = grid::readRouteFile(options->route_path);
      geo::checkRouteMatchesMap(map, route, options->route_path, options->map_path);
      picture = geo::renderRoute(map, route, render_options);
    }
    geo::writePicture(options->output, picture);
    terminal.out << options->output << ": " << picture.width << " x " << picture.height
                 << " px picture written\n";
    return kExitOk;
  };
}

}  // namespace hcpp::cli
