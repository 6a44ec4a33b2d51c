#include "geo/spray_footprint.h"

#include <gdal_alg.h>
#include <ogr_geometry.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

#include "geo/gdal_support.h"
#include "grid/errors.h"

namespace hcpp::geo {

namespace {

using detail::DatasetPtr;
using detail::lastGdalMessage;
using detail::QuietGdalErrors;

constexpr double kMaxSamples = 4e7;  // 160 MB: a Byte target, a Byte boundary, a UInt16 dose
constexpr double kPi = 3.14159265358979323846;

struct Vec {
  double x, y;
};

// A MEM dataset of one band over `data`, which it does not own.
DatasetPtr memoryBand(void* data, GDALDataType type, int width, int height,
                      const double transform[6]) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  DatasetPtr ds(mem->Create("", width, height, 0, type, nullptr));
  if (!ds) throw InputError("spray footprint: GDAL cannot make a raster in memory");
  char pointer[64];
  std::snprintf(pointer, sizeof pointer, "DATAPOINTER=%p", data);
  const char* options[] = {pointer, nullptr};
  ds->AddBand(type, const_cast<char**>(options));
  ds->SetGeoTransform(const_cast<double*>(transform));
  return ds;
}

void rasterise(GDALDataset& ds, std::vector<OGRGeometryH>& shapes, bool add,
               const std::string& what) {
  if (shapes.empty()) return;
  int band = 1;
  const std::vector<double> burn(shapes.size(), 1.0);
  const char* add_options[] = {"MERGE_ALG=ADD", nullptr};
  QuietGdalErrors quiet;
  if (GDALRasterizeGeometries(GDALDataset::ToHandle(&ds), 1, &band,
                              static_cast<int>(shapes.size()), shapes.data(), nullptr, nullptr,
                              burn.data(), add ? const_cast<char**>(add_options) : nullptr,
                              nullptr, nullptr) != CE_None) {
    throw InputError("spray footprint: cannot rasterise " + what + ": " + lastGdalMessage());
  }
}

std::unique_ptr<OGRPolygon> polygonOf(const std::vector<Vec>& corners) {
  auto ring = std::make_unique<OGRLinearRing>();
  for (const Vec& p : corners) ring->addPoint(p.x, p.y);
  ring->closeRings();
  auto polygon = std::make_unique<OGRPolygon>();
  polygon->addRingDirectly(ring.release());
  return polygon;
}

}  // namespace

