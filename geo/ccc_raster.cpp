#include "geo/ccc_raster.h"

#include <gdal_alg.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <limits>
#include <sstream>
#include <thread>

#include "geo/gdal_support.h"
#include "geo/s2_product.h"
#include "grid/errors.h"

namespace hcpp::geo {

namespace fs = std::filesystem;
using detail::DatasetPtr;
using detail::lastGdalMessage;
using detail::QuietGdalErrors;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The network's inputs in its order, with the option that names each and the product's name.
struct BandName {
  const char* option;
  const char* product;  // as in the SAFE file names and band descriptions
};
constexpr BandName kBands[Sl2pNetwork::kBands] = {
    {"--b3", "B03"}, {"--b4", "B04"},  {"--b5", "B05"},  {"--b6", "B06"},
    {"--b7", "B07"}, {"--b8a", "B8A"}, {"--b11", "B11"}, {"--b12", "B12"}};

// L2A scene classes that are not crop: no data (0), saturated or defective (1), cloud shadows
// (3), clouds of medium and high probability (8, 9), thin cirrus (10), snow or ice (11).
bool sclMasked(int c) {
  return c == 0 || c == 1 || c == 3 || c == 8 || c == 9 || c == 10 || c == 11;
}

std::string number(double v, int precision = 10) {
  std::ostringstream out;
  out.precision(precision);
  out << v;
  return out.str();
}

const BandSource* optionBand(const TaskMapOptions& o, int i) {
  const BandSource* all[Sl2pNetwork::kBands] = {&o.b3, &o.b4,  &o.b5,  &o.b6,
                                                &o.b7, &o.b8a, &o.b11, &o.b12};
  return all[i];
}

// "B8A", "b8a", "B08" ~ "B8": the band a description names, or "" when it names none.
std::string bandOfDescription(std::string d) {
  d.erase(std::remove_if(d.begin(), d.end(), [](unsigned char c) { return std::isspace(c); }),
          d.end());
  for (char& c : d) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (d.size() < 2 || d[0] != 'B') return "";
  if (d == "B8A") return "B8A";
  const std::string digits = d.substr(1);
  if (digits.find_first_not_of("0123456789") != std::string::npos) return "";
  const int n = std::atoi(digits.c_str());
  char out[8];
  std::snprintf(out, sizeof out, "B%02d", n);
  return out;
}

// How one band's stored values become reflectance.
struct Scaling {
  double scale = 1.0 / 10000.0;
  double offset = 0.0;
  bool zero_is_nodata = false;
  bool use_nodata = false;
  double nodata = 0;
};

struct OpenBand {
  std::string option;  // "--b5"
  BandSource source;
  GDALDataset* ds = nullptr;  // owned by the cache below
  GDALRasterBand* band = nullptr;
  double transform[6] = {};
  int width = 0, height = 0;
  int factor = 1;  // pixels per reference pixel along each axis
  Scaling scaling;
};

std::string what(const OpenBand& b) {
  return b.option + " " + b.source.path;
}

// Opens every source once per file; each must be a north-up, georeferenced raster.
std::vector<OpenBand> openBands(const std::vector<std::pair<std::string, BandSource>>& sources,
                                std::map<std::string, DatasetPtr>& files) {
  std::vector<OpenBand> bands;
  for (const auto& [option, source] : sources) {
    OpenBand b;
    b.option = option;
    b.source = source;
    std::error_code ec;
    if (source.path.rfind("/vsi", 0) != 0 && !fs::exists(source.path, ec)) {
      throw InputError(option + " " + source.path + ": file not found; check the path");
    }
    auto& ds = files[source.path];
    if (!ds) {
      QuietGdalErrors quiet;
      ds.reset(GDALDataset::Open(source.path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
      if (!ds || ds->GetRasterCount() == 0) {
        throw InputError(what(b) + ": not a raster GDAL can read; give a GeoTIFF or JPEG2000");
      }
    }
    b.ds = ds.get();
    if (source.band < 1 || source.band > ds->GetRasterCount()) {
      throw InputError(what(b) + ": band " + std::to_string(source.band) +
                       " is out of range (the raster has " + std::to_string(ds->GetRasterCount()) +
                       " bands)");
    }
    b.band = ds->GetRasterBand(source.band);
    const OGRSpatialReference* srs = ds->GetSpatialRef();
    if (ds->GetGeoTransform(b.transform) != CE_None || !srs || srs->IsEmpty()) {
      throw InputError(what(b) + ": the raster has no CRS or georeference; assign them first");
    }
    if (b.transform[2] != 0 || b.transform[4] != 0) {
      throw InputError(what(b) +
                       ": rotated rasters are not supported for --index ccc; warp it "
                       "north-up first (gdalwarp)");
    }
    b.width = ds->GetRasterXSize();
    b.height = ds->GetRasterYSize();
    bands.push_back(b);
  }
  return bands;
}

// The reference grid is the coarsest band's (the 20 m bands of L2A). Finer bands (10 m B3 and
// B4 files) are averaged onto it by whole pixels; anything else must be warped first. Sets each
// band's factor and returns the reference's index.
std::size_t alignBands(std::vector<OpenBand>& bands) {
  std::size_t ref = 0;
  for (std::size_t i = 0; i < Sl2pNetwork::kBands; ++i) {
    if (std::abs(bands[i].transform[1]) > std::abs(bands[ref].transform[1]) + 1e-9) ref = i;
  }
  const OpenBand& reference = bands[ref];
  const OGRSpatialReference* ref_srs = reference.ds->GetSpatialRef();
  const int width = reference.width, height = reference.height;
  const double px = reference.transform[1], py = reference.transform[5];
  for (std::size_t i = 0; i < bands.size(); ++i) {
    OpenBand& b = bands[i];
    const bool scl = i >= Sl2pNetwork::kBands;
    const double ratio = px / b.transform[1];
    const int factor = static_cast<int>(std::lround(ratio));
    const bool same_crs = b.ds->GetSpatialRef()->IsSame(ref_srs);
    const double tolerance = std::abs(px) * 1e-3;
    const bool aligned = same_crs && factor >= 1 && std::abs(ratio - factor) < 1e-6 &&
                         std::abs(py / b.transform[5] - factor) < 1e-6 &&
                         std::abs(b.transform[0] - reference.transform[0]) < tolerance &&
                         std::abs(b.transform[3] - reference.transform[3]) < tolerance &&
                         b.width == width * factor && b.height == height * factor;
    // The SCL band may be at any resolution over the same extent (nearest neighbour).
    const bool same_extent = same_crs &&
                             std::abs(b.transform[0] - reference.transform[0]) < tolerance &&
                             std::abs(b.transform[3] - reference.transform[3]) < tolerance &&
                             std::abs(b.transform[0] + b.width * b.transform[1] -
                                      (reference.transform[0] + width * px)) < tolerance &&
                             std::abs(b.transform[3] + b.height * b.transform[5] -
                                      (reference.transform[3] + height * py)) < tolerance;
    if (scl ? !same_extent : !aligned) {
      throw InputError(what(b) + ": its pixel grid does not line up with " + what(reference) +
                       " (" + number(std::abs(px)) +
                       " m); give bands of one product at one "
                       "resolution (the SAFE's R20m files), or bands finer by whole pixels");
    }
    b.factor = factor;
  }
  return ref;
}

// How each band's stored values become reflectance: the product's quantification and offset,
// else the band's tags, else integers / 10000; --scale/--offset win.
void setScalings(std::vector<OpenBand>& bands, const S2Metadata& meta,
                 const TaskMapOptions& options, std::map<std::string, std::string>& md) {
  for (std::size_t i = 0; i < Sl2pNetwork::kBands; ++i) {
    OpenBand& b = bands[i];
    Scaling& s = b.scaling;
    const bool integer = GDALDataTypeIsInteger(b.band->GetRasterDataType());
    s.zero_is_nodata = integer;
    int has_scale = 0, has_offset = 0;
    const double tag_scale = b.band->GetScale(&has_scale);
    const double tag_offset = b.band->GetOffset(&has_offset);
    if (meta.quantification && *meta.quantification > 0) {
      // Reflectance = (DN + BOA_ADD_OFFSET) / QUANTIFICATION_VALUE (the offset exists since
      // processing baseline 04.00; before it is 0).
      const auto offset = meta.boa_offset.find(kBands[i].product);
      const double add = offset == meta.boa_offset.end() ? 0.0 : offset->second;
      s.scale = 1.0 / *meta.quantification;
      s.offset = add / *meta.quantification;
    } else if ((has_scale && tag_scale != 1.0) || (has_offset && tag_offset != 0.0)) {
      s.scale = has_scale ? tag_scale : 1.0;
      s.offset = has_offset ? tag_offset : 0.0;
    } else {
      s.scale = integer ? 1.0 / 10000.0 : 1.0;
      s.offset = 0.0;
    }
    if (options.scale) {
      s.scale = *options.scale;
      s.offset = 0.0;
    }
    if (options.offset) s.offset = *options.offset;
    int has_nodata = 0;
    const double file_nodata = b.band->GetNoDataValue(&has_nodata);
    s.use_nodata = options.nodata.has_value() || has_nodata;
    s.nodata = options.nodata ? *options.nodata : file_nodata;
  }
  std::string text;
  for (std::size_t i = 0; i < Sl2pNetwork::kBands; ++i) {
    text += (i ? "; " : "") + std::string(kBands[i].product) + " x " +
            number(bands[i].scaling.scale) + " + " + number(bands[i].scaling.offset);
  }
  md["reflectance_scaling"] = text;
  md["reflectance_scaling_source"] =
      options.scale || options.offset ? "--scale/--offset"
      : meta.quantification ? meta.product_xml + " (BOA_QUANTIFICATION_VALUE, BOA_ADD_OFFSET)"
                            : "band scale/offset tags, else integers / 10000";
  if (!meta.baseline.empty()) md["processing_baseline"] = meta.baseline;
}

// --satellite, else the product metadata, else the product name in the band's path.
Satellite sceneSatellite(const TaskMapOptions& options, const S2Metadata& meta,
                         const std::string& band_path, std::map<std::string, std::string>& md) {
  const std::string meta_source = !meta.product_xml.empty() ? meta.product_xml : meta.tile_xml;
  Satellite satellite = Satellite::S2A;
  if (options.satellite) {
    satellite = *options.satellite;
    md["satellite_source"] = "--satellite";
  } else if (meta.satellite) {
    satellite = *meta.satellite;
    md["satellite_source"] = meta_source;
  } else {
    // Without metadata the product name still says it: S2A_MSIL2A_..., S2B_MSIL2A_...
    const bool a = band_path.find("S2A_MSIL2A") != std::string::npos;
    const bool b = band_path.find("S2B_MSIL2A") != std::string::npos;
    if (a == b) {
      throw InputError("--index ccc: which satellite took " + band_path +
                       " is not known (no MTD_MSIL2A.xml, no S2A_/S2B_ product name); give "
                       "--satellite S2A or S2B");
    }
    satellite = a ? Satellite::S2A : Satellite::S2B;
    md["satellite_source"] = "product name in " + band_path;
  }
  md["satellite"] = satelliteName(satellite);
  return satellite;
}

// Each angle from its option, else the tile metadata's mean angles; all four are needed.
ViewSunAngles sceneAngles(const TaskMapOptions& options, const S2Metadata& meta,
                          const std::string& band_path, std::map<std::string, std::string>& md) {
  ViewSunAngles angles;
  struct Angle {
    const std::optional<double>* given;
    double ViewSunAngles::*field;
    const char* option;
  };
  const Angle all[] = {{&options.sun_zenith, &ViewSunAngles::sun_zenith, "--sun-zenith"},
                       {&options.sun_azimuth, &ViewSunAngles::sun_azimuth, "--sun-azimuth"},
                       {&options.view_zenith, &ViewSunAngles::view_zenith, "--view-zenith"},
                       {&options.view_azimuth, &ViewSunAngles::view_azimuth, "--view-azimuth"}};
  std::string missing, from_options;
  for (const Angle& a : all) {
    if (a.given->has_value()) {
      angles.*a.field = **a.given;
      from_options += std::string(from_options.empty() ? "" : ", ") + a.option;
    } else if (meta.angles) {
      angles.*a.field = (*meta.angles).*a.field;
    } else {
      missing += std::string(missing.empty() ? "" : ", ") + a.option;
    }
  }
  if (!missing.empty()) {
    throw InputError("--index ccc: no MTD_TL.xml found for " + band_path +
                     " to give the sun and view angles; give " + missing +
                     " (degrees, the scene's mean angles)");
  }
  if (!(angles.sun_zenith >= 0 && angles.sun_zenith < 90) ||
      !(angles.view_zenith >= 0 && angles.view_zenith < 90)) {
    throw InputError("--sun-zenith/--view-zenith " + number(angles.sun_zenith) + "/" +
                     number(angles.view_zenith) + ": zenith angles are degrees in 0..90");
  }
  md["sun_zenith_deg"] = number(angles.sun_zenith, 6);
  md["sun_azimuth_deg"] = number(angles.sun_azimuth, 6);
  md["view_zenith_deg"] = number(angles.view_zenith, 6);
  md["view_azimuth_deg"] = number(angles.view_azimuth, 6);
  md["angles_source"] = from_options.empty() ? meta.tile_xml + " (mean angles)"
                        : meta.angles        ? from_options + "; others from " + meta.tile_xml
                                             : from_options;
  return angles;
}

// The field (pixel centres inside the AOI) on the reference grid, one byte per pixel.
std::vector<std::uint8_t> fieldMask(const OGRGeometry& aoi_wgs84, const OpenBand& reference,
                                    const std::string& aoi_name) {
  const int width = reference.width, height = reference.height;
  std::vector<std::uint8_t> inside;
  inside.assign(static_cast<std::size_t>(width) * height, 0);
  std::unique_ptr<OGRGeometry> aoi(aoi_wgs84.clone());
  OGRSpatialReference to = *reference.ds->GetSpatialRef();
  to.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  detail::TransformPtr t = detail::makeTransform(detail::wgs84LonLat(), to);
  if (!t || aoi->transform(t.get()) != OGRERR_NONE) {
    throw InputError(aoi_name + ": cannot be transformed to the bands' CRS");
  }
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  DatasetPtr mask(mem->Create("", width, height, 0, GDT_Byte, nullptr));
  char pointer[64];
  std::snprintf(pointer, sizeof pointer, "DATAPOINTER=%p", static_cast<void*>(inside.data()));
  const char* band_options[] = {pointer, nullptr};
  mask->AddBand(GDT_Byte, const_cast<char**>(band_options));
  mask->SetGeoTransform(const_cast<double*>(reference.transform));
  int band = 1;
  double burn = 1;
  OGRGeometryH handle = OGRGeometry::ToHandle(aoi.get());
  QuietGdalErrors quiet;
  if (GDALRasterizeGeometries(GDALDataset::ToHandle(mask.get()), 1, &band, 1, &handle, nullptr,
                              nullptr, &burn, nullptr, nullptr, nullptr) != CE_None) {
    throw InputError(aoi_name + ": cannot be rasterised: " + lastGdalMessage());
  }
  return inside;
}

// Reflectance of band `b` over the reference rows [y0, y0 + rows), NaN where it is nodata;
// `fine` is scratch space for the band's own pixels.
void readReflectance(OpenBand& b, int y0, int rows, int width, std::vector<float>& fine,
                     std::vector<float>& out) {
  const std::size_t n = static_cast<std::size_t>(rows) * width;
  const int k = b.factor;
  const int fine_w = width * k;
  fine.resize(static_cast<std::size_t>(fine_w) * rows * k);
  QuietGdalErrors quiet;
  if (b.band->RasterIO(GF_Read, 0, y0 * k, fine_w, rows * k, fine.data(), fine_w, rows * k,
                       GDT_Float32, 0, 0, nullptr) != CE_None) {
    throw InputError(what(b) + ": cannot be read: " + lastGdalMessage());
  }
  const Scaling s = b.scaling;
  const float nodata = static_cast<float>(s.nodata);
  auto valid_dn = [&](float v) {
    return std::isfinite(v) && !(s.use_nodata && v == nodata) && !(s.zero_is_nodata && v == 0.0f);
  };
  out.resize(n);
  if (k == 1) {
    for (std::size_t p = 0; p < n; ++p) {
      const float v = fine[p];
      out[p] = valid_dn(v) ? static_cast<float>(v * s.scale + s.offset) : kNaN;
    }
  } else {
    // The mean of the valid fine pixels in each reference pixel.
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < width; ++c) {
        double total = 0;
        int used = 0;
        for (int dr = 0; dr < k; ++dr) {
          const float* row = fine.data() + static_cast<std::size_t>(r * k + dr) * fine_w + c * k;
          for (int dc = 0; dc < k; ++dc) {
            if (valid_dn(row[dc])) total += row[dc], ++used;
          }
        }
        out[static_cast<std::size_t>(r) * width + c] =
            used ? static_cast<float>(total / used * s.scale + s.offset) : kNaN;
      }
    }
  }
}

// The counts and statistics of the pixels, as task-map metadata.
void recordCounts(const CccRaster& r, const TaskMapOptions& options, bool in_aoi, long long valid,
                  std::map<std::string, std::string>& md) {
  const Sl2pCounts& counts = r.counts;
  const long long cloud = r.cloud_masked;
  const long long total = counts.total();
  const long long flagged = counts[Sl2pStatus::OutOfRange] + counts[Sl2pStatus::OutsideHull];
  const long long kept = options.ccc_keep_out_of_domain ? flagged : 0;
  // Invalid: no CCC value (kept out-of-domain pixels have one).
  const long long invalid = total - counts[Sl2pStatus::Valid] - kept;
  md["ccc_domain"] = options.ccc_keep_out_of_domain
                         ? "keep: pixels outside the definition domain keep their value, counted "
                           "in ccc_kept_out_of_domain (--ccc-domain keep)"
                         : "invalid: pixels outside the definition domain get no value";
  md["ccc_kept_out_of_domain"] = std::to_string(kept);
  md["ccc_pixels"] = std::to_string(total);
  md["ccc_pixels_counted"] = in_aoi ? "inside the AOI" : "every pixel of the bands";
  md["ccc_valid_pixels"] = std::to_string(counts[Sl2pStatus::Valid]);
  md["ccc_invalid_pixels"] = std::to_string(invalid);
  md["ccc_invalid_share"] = number(total ? static_cast<double>(invalid) / total : 0.0, 6);
  // Kept pixels have a value, so they are no cause of an invalid one: the causes add up to
  // ccc_invalid_pixels in either domain mode.
  const bool keep = options.ccc_keep_out_of_domain;
  md["ccc_invalid_out_of_range"] = std::to_string(keep ? 0 : counts[Sl2pStatus::OutOfRange]);
  md["ccc_invalid_outside_hull"] = std::to_string(keep ? 0 : counts[Sl2pStatus::OutsideHull]);
  md["ccc_invalid_output_too_low"] = std::to_string(counts[Sl2pStatus::OutputTooLow]);
  md["ccc_invalid_output_too_high"] = std::to_string(counts[Sl2pStatus::OutputTooHigh]);
  md["ccc_invalid_cloud_shadow"] = std::to_string(cloud);
  md["ccc_invalid_nodata"] = std::to_string(counts[Sl2pStatus::NoData] - cloud);
  if (valid > 0) {
    md["ccc_min"] = number(r.min, 6);
    md["ccc_max"] = number(r.max, 6);
    md["ccc_mean"] = number(r.mean, 6);
  }
  md["ccc_unit"] = "ug/cm^2";
}

}  // namespace

