#include "geo/s2_product.h"

#include <cpl_minixml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <regex>
#include <vector>

#include "geo/gdal_support.h"
#include "grid/errors.h"

namespace hcpp::geo {

namespace fs = std::filesystem;

namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

// band_id in the product metadata: 0 = B1 ... 7 = B8, 8 = B8A, 9 = B9, 10 = B10, 11 = B11, 12 =
// B12.
const char* const kBandIds[] = {"B01", "B02", "B03", "B04", "B05", "B06", "B07",
                                "B08", "B8A", "B09", "B10", "B11", "B12"};

struct XmlDeleter {
  void operator()(CPLXMLNode* node) const { CPLDestroyXMLNode(node); }
};
using XmlPtr = std::unique_ptr<CPLXMLNode, XmlDeleter>;

// The parsed file, and its document element (the parser returns the <?xml?> declaration first,
// with the document as its sibling, and searches only go down).
struct Xml {
  XmlPtr doc;
  CPLXMLNode* top = nullptr;
};

Xml parseXml(const std::string& path) {
  detail::QuietGdalErrors quiet;
  XmlPtr root(CPLParseXMLFile(path.c_str()));
  if (!root) {
    throw InputError(path + ": not readable XML (" + detail::lastGdalMessage() +
                     "); check the product is complete, or give the angles and --satellite as "
                     "options");
  }
  // The products prefix their top elements (n1:General_Info); the names are what matter.
  CPLStripXMLNamespace(root.get(), nullptr, TRUE);
  Xml xml;
  xml.top = root.get();
  for (CPLXMLNode* n = root.get(); n; n = n->psNext) {
    if (n->eType == CXT_Element && n->pszValue[0] != '?') xml.top = n;
  }
  xml.doc = std::move(root);
  return xml;
}

// Every element named `name` below `node`, depth first.
void collect(CPLXMLNode* node, const char* name, std::vector<CPLXMLNode*>& out) {
  for (CPLXMLNode* child = node ? node->psChild : nullptr; child; child = child->psNext) {
    if (child->eType != CXT_Element) continue;
    if (EQUAL(child->pszValue, name)) out.push_back(child);
    collect(child, name, out);
  }
}

std::optional<double> number(const CPLXMLNode* node, const char* path) {
  const char* text = CPLGetXMLValue(node, path, nullptr);
  if (!text) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<int> bandIdOf(const CPLXMLNode* node) {
  const char* id = CPLGetXMLValue(node, "band_id", CPLGetXMLValue(node, "bandId", nullptr));
  if (!id) return std::nullopt;
  const int v = std::atoi(id);
  if (v < 0 || v > 12) return std::nullopt;
  return v;
}

void readProduct(const std::string& path, S2Metadata& meta) {
  const Xml xml = parseXml(path);
  CPLXMLNode* root = xml.top;
  const char* spacecraft = CPLGetXMLValue(CPLSearchXMLNode(root, "SPACECRAFT_NAME"), "", nullptr);
  if (spacecraft) {
    try {
      meta.satellite = parseSatellite(spacecraft, path);
    } catch (const InputError&) {
      // S2C and later have no SL2P coefficients; --satellite decides then.
    }
  }
  if (const char* b = CPLGetXMLValue(CPLSearchXMLNode(root, "PROCESSING_BASELINE"), "", nullptr)) {
    meta.baseline = b;
  }
  // L2A: BOA_QUANTIFICATION_VALUE; an L1C product would say QUANTIFICATION_VALUE.
  for (const char* name : {"BOA_QUANTIFICATION_VALUE", "QUANTIFICATION_VALUE"}) {
    if (meta.quantification) break;
    if (CPLXMLNode* node = CPLSearchXMLNode(root, name)) meta.quantification = number(node, "");
  }
  std::vector<CPLXMLNode*> offsets;
  collect(root, "BOA_ADD_OFFSET", offsets);
  for (CPLXMLNode* node : offsets) {
    const std::optional<int> id = bandIdOf(node);
    const std::optional<double> v = number(node, "");
    if (id && v) meta.boa_offset[kBandIds[*id]] = *v;
  }
}

// Mean of angles in degrees on the circle (azimuths near north average to north, not south).
double circularMean(const std::vector<double>& degrees) {
  double s = 0, c = 0;
  for (double d : degrees) s += std::sin(d * kDegree), c += std::cos(d * kDegree);
  const double mean = std::atan2(s, c) / kDegree;
  return mean < 0 ? mean + 360 : mean;
}

void readTile(const std::string& path, S2Metadata& meta) {
  const Xml xml = parseXml(path);
  CPLXMLNode* root = xml.top;
  CPLXMLNode* sun = CPLSearchXMLNode(root, "Mean_Sun_Angle");
  std::vector<CPLXMLNode*> views;
  collect(root, "Mean_Viewing_Incidence_Angle", views);
  const std::optional<double> sun_zenith = number(sun, "ZENITH_ANGLE");
  const std::optional<double> sun_azimuth = number(sun, "AZIMUTH_ANGLE");
  // The view angles differ a little between bands (and detectors); the network takes one pair,
  // so the mean over the listed bands.
  std::vector<double> zeniths, azimuths;
  for (CPLXMLNode* v : views) {
    const std::optional<double> z = number(v, "ZENITH_ANGLE");
    const std::optional<double> a = number(v, "AZIMUTH_ANGLE");
    if (z && a) zeniths.push_back(*z), azimuths.push_back(*a);
  }
  if (!sun_zenith || !sun_azimuth || zeniths.empty()) return;
  ViewSunAngles angles;
  angles.sun_zenith = *sun_zenith;
  angles.sun_azimuth = *sun_azimuth;
  double sum = 0;
  for (double z : zeniths) sum += z;
  angles.view_zenith = sum / zeniths.size();
  angles.view_azimuth = circularMean(azimuths);
  meta.angles = angles;
}

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool isDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// The granule folders (GRANULE/<tile>) of a product folder.
std::vector<fs::path> granules(const fs::path& product) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!isDirectory(product / "GRANULE")) return out;
  for (const auto& entry : fs::directory_iterator(product / "GRANULE", ec)) {
    if (entry.is_directory()) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

S2Metadata readS2Metadata(const std::string& product_xml, const std::string& tile_xml) {
  S2Metadata meta;
  meta.product_xml = product_xml;
  meta.tile_xml = tile_xml;
  if (!product_xml.empty()) readProduct(product_xml, meta);
  if (!tile_xml.empty()) readTile(tile_xml, meta);
  return meta;
}

S2Metadata findS2Metadata(const std::string& path) {
  if (path.empty() || path.rfind("/vsi", 0) == 0) return {};
  std::error_code ec;
  fs::path p = fs::absolute(path, ec).lexically_normal();
  if (isFile(p)) p = p.parent_path();
  // Up from the file: the granule folder holds MTD_TL.xml, the product folder MTD_MSIL2A.xml
  // (R20m -> IMG_DATA -> <tile> -> GRANULE -> product: five levels at most).
  fs::path product, tile;
  for (fs::path q = p; !q.empty(); q = q.parent_path()) {
    if (tile.empty() && isFile(q / "MTD_TL.xml")) tile = q / "MTD_TL.xml";
    if (isFile(q / "MTD_MSIL2A.xml")) {
      product = q / "MTD_MSIL2A.xml";
      break;
    }
    if (q == q.root_path() || q.parent_path() == q) break;
  }
  // Given the product folder itself: its one granule's tile metadata.
  if (!product.empty() && tile.empty()) {
    const std::vector<fs::path> g = granules(product.parent_path());
    if (g.size() == 1 && isFile(g[0] / "MTD_TL.xml")) tile = g[0] / "MTD_TL.xml";
  }
  if (product.empty() && tile.empty()) return {};
  return readS2Metadata(product.string(), tile.string());
}

std::map<std::string, std::string> safeBandFiles20m(const std::string& path) {
  std::map<std::string, std::string> files;
  if (path.empty()) return files;
  fs::path product(path);
  if (isFile(product) && product.filename() == "MTD_MSIL2A.xml") product = product.parent_path();
  if (!isDirectory(product) || !isFile(product / "MTD_MSIL2A.xml")) return files;
  const std::vector<fs::path> g = granules(product);
  if (g.size() != 1) {
    throw InputError(path + ": a SAFE product needs exactly one granule in GRANULE/ (found " +
                     std::to_string(g.size()) + "); give the band files with --b3 ... --b12");
  }
  const fs::path r20 = g[0] / "IMG_DATA" / "R20m";
  std::error_code ec;
  if (isDirectory(r20)) {
    for (const auto& entry : fs::directory_iterator(r20, ec)) {
      const std::string name = entry.path().filename().string();
      // T33UUU_20230615T101031_B05_20m.jp2
      for (const char* band : {"B03", "B04", "B05", "B06", "B07", "B8A", "B11", "B12", "SCL"}) {
        if (name.find(std::string("_") + band + "_20m.jp2") != std::string::npos) {
          files[band] = entry.path().string();
        }
      }
    }
  }
  if (files.empty()) {
    throw InputError(path + ": no 20 m band files in " + r20.string() +
                     "; give the band files with --b3 ... --b12");
  }
  return files;
}

std::string bandNamedInFileName(const std::string& path) {
  std::string stem = fs::path(path).stem().string();
  for (char& c : stem) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const auto alnum = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; };
  std::string named;
  for (const char* band : {"B01", "B02", "B03", "B04", "B05", "B06", "B07", "B08", "B8A", "B09",
                           "B10", "B11", "B12", "SCL"}) {
    const std::size_t length = std::strlen(band);
    for (std::size_t at = stem.find(band); at != std::string::npos; at = stem.find(band, at + 1)) {
      const std::size_t end = at + length;
      if ((at == 0 || !alnum(stem[at - 1])) && (end == stem.size() || !alnum(stem[end]))) {
        if (!named.empty()) return "";  // a stack's name, or no telling
        named = band;
        break;
      }
    }
  }
  return named;
}

std::map<std::string, std::string> bandFilesInFolder(const std::string& path,
                                                     const std::vector<std::string>& wanted) {
  std::map<std::string, std::string> files;
  if (path.empty() || !isDirectory(path) || isFile(fs::path(path) / "MTD_MSIL2A.xml")) {
    return files;
  }
  std::vector<fs::path> entries;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(path, ec)) {
    if (entry.is_regular_file(ec)) entries.push_back(entry.path());
  }
  std::sort(entries.begin(), entries.end());
  std::vector<std::string> ambiguous;
  for (const fs::path& file : entries) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".tif" && ext != ".tiff" && ext != ".jp2") continue;
    const std::string band = bandNamedInFileName(file.string());
    if (band.empty()) continue;
    const auto [it, added] = files.emplace(band, file.string());
    if (!added) {
      if (std::find(wanted.begin(), wanted.end(), band) != wanted.end()) {
        throw InputError(path + ": two files for " + band + " (" +
                         fs::path(it->second).filename().string() + " and " +
                         file.filename().string() + "); give the one to use with its band option");
      }
      ambiguous.push_back(band);
    }
  }
  for (const std::string& band : ambiguous) files.erase(band);
  return files;
}

std::string levelOneCEvidence(const std::string& path) {
  const fs::path file(path);
  for (fs::path q = file; !q.empty() && q != q.parent_path(); q = q.parent_path()) {
    if (q.filename().string().find("MSIL1C") != std::string::npos) {
      return "the path names an MSIL1C product";
    }
    if (q != file && isFile(q / "MTD_MSIL1C.xml")) return q.string() + " holds MTD_MSIL1C.xml";
  }
  // TxxYYY_yyyymmddThhmmss_Bnn.jp2: the granule naming of L1C (L2A adds _10m, _20m or _60m).
  static const std::regex kL1cGranuleBand(
      R"(T[0-9]{2}[A-Z]{3}_[0-9]{8}T[0-9]{6}_B(0[1-9]|1[0-2]|8A)\.jp2)",
      std::regex::icase | std::regex::optimize);
  if (std::regex_match(file.filename().string(), kL1cGranuleBand)) {
    return "an L1C granule band name, with no _20m suffix";
  }
  return "";
}

}  // namespace hcpp::geo
