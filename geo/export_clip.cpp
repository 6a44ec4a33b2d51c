// Spray legs clipped to the field boundary (geo/export_legs.h). GEOS, through OGR, does the
// geometry; what is ours is how a leg's attributes are shared between its pieces.
#include <ogr_geometry.h>

#include <algorithm>
#include <memory>
#include <utility>

#include "geo/export_legs.h"
#include "grid/errors.h"
#include "grid/gdal_support.h"

namespace hcpp::geo {

namespace {

constexpr double kMinPieceM = 0.01;

using Interval = std::pair<double, double>;  // distances along a line, in map units

struct PreparedDeleter {
  void operator()(OGRPreparedGeometry* g) const { OGRDestroyPreparedGeometry(g); }
};

std::unique_ptr<OGRGeometry> parseBoundary(const std::string& wkt) {
  OGRGeometry* parsed = nullptr;
  const char* text = wkt.c_str();
  if (OGRGeometryFactory::createFromWkt(&text, nullptr, &parsed) != OGRERR_NONE || !parsed) {
    throw InputError(std::string("task map metadata ") + kBoundaryMetadataKey +
                     ": not a WKT geometry; rebuild the task map with hcpp taskmap --aoi");
  }
  std::unique_ptr<OGRGeometry> boundary(parsed);
  const OGRwkbGeometryType type = wkbFlatten(boundary->getGeometryType());
  if (type != wkbPolygon && type != wkbMultiPolygon) {
    throw InputError(std::string("task map metadata ") + kBoundaryMetadataKey +
                     ": not a polygon; rebuild the task map with hcpp taskmap --aoi");
  }
  return boundary;
}

// Appends the stretches of `segment` (from a to b) inside `boundary`, as distances from a plus
// `offset`. Intersection pieces are points or lines; only lines carry spray.
void appendInside(const OGRLineString& segment, const OGRGeometry& boundary, double offset,
                  std::vector<Interval>& inside) {
  std::unique_ptr<OGRGeometry> cut(segment.Intersection(&boundary));
  if (!cut) return;
  std::vector<const OGRGeometry*> parts;
  if (OGR_GT_IsSubClassOf(wkbFlatten(cut->getGeometryType()), wkbGeometryCollection)) {
    for (const OGRGeometry* g : *cut->toGeometryCollection()) parts.push_back(g);
  } else {
    parts.push_back(cut.get());
  }
  OGRPoint a;
  segment.StartPoint(&a);
  for (const OGRGeometry* part : parts) {
    if (wkbFlatten(part->getGeometryType()) != wkbLineString) continue;
    const OGRLineString* piece = part->toLineString();
    if (piece->getNumPoints() < 2) continue;
    OGRPoint p, q;
    piece->StartPoint(&p);
    piece->EndPoint(&q);
    double from = a.Distance(&p), to = a.Distance(&q);
    if (from > to) std::swap(from, to);
    inside.push_back({offset + from, offset + to});
  }
}

// Sorted, merged stretches of `line` inside `boundary`, small gaps closed and slivers dropped.
// Segment by segment, so a leg crossing itself cannot confuse distances along it.
std::vector<Interval> insideStretches(const OGRLineString& line, const OGRGeometry& boundary) {
  std::vector<Interval> inside;
  double offset = 0;
  for (int i = 0; i + 1 < line.getNumPoints(); ++i) {
    OGRLineString segment;
    segment.addPoint(line.getX(i), line.getY(i));
    segment.addPoint(line.getX(i + 1), line.getY(i + 1));
    appendInside(segment, boundary, offset, inside);
    offset += segment.get_Length();
  }
  std::sort(inside.begin(), inside.end());
  std::vector<Interval> merged;
  for (const Interval& s : inside) {
    if (!merged.empty() && s.first <= merged.back().second + kMinPieceM) {
      merged.back().second = std::max(merged.back().second, s.second);
    } else {
      merged.push_back(s);
    }
  }
  merged.erase(std::remove_if(merged.begin(), merged.end(),
                              [](const Interval& s) { return s.second - s.first < kMinPieceM; }),
               merged.end());
  return merged;
}

GridPoint gridPoint(const grid::GeoRef& geo, double x, double y) {
  return {(geo.origin_y - y) / geo.cell_size - 0.5, (x - geo.origin_x) / geo.cell_size - 0.5};
}

}  // namespace

std::vector<RouteLeg> clipSprayToBoundary(const grid::TaskMap& map, const std::vector<RouteLeg>& legs,
                                          const std::string& boundary_wkt) {
  grid::QuietGdalErrors quiet;  // GEOS notices about the polygon are not the user's concern here
  const std::unique_ptr<OGRGeometry> boundary = parseBoundary(boundary_wkt);
  const std::unique_ptr<OGRPreparedGeometry, PreparedDeleter> prepared(
      OGRCreatePreparedGeometry(boundary.get()));
  const grid::GeoRef& geo = map.geo();
  std::vector<RouteLeg> clipped;
  clipped.reserve(legs.size());
  for (const RouteLeg& leg : legs) {
    if (!leg.spray || leg.vertices.size() < 2) {
      clipped.push_back(leg);
      continue;
    }
    OGRLineString line;
    for (GridPoint p : leg.vertices) {
      const grid::PointXY xy = mapPoint(geo, p);
      line.addPoint(xy.x, xy.y);
    }
    if (prepared && OGRPreparedGeometryContains(prepared.get(), OGRGeometry::ToHandle(&line))) {
      clipped.push_back(leg);
      continue;
    }
    const double total = line.get_Length();
    const std::vector<Interval> inside = insideStretches(line, *boundary);
    if (inside.size() == 1 && inside[0].first <= kMinPieceM &&
        inside[0].second >= total - kMinPieceM) {
      clipped.push_back(leg);
      continue;
    }
    // The pieces in flying order: gaps outside, stretches inside.
    std::vector<std::pair<Interval, bool>> pieces;
    double at = 0;
    for (const Interval& s : inside) {
      if (s.first - at >= kMinPieceM) pieces.push_back({{at, s.first}, false});
      pieces.push_back({{pieces.empty() ? 0.0 : std::max(at, s.first), s.second}, true});
      at = s.second;
    }
    if (total - at >= kMinPieceM || pieces.empty()) {
      pieces.push_back({{at, total}, false});
    } else {
      pieces.back().first.second = total;
    }
    pieces.front().first.first = 0;
    std::size_t owner = 0;  // the piece that keeps the leg's moves
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      if (pieces[i].second) {
        owner = i;
        break;
      }
    }
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      const auto [from, to] = pieces[i].first;
      RouteLeg piece = leg;
      piece.spray = pieces[i].second;
      piece.level = piece.spray ? leg.level : 0;
      if (i != owner) piece.step_count = piece.covered = piece.repeats = 0;
      if (i + 1 != pieces.size()) piece.recharges = 0;
      const double share = total > 0 ? (to - from) / total : 0;
      piece.length_m = leg.length_m * share;
      piece.energy = leg.energy * share;
      const double span = leg.end_s - leg.start_s;
      piece.start_s = leg.start_s + span * (total > 0 ? from / total : 0);
      piece.end_s = leg.start_s + span * (total > 0 ? to / total : 0);
      piece.vertices.clear();
      const std::unique_ptr<OGRLineString> sub(line.getSubLine(from, to, FALSE));
      if (sub && sub->getNumPoints() >= 2) {
        for (int k = 0; k < sub->getNumPoints(); ++k) {
          piece.vertices.push_back(gridPoint(geo, sub->getX(k), sub->getY(k)));
        }
      } else {
        OGRPoint p, q;
        line.Value(from, &p);
        line.Value(to, &q);
        piece.vertices = {gridPoint(geo, p.getX(), p.getY()), gridPoint(geo, q.getX(), q.getY())};
      }
      // Pieces join exactly, so the flown line stays continuous from leg to leg.
      if (i == 0) piece.vertices.front() = leg.vertices.front();
      if (i + 1 == pieces.size()) piece.vertices.back() = leg.vertices.back();
      if (i > 0) piece.vertices.front() = clipped.back().vertices.back();
      clipped.push_back(std::move(piece));
    }
  }
  return clipped;
}

std::vector<RouteLeg> exportLegs(const grid::TaskMap& map, const grid::Route& route,
                                 double speed_m_s, bool simplify, bool clip,
                                 const std::vector<double>& step_seconds) {
  std::vector<RouteLeg> legs = splitRouteIntoLegs(map, route, speed_m_s, simplify, step_seconds);
  const auto boundary = map.metadata().find(kBoundaryMetadataKey);
  if (!clip || boundary == map.metadata().end() || boundary->second.empty()) return legs;
  return clipSprayToBoundary(map, legs, boundary->second);
}

}  // namespace hcpp::geo
