// KML written by hcpp itself from the features the OGR export code built in a Memory dataset.
//
// Why not GDAL's drivers: LIBKML (GDAL < 3.9.1, Debian 12 has 3.6.2) rebuilds the whole
// serialised document once for every <SimpleData> element when it closes the file
// (OGRLIBKMLRemoveSpaces, GDAL issue #10138), which is quadratic: 303 s for a 3 170-leg route.
// The write-only KML driver streams, but it cannot write shared <Style> elements, <styleUrl>
// or icons, which the paper's colours and the station stars need. The layout below is the one
// LIBKML writes (styles and schemas in the root Document, one Document per layer), so readers
// see the same layers and fields as before.
#include <cpl_conv.h>
#include <ogr_api.h>
#include <ogr_feature.h>
#include <ogrsf_frmts.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "geo/export_writers.h"
#include "grid/errors.h"

namespace hcpp::geo::detail {

namespace {

std::string escapeXml(const char* text) {
  std::string out;
  for (const char* p = text; *p; ++p) {
    switch (*p) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += *p;
    }
  }
  return out;
}

// KML colours are aabbggrr.
std::string kmlColour(unsigned rgb, unsigned alpha) {
  char text[9];
  std::snprintf(text, sizeof text, "%02x%02x%02x%02x", alpha & 0xFF, rgb & 0xFF, (rgb >> 8) & 0xFF,
                (rgb >> 16) & 0xFF);
  return text;
}

std::string lineStyle(const char* id, unsigned rgb, int width) {
  return std::string("    <Style id=\"") + id + "\">\n      <LineStyle>\n        <color>" +
         kmlColour(rgb, 0xFF) + "</color>\n        <width>" + std::to_string(width) +
         "</width>\n      </LineStyle>\n    </Style>\n";
}

std::string iconStyle(const char* id, unsigned rgb, const char* scale, const char* icon) {
  return std::string("    <Style id=\"") + id + "\">\n      <IconStyle>\n        <color>" +
         kmlColour(rgb, 0xFF) + "</color>\n        <scale>" + scale +
         "</scale>\n        <Icon>\n          <href>http://maps.google.com/mapfiles/kml/shapes/" +
         icon + "</href>\n        </Icon>\n      </IconStyle>\n    </Style>\n";
}

// The paper's colours (yellow outbound, green after a recharge, red repeats; wide where
// spraying), the station star, the start and end circles and the footprint fill; the features'
// style strings ("@outbound_spray") name these ids.
std::string styles() {
  std::string xml;
  const struct {
    const char* colour_class;
    unsigned rgb;
  } kLines[] = {{"outbound", 0xFFD700}, {"after_recharge", 0x00AA28}, {"repeat", 0xE60000}};
  for (const auto& line : kLines) {
    xml += lineStyle((std::string(line.colour_class) + "_spray").c_str(), line.rgb, 5);
    xml += lineStyle((std::string(line.colour_class) + "_transit").c_str(), line.rgb, 2);
  }
  xml += iconStyle("station", 0xDC1E1E, "1.3", "star.png");
  xml += iconStyle("start", 0x00AA28, "1.2", "placemark_circle.png");
  xml += iconStyle("end", 0xFF69B4, "1.2", "placemark_circle.png");
  xml += "    <Style id=\"footprint\">\n      <LineStyle>\n        <color>" +
         kmlColour(0x3182BD, 0xFF) +
         "</color>\n        <width>1</width>\n      </LineStyle>\n      <PolyStyle>\n"
         "        <color>" +
         kmlColour(0x3182BD, 0x55) + "</color>\n      </PolyStyle>\n    </Style>\n";
  return xml;
}

// The feature's `name` field becomes the placemark's <name>, not a schema field.
bool isNameField(const OGRFieldDefn& field) {
  return std::string(field.GetNameRef()) == "name";
}

const char* schemaType(const OGRFieldDefn& field) {
  switch (field.GetType()) {
    case OFTInteger:
      return field.GetSubType() == OFSTBoolean ? "bool" : "int";
    case OFTReal:
      return "double";
    default:
      return "string";
  }
}

std::string schema(OGRLayer& layer) {
  const std::string name = escapeXml(layer.GetName());
  std::string xml = "    <Schema name=\"" + name + "\" id=\"" + name + ".schema\">\n";
  OGRFeatureDefn* defn = layer.GetLayerDefn();
  for (int i = 0; i < defn->GetFieldCount(); ++i) {
    const OGRFieldDefn& field = *defn->GetFieldDefn(i);
    if (isNameField(field)) continue;
    xml += std::string("      <SimpleField name=\"") + field.GetNameRef() + "\" type=\"" +
           schemaType(field) + "\"/>\n";
  }
  return xml + "    </Schema>\n";
}

std::string placemark(OGRLayer& layer, OGRFeature& feature, long index, const std::string& output) {
  const std::string layer_name = escapeXml(layer.GetName());
  std::string xml =
      "      <Placemark id=\"" + layer_name + "." + std::to_string(index + 1) + "\">\n";
  OGRFeatureDefn* defn = layer.GetLayerDefn();
  const int name_index = defn->GetFieldIndex("name");
  if (name_index >= 0 && feature.IsFieldSetAndNotNull(name_index)) {
    xml += "        <name>" + escapeXml(feature.GetFieldAsString(name_index)) + "</name>\n";
  }
  const char* style = feature.GetStyleString();
  if (style && style[0] == '@') {
    xml += "        <styleUrl>#" + escapeXml(style + 1) + "</styleUrl>\n";
  }
  xml +=
      "        <ExtendedData>\n          <SchemaData schemaUrl=\"#" + layer_name + ".schema\">\n";
  for (int i = 0; i < defn->GetFieldCount(); ++i) {
    const OGRFieldDefn& field = *defn->GetFieldDefn(i);
    if (isNameField(field) || !feature.IsFieldSetAndNotNull(i)) continue;
    xml += std::string("            <SimpleData name=\"") + field.GetNameRef() + "\">" +
           escapeXml(feature.GetFieldAsString(i)) + "</SimpleData>\n";
  }
  xml += "          </SchemaData>\n        </ExtendedData>\n";
  if (const OGRGeometry* geometry = feature.GetGeometryRef()) {
    char* kml =
        OGR_G_ExportToKML(OGRGeometry::ToHandle(const_cast<OGRGeometry*>(geometry)), nullptr);
    if (!kml) throw InputError(output + ": GDAL could not write a geometry as KML");
    xml += std::string("        ") + kml + "\n";
    CPLFree(kml);
  }
  return xml + "      </Placemark>\n";
}

}  // namespace

void writeKmlDocument(GDALDataset& source, const std::string& path, const std::string& output) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(output + ": could not create the KML file");
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n"
         "  <Document id=\"root_doc\">\n"
      << styles();
  for (int i = 0; i < source.GetLayerCount(); ++i) out << schema(*source.GetLayer(i));
  for (int i = 0; i < source.GetLayerCount(); ++i) {
    OGRLayer& layer = *source.GetLayer(i);
    const std::string name = escapeXml(layer.GetName());
    out << "    <Document id=\"" << name << "\">\n      <name>" << name << "</name>\n";
    layer.ResetReading();
    long index = 0;
    while (OGRFeature* raw = layer.GetNextFeature()) {
      const std::unique_ptr<OGRFeature> feature(raw);
      out << placemark(layer, *feature, index++, output);
    }
    out << "    </Document>\n";
  }
  out << "  </Document>\n</kml>\n";
  out.close();
  if (!out) throw InputError(output + ": could not write the KML file");
}

}  // namespace hcpp::geo::detail