std::map<std::string, int> describedBands(const std::string& path) {
  std::map<std::string, int> described;
  QuietGdalErrors quiet;
  DatasetPtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!ds) return described;
  for (int b = 1; b <= ds->GetRasterCount(); ++b) {
    const std::string name = bandOfDescription(ds->GetRasterBand(b)->GetDescription());
    if (!name.empty() && !described.count(name)) described[name] = b;
  }
  return described;
}

std::vector<std::pair<std::string, BandSource>> cccBandSources(const TaskMapOptions& options) {
  std::vector<std::pair<std::string, BandSource>> out;
  std::map<std::string, std::string> safe;
  if (!options.input.empty()) safe = safeBandFiles20m(options.input);
  // Not a SAFE product: a plain folder of one file per band, named for its band.
  if (safe.empty()) {
    std::vector<std::string> not_given;  // the bands the folder is asked for
    for (int i = 0; i < Sl2pNetwork::kBands; ++i) {
      if (optionBand(options, i)->empty()) not_given.push_back(kBands[i].product);
    }
    if (options.scl.empty()) not_given.push_back("SCL");
    safe = bandFilesInFolder(options.input, not_given);
  }
  std::map<std::string, int> described;
  if (safe.empty() && !options.input.empty()) described = describedBands(options.input);
  std::string missing;
  for (int i = 0; i < Sl2pNetwork::kBands; ++i) {
    BandSource source = *optionBand(options, i);
    if (source.empty() && safe.count(kBands[i].product)) source = {safe[kBands[i].product], 1};
    if (source.empty() && described.count(kBands[i].product)) {
      source = {options.input, described[kBands[i].product]};
    }
    if (source.empty()) missing += std::string(missing.empty() ? "" : " ") + kBands[i].option;
    out.push_back({kBands[i].option, source});
  }
  if (!missing.empty()) {
    throw InputError(std::string("--index ccc needs B3, B4, B5, B6, B7, B8A, B11 and B12; ") +
                     missing + (missing.find(' ') == std::string::npos ? " is" : " are") +
                     " missing: give each as FILE, FILE:BAND or a band number of INPUT, or give "
                     "a SAFE folder, a folder of files named for their bands (..._B05.tif), or a "
                     "stack whose band descriptions name the bands as INPUT");
  }
  BandSource scl = options.scl;
  if (scl.empty() && safe.count("SCL")) scl = {safe["SCL"], 1};
  if (!scl.empty()) out.push_back({"--scl", scl});
  return out;
}

