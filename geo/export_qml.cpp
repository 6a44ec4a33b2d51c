// The QGIS layer styles written beside vector exports. QGIS styles are QGIS's own XML format,
// which neither GDAL nor any library here writes, so the documents are assembled by hand; they use
// only the stable parts of the format (categorized and single-symbol renderers of SimpleLine,
// SimpleMarker and SimpleFill symbols, with both the <Option> form of QGIS >= 3.26 and the <prop>
// form older versions read). QGIS refuses a style whose layerGeometryType differs from the
// layer's, so lines, points and polygons each get their own document.
#include <sstream>
#include <utility>
#include <vector>

#include "geo/export_writers.h"

namespace hcpp::geo::detail {

namespace {

using Properties = std::vector<std::pair<std::string, std::string>>;

struct Category {
  const char* value;
  const char* label;
  Properties properties;
};

// QGIS's layerGeometryType codes.
constexpr int kPointGeometry = 0;
constexpr int kLineGeometry = 1;
constexpr int kPolygonGeometry = 2;

void symbol(std::ostringstream& out, int name, const char* type, const char* layer_class,
            const Properties& properties) {
  out << "      <symbol type=\"" << type << "\" name=\"" << name
      << "\" alpha=\"1\" clip_to_extent=\"1\" force_rhr=\"0\">\n"
      << "        <layer class=\"" << layer_class << "\" enabled=\"1\" locked=\"0\" pass=\"0\">\n"
      << "          <Option type=\"Map\">\n";
  for (const auto& [key, value] : properties) {
    out << "            <Option name=\"" << key << "\" type=\"QString\" value=\"" << value
        << "\"/>\n";
  }
  out << "          </Option>\n";
  for (const auto& [key, value] : properties) {
    out << "          <prop k=\"" << key << "\" v=\"" << value << "\"/>\n";
  }
  out << "        </layer>\n      </symbol>\n";
}

const char* kHeader =
    "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n"
    "<qgis version=\"3.22.0\" styleCategories=\"Symbology\">\n";

std::string footer(int geometry_type) {
  return "  <layerGeometryType>" + std::to_string(geometry_type) +
         "</layerGeometryType>\n</qgis>\n";
}

// A categorized renderer on `attribute`, one symbol per category.
std::string categorizedStyle(const char* attribute, const char* type, const char* layer_class,
                             const std::vector<Category>& categories, int geometry_type) {
  std::ostringstream out;
  out << kHeader << "  <renderer-v2 type=\"categorizedSymbol\" attr=\"" << attribute
      << "\" symbollevels=\"0\" forceraster=\"0\" enableorderby=\"0\">\n"
      << "    <categories>\n";
  int index = 0;
  for (const Category& c : categories) {
    out << "      <category symbol=\"" << index++ << "\" value=\"" << c.value << "\" label=\""
        << c.label << "\" render=\"true\"/>\n";
  }
  out << "    </categories>\n    <symbols>\n";
  index = 0;
  for (const Category& c : categories) symbol(out, index++, type, layer_class, c.properties);
  out << "    </symbols>\n  </renderer-v2>\n" << footer(geometry_type);
  return out.str();
}

Properties line(const char* rgba, const char* width_mm, const char* pen_style) {
  return {{"line_color", rgba},      {"line_width", width_mm}, {"line_width_unit", "MM"},
          {"line_style", pen_style}, {"capstyle", "round"},    {"joinstyle", "round"}};
}

Properties marker(const char* shape, const char* rgba, const char* size_mm,
                  const char* outline_rgba = "35,35,35,255", const char* outline_mm = "0.3") {
  return {{"name", shape},
          {"color", rgba},
          {"outline_color", outline_rgba},
          {"outline_style", "solid"},
          {"outline_width", outline_mm},
          {"outline_width_unit", "MM"},
          {"size", size_mm},
          {"size_unit", "MM"}};
}

}  // namespace

std::string qgisRouteStyle() {
  // The paper's colours: yellow outbound, green after a recharge, red repeated cells; spraying
  // legs are drawn wide and solid, transit legs thin and dashed.
  const std::vector<Category> categories = {
      {"outbound_spray", "Outbound, spraying", line("255,215,0,255", "1.4", "solid")},
      {"outbound_transit", "Outbound, transit", line("255,215,0,255", "0.6", "dash")},
      {"after_recharge_spray", "After recharge, spraying", line("0,170,40,255", "1.4", "solid")},
      {"after_recharge_transit", "After recharge, transit", line("0,170,40,255", "0.6", "dash")},
      {"repeat_spray", "Repeated cells, spraying", line("230,0,0,255", "1.0", "solid")},
      {"repeat_transit", "Over sprayed cells, transit", line("230,0,0,255", "0.6", "dash")},
  };
  return categorizedStyle("style", "line", "SimpleLine", categories, kLineGeometry);
}

std::string qgisPointStyle() {
  // As in hcpp render and the KML: red stars for stations, green start, pink end. The star is
  // outlined in white, as it stands on the task map's red station cell, and the circles get
  // smaller in drawing order, so a route that starts and ends on a station shows all three.
  const std::vector<Category> categories = {
      {"station", "Charging station",
       marker("star", "220,30,30,255", "6.5", "255,255,255,255", "0.6")},
      {"start", "Start", marker("circle", "0,170,40,255", "3.2")},
      {"end", "End", marker("circle", "255,105,180,255", "2")},
  };
  return categorizedStyle("role", "marker", "SimpleMarker", categories, kPointGeometry);
}

std::string qgisFootprintStyle() {
  std::ostringstream out;
  out << kHeader
      << "  <renderer-v2 type=\"singleSymbol\" symbollevels=\"0\" forceraster=\"0\" "
         "enableorderby=\"0\">\n"
      << "    <symbols>\n";
  symbol(out, 0, "fill", "SimpleFill",
         {{"color", "49,130,189,85"},
          {"style", "solid"},
          {"outline_color", "49,130,189,255"},
          {"outline_style", "solid"},
          {"outline_width", "0.26"},
          {"outline_width_unit", "MM"}});
  out << "    </symbols>\n  </renderer-v2>\n" << footer(kPolygonGeometry);
  return out.str();
}

}  // namespace hcpp::geo::detail
