// The QGIS layer style written beside vector exports. QGIS styles are QGIS's own XML format,
// which neither GDAL nor any library here writes, so the document is assembled by hand; it uses
// only the stable parts of the format (a categorized renderer of SimpleLine symbols, with both the
// <Option> form of QGIS >= 3.26 and the <prop> form older versions read).
#include <sstream>

#include "geo/export_writers.h"

namespace hcpp::geo::detail {

namespace {

struct Category {
  const char* value;
  const char* label;
  const char* rgba;
  const char* width_mm;
  const char* pen_style;
};

// The paper's colours: yellow outbound, green after a recharge, red repeated cells; spraying legs
// are drawn wide and solid, transit legs thin and dashed.
const Category kCategories[] = {
    {"outbound_spray", "Outbound, spraying", "255,215,0,255", "1.4", "solid"},
    {"outbound_transit", "Outbound, transit", "255,215,0,255", "0.6", "dash"},
    {"after_recharge_spray", "After recharge, spraying", "0,170,40,255", "1.4", "solid"},
    {"after_recharge_transit", "After recharge, transit", "0,170,40,255", "0.6", "dash"},
    {"repeat_spray", "Repeated cells", "230,0,0,255", "1.0", "solid"},
    {"repeat_transit", "Repeated cells", "230,0,0,255", "1.0", "solid"},
};

void option(std::ostringstream& out, const char* name, const std::string& value) {
  out << "            <Option name=\"" << name << "\" type=\"QString\" value=\"" << value
      << "\"/>\n";
}

void prop(std::ostringstream& out, const char* name, const std::string& value) {
  out << "          <prop k=\"" << name << "\" v=\"" << value << "\"/>\n";
}

}  // namespace

std::string qgisRouteStyle() {
  std::ostringstream out;
  out << "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n"
      << "<qgis version=\"3.22.0\" styleCategories=\"Symbology\">\n"
      << "  <renderer-v2 type=\"categorizedSymbol\" attr=\"style\" symbollevels=\"0\" "
         "forceraster=\"0\" enableorderby=\"0\">\n"
      << "    <categories>\n";
  int index = 0;
  for (const Category& c : kCategories) {
    out << "      <category symbol=\"" << index++ << "\" value=\"" << c.value << "\" label=\""
        << c.label << "\" render=\"true\"/>\n";
  }
  out << "    </categories>\n    <symbols>\n";
  index = 0;
  for (const Category& c : kCategories) {
    out << "      <symbol type=\"line\" name=\"" << index++
        << "\" alpha=\"1\" clip_to_extent=\"1\" force_rhr=\"0\">\n"
        << "        <layer class=\"SimpleLine\" enabled=\"1\" locked=\"0\" pass=\"0\">\n"
        << "          <Option type=\"Map\">\n";
    option(out, "line_color", c.rgba);
    option(out, "line_width", c.width_mm);
    option(out, "line_width_unit", "MM");
    option(out, "line_style", c.pen_style);
    option(out, "capstyle", "round");
    option(out, "joinstyle", "round");
    out << "          </Option>\n";
    prop(out, "line_color", c.rgba);
    prop(out, "line_width", c.width_mm);
    prop(out, "line_width_unit", "MM");
    prop(out, "line_style", c.pen_style);
    prop(out, "capstyle", "round");
    prop(out, "joinstyle", "round");
    out << "        </layer>\n      </symbol>\n";
  }
  out << "    </symbols>\n  </renderer-v2>\n  <layerGeometryType>1</layerGeometryType>\n"
      << "</qgis>\n";
  return out.str();
}

}  // namespace hcpp::geo::detail