std::optional<SprayFootprint> sprayFootprint(const grid::TaskMap& map,
                                             const std::vector<std::vector<GridPoint>>& spray_lines,
                                             double swath_cells,
                                             const std::vector<grid::Cell>& left_out) {
  const double cells = static_cast<double>(map.rows()) * map.cols();
  // Even, so that no sample centre lies on a cell's centre line or edge, where a pass's flat
  // end or two passes' shared side would count it twice or not at all.
  int sub = 10;
  while (sub > 2 && cells * sub * sub > kMaxSamples) sub -= 2;
  if (cells * sub * sub > kMaxSamples || map.taskCellCount() == 0) return std::nullopt;
  const int width = map.cols() * sub, height = map.rows() * sub;
  const std::size_t samples = static_cast<std::size_t>(width) * height;

  std::vector<std::uint8_t> target(samples, 0);
  const auto set_cell = [&](grid::Cell c, std::uint8_t value) {
    for (int sr = c.row * sub; sr < (c.row + 1) * sub; ++sr) {
      std::fill_n(target.begin() + static_cast<std::size_t>(sr) * width + c.col * sub, sub, value);
    }
  };
  for (int r = 0; r < map.rows(); ++r) {
    for (int c = 0; c < map.cols(); ++c) {
      if (map.isTask({r, c})) set_cell({r, c}, 1);
    }
  }
  for (const grid::Cell& c : left_out) {
    if (map.inBounds(c)) set_cell(c, 0);
  }
  const grid::GeoRef& geo = map.geo();
  const auto boundary = map.metadata().find(kBoundaryMetadataKey);
  const bool cut = boundary != map.metadata().end() && !boundary->second.empty();
  if (cut) {
    OGRGeometry* parsed = nullptr;
    if (OGRGeometryFactory::createFromWkt(boundary->second.c_str(), nullptr, &parsed) !=
            OGRERR_NONE ||
        !parsed) {
      throw InputError(std::string("task map metadata '") + kBoundaryMetadataKey +
                       "' is not WKT; rebuild the task map with hcpp taskmap");
    }
    const std::unique_ptr<OGRGeometry> field(parsed);
    std::vector<std::uint8_t> inside(samples, 0);
    const double crs_transform[6] = {geo.origin_x, geo.cell_size / sub, 0,
                                     geo.origin_y, 0, -geo.cell_size / sub};
    const DatasetPtr ds = memoryBand(inside.data(), GDT_Byte, width, height, crs_transform);
    std::vector<OGRGeometryH> shapes = {OGRGeometry::ToHandle(field.get())};
    rasterise(*ds, shapes, false, "the field boundary");
    for (std::size_t i = 0; i < samples; ++i) target[i] &= inside[i];
  }

  // The bars and wedges in sample coordinates: cell (r, c) spans [c, c + 1) x [r, r + 1)
  // times `sub`, so a grid point (row, col) is at ((col + 0.5) sub, (row + 0.5) sub).
  const double half = swath_cells * sub / 2;
  std::vector<std::unique_ptr<OGRPolygon>> shapes;
  for (const std::vector<GridPoint>& line : spray_lines) {
    std::vector<Vec> points;
    for (const GridPoint& p : line) {
      const Vec v{(p.col + 0.5) * sub, (p.row + 0.5) * sub};
      if (points.empty() || v.x != points.back().x || v.y != points.back().y) points.push_back(v);
    }
    std::vector<Vec> directions;
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const Vec a = points[i], b = points[i + 1];
      const double length = std::hypot(b.x - a.x, b.y - a.y);
      const Vec d{(b.x - a.x) / length, (b.y - a.y) / length};
      const Vec n{-d.y * half, d.x * half};
      shapes.push_back(polygonOf(
          {{a.x + n.x, a.y + n.y}, {b.x + n.x, b.y + n.y}, {b.x - n.x, b.y - n.y},
           {a.x - n.x, a.y - n.y}}));
      directions.push_back(d);
    }
    // At a bend the bar's end face and the next bar's start face leave a sector of the disc of
    // radius `half` round the vertex uncovered on the outer side: the pivot sweeps it. Its
    // edges are the faces' outer halves, which turn with the heading.
    for (std::size_t i = 1; i < directions.size(); ++i) {
      const Vec d1 = directions[i - 1], d2 = directions[i];
      const double cross = d1.x * d2.y - d1.y * d2.x;
      const double turn = std::atan2(cross, d1.x * d2.x + d1.y * d2.y);  // signed
      if (std::abs(turn) < 1e-9) continue;
      const double sense = turn >= 0 ? 1.0 : -1.0;
      // The outer side of the first bar: away from the side the heading turns towards.
      const double start = std::atan2(-sense * d1.x, sense * d1.y);
      const int arc_points = std::max(2, static_cast<int>(std::ceil(std::abs(turn) / (kPi / 32))));
      std::vector<Vec> sector = {points[i]};
      for (int k = 0; k <= arc_points; ++k) {
        const double angle = start + turn * k / arc_points;
        sector.push_back({points[i].x + half * std::cos(angle), points[i].y + half * std::sin(angle)});
      }
      shapes.push_back(polygonOf(sector));
    }
  }
  std::vector<std::uint16_t> dose(samples, 0);
  const double sample_transform[6] = {0, 1, 0, 0, 0, 1};
  const DatasetPtr ds = memoryBand(dose.data(), GDT_UInt16, width, height, sample_transform);
  std::vector<OGRGeometryH> handles;
  for (const auto& shape : shapes) handles.push_back(OGRGeometry::ToHandle(shape.get()));
  rasterise(*ds, handles, true, "the spray lines");

  std::size_t in_target = 0, dry = 0, twice = 0, outside = 0;
  for (std::size_t i = 0; i < samples; ++i) {
    if (target[i]) {
      ++in_target;
      dry += dose[i] == 0;
      twice += dose[i] >= 2;
    } else {
      outside += dose[i] > 0;
    }
  }
  if (in_target == 0) return std::nullopt;
  SprayFootprint f;
  const double sample_ha = std::pow(geo.cell_size / sub, 2) / 1e4;
  f.target_ha = in_target * sample_ha;
  f.unsprayed_share = static_cast<double>(dry) / in_target;
  f.twice_share = static_cast<double>(twice) / in_target;
  f.outside_ha = outside * sample_ha;
  f.samples_per_cell = sub;
  f.cut_to_boundary = cut;
  return f;
}

}  // namespace hcpp::geo