CccRaster computeCccRaster(const TaskMapOptions& options, const OGRGeometry* aoi_wgs84,
                           const std::function<bool(double)>& progress) {
  CccRaster result;
  result.sources = cccBandSources(options);
  const bool has_scl = result.sources.size() > Sl2pNetwork::kBands;
  std::map<std::string, DatasetPtr> files;
  std::vector<OpenBand> bands = openBands(result.sources, files);
  const OpenBand& reference = bands[alignBands(bands)];
  const OGRSpatialReference* ref_srs = reference.ds->GetSpatialRef();
  const int width = reference.width, height = reference.height;

  // -- Product metadata: scaling, satellite, angles; then the network.
  auto& md = result.metadata;
  const std::string& first = bands[0].source.path;
  const S2Metadata meta = findS2Metadata(first);
  setScalings(bands, meta, options, md);
  const Satellite satellite = sceneSatellite(options, meta, first, md);
  const ViewSunAngles angles = sceneAngles(options, meta, first, md);
  const Sl2pNetwork net = Sl2pNetwork::load(options.sl2p_dir, satellite, "--sl2p");
  md["sl2p_coefficients"] = net.folder();

  // -- The field, on the reference grid, to count only its pixels.
  const std::vector<std::uint8_t> inside =
      aoi_wgs84 ? fieldMask(*aoi_wgs84, reference, options.aoi) : std::vector<std::uint8_t>();

  // -- Strip by strip: read, scale, mask, evaluate.
  result.values.assign(static_cast<std::size_t>(width) * height, kNaN);
  std::vector<std::uint8_t> scl_classes;
  if (has_scl) {
    // Nearest neighbour onto the reference grid, whatever the SCL's own resolution.
    OpenBand& s = bands.back();
    scl_classes.resize(static_cast<std::size_t>(width) * height);
    QuietGdalErrors quiet;
    if (s.band->RasterIO(GF_Read, 0, 0, s.width, s.height, scl_classes.data(), width, height,
                         GDT_Byte, 0, 0, nullptr) != CE_None) {
      throw InputError(what(s) + ": cannot be read: " + lastGdalMessage());
    }
    md["scl"] = s.source.path;
  }
  const Sl2pNetwork::Checks checks =
      options.ccc_keep_out_of_domain ? Sl2pNetwork::Checks::FlagDomain : Sl2pNetwork::Checks::All;
  const int strip_rows = std::max(1, std::min(height, (1 << 20) / std::max(1, width)));
  std::vector<std::vector<float>> strip(Sl2pNetwork::kBands);
  std::vector<float> fine, fine_helper;
  std::vector<Sl2pStatus> status;
  bool separate_files = true;  // every band in a file of its own
  for (int i = 0; i < Sl2pNetwork::kBands; ++i) {
    for (int j = 0; j < i; ++j) separate_files = separate_files && bands[i].ds != bands[j].ds;
  }
  Sl2pCounts counts;
  long long cloud = 0;
  double sum = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  long long valid = 0;
  for (int y0 = 0; y0 < height; y0 += strip_rows) {
    const int rows = std::min(strip_rows, height - y0);
    const std::size_t n = static_cast<std::size_t>(rows) * width;
    status.assign(n, Sl2pStatus::Valid);
    if (separate_files) {
      // JPEG2000 decoding is most of the time for a SAFE's .jp2 files: two threads decode
      // half of the bands each (one GDAL dataset per file, so no dataset is shared).
      std::exception_ptr failed;
      std::thread helper([&] {
        try {
          for (int i = 1; i < Sl2pNetwork::kBands; i += 2) {
            readReflectance(bands[i], y0, rows, width, fine_helper, strip[i]);
          }
        } catch (...) {
          failed = std::current_exception();
        }
      });
      try {
        for (int i = 0; i < Sl2pNetwork::kBands; i += 2) {
          readReflectance(bands[i], y0, rows, width, fine, strip[i]);
        }
      } catch (...) {
        helper.join();
        throw;
      }
      helper.join();
      if (failed) std::rethrow_exception(failed);
    } else {
      for (int i = 0; i < Sl2pNetwork::kBands; ++i) {
        readReflectance(bands[i], y0, rows, width, fine, strip[i]);
      }
    }
    for (int i = 0; i < Sl2pNetwork::kBands; ++i) {
      const std::vector<float>& out = strip[i];
      for (std::size_t p = 0; p < n; ++p) {
        if (std::isnan(out[p])) status[p] = Sl2pStatus::NoData;
      }
    }
    // Clouds and shadows: counted apart from missing data.
    std::vector<bool> clouded;
    if (has_scl) {
      clouded.assign(n, false);
      const std::uint8_t* classes = scl_classes.data() + static_cast<std::size_t>(y0) * width;
      for (std::size_t p = 0; p < n; ++p) {
        if (status[p] != Sl2pStatus::NoData && sclMasked(classes[p])) {
          status[p] = Sl2pStatus::NoData;
          clouded[p] = true;
        }
      }
    }
    const float* pointers[Sl2pNetwork::kBands];
    for (int i = 0; i < Sl2pNetwork::kBands; ++i) pointers[i] = strip[i].data();
    float* ccc = result.values.data() + static_cast<std::size_t>(y0) * width;
    // Two halves on two threads (the target machine has two cores); they share only the
    // read-only network. Small strips are not worth a thread.
    const std::size_t half = n / 2;
    if (n >= 4096) {
      const float* second[Sl2pNetwork::kBands];
      for (int i = 0; i < Sl2pNetwork::kBands; ++i) second[i] = pointers[i] + half;
      std::thread helper([&] {
        net.evaluate(second, n - half, angles, ccc + half, status.data() + half, nullptr, checks);
      });
      net.evaluate(pointers, half, angles, ccc, status.data(), nullptr, checks);
      helper.join();
    } else {
      net.evaluate(pointers, n, angles, ccc, status.data(), nullptr, checks);
    }
    const std::uint8_t* in = inside.empty() ? nullptr : inside.data() + std::size_t(y0) * width;
    for (std::size_t p = 0; p < n; ++p) {
      if (in && !in[p]) continue;
      ++counts[status[p]];
      if (has_scl && clouded[p]) ++cloud;
      if (!std::isnan(ccc[p])) {
        const double v = ccc[p];
        sum += v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        ++valid;
      }
    }
    if (progress && !progress(static_cast<double>(y0 + rows) / height)) {
      throw InputError("cancelled by the user");
    }
  }
  result.counts = counts;
  result.cloud_masked = cloud;
  if (valid > 0) {
    result.min = lo;
    result.max = hi;
    result.mean = sum / valid;
  }

  recordCounts(result, options, aoi_wgs84 != nullptr, valid, md);

  // -- The result as a raster the builder reads like a CCC product.
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  result.ds.reset(mem->Create("", width, height, 0, GDT_Float32, nullptr));
  if (!result.ds) throw InputError("cannot create an in-memory raster: " + lastGdalMessage());
  char pointer[64];
  std::snprintf(pointer, sizeof pointer, "DATAPOINTER=%p",
                static_cast<void*>(result.values.data()));
  const char* band_options[] = {pointer, nullptr};
  result.ds->AddBand(GDT_Float32, const_cast<char**>(band_options));
  result.ds->SetGeoTransform(const_cast<double*>(reference.transform));
  result.ds->SetSpatialRef(ref_srs);
  return result;
}

}  // namespace hcpp::geo
