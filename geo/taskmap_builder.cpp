#include "geo/taskmap_builder.h"

#include <cpl_vsi.h>
#include <gdal_alg.h>
#include <gdal_utils.h>
#include <ogrsf_frmts.h>
#include <sys/stat.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "geo/ccc_raster.h"
#include "geo/export_legs.h"
#include "geo/gdal_support.h"
#include "grid/errors.h"
#include "grid/geo_ref.h"

namespace hcpp::geo {

using detail::DatasetPtr;
using detail::lastGdalMessage;
using detail::makeTransform;
using detail::QuietGdalErrors;
using detail::TransformPtr;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// The validity band holds 100 for a valid source pixel and 0 otherwise, so the warper's average
// is the valid share in percent; 255 is its (never used) nodata so every pixel counts.
constexpr std::uint8_t kValidPercent = 100;

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

std::string joinNumbers(const std::vector<double>& values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? "," : "") + number(values[i]);
  return out;
}

// GDAL's virtual file systems (/vsizip/, /vsicurl/...) are asked through GDAL itself.
bool fileExists(const std::string& path) {
  if (path.rfind("/vsi", 0) == 0) {
    VSIStatBufL stat;
    return VSIStatL(path.c_str(), &stat) == 0;
  }
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

// A zipped vector file (a shapefile's parts, a GeoJSON) opens through GDAL's /vsizip/.
std::string vectorPath(const std::string& path) {
  const std::string::size_type dot = path.rfind('.');
  const bool zip = dot != std::string::npos && path.size() - dot == 4 &&
                   std::tolower(static_cast<unsigned char>(path[dot + 1])) == 'z' &&
                   std::tolower(static_cast<unsigned char>(path[dot + 2])) == 'i' &&
                   std::tolower(static_cast<unsigned char>(path[dot + 3])) == 'p';
  return zip && path.rfind("/vsi", 0) != 0 ? "/vsizip/" + path : path;
}

// ---------------------------------------------------------------------------------------------
// Rasters

struct RasterSource {
  std::string what;  // how the user named it, for messages: "ccc.tif" or "--b5 B05.jp2"
  std::string path;
  int band = 1;
  DatasetPtr ds;
  OGRSpatialReference srs;
  double transform[6] = {0, 1, 0, 0, 0, -1};
  int width = 0;
  int height = 0;
};

RasterSource openRaster(const std::string& path, int band, const std::string& what,
                        const std::string& band_option) {
  RasterSource source;
  source.what = what;
  source.path = path;
  source.band = band;
  if (!fileExists(path)) throw InputError(what + ": file not found; check the path");
  QuietGdalErrors quiet;
  source.ds.reset(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!source.ds || source.ds->GetRasterCount() == 0) {
    throw InputError(what + ": not a raster GDAL can read; give a GeoTIFF, COG, JPEG2000 or VRT");
  }
  const OGRSpatialReference* srs = source.ds->GetSpatialRef();
  if (source.ds->GetGeoTransform(source.transform) != CE_None || srs == nullptr || srs->IsEmpty()) {
    throw InputError(what +
                     ": the raster has no CRS or georeference; assign them first "
                     "(gdal_edit.py -a_srs EPSG:N -a_ullr ...)");
  }
  source.srs = *srs;
  source.srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  const int count = source.ds->GetRasterCount();
  if (band < 1 || band > count) {
    throw InputError(what + ": band " + std::to_string(band) + " is out of range (the raster has " +
                     std::to_string(count) + " band" + (count == 1 ? "" : "s") + "); choose " +
                     band_option + " 1.." + std::to_string(count));
  }
  source.width = source.ds->GetRasterXSize();
  source.height = source.ds->GetRasterYSize();
  return source;
}

// The raster's outline (its pixel edges, densified so a reprojection bends it correctly).
std::unique_ptr<OGRPolygon> footprint(const RasterSource& source) {
  auto ring = std::make_unique<OGRLinearRing>();
  const int steps = 32;
  auto add = [&](double px, double py) {
    const double* t = source.transform;
    ring->addPoint(t[0] + px * t[1] + py * t[2], t[3] + px * t[4] + py * t[5]);
  };
  const double w = source.width, h = source.height;
  for (int i = 0; i < steps; ++i) add(w * i / steps, 0);
  for (int i = 0; i < steps; ++i) add(w, h * i / steps);
  for (int i = 0; i < steps; ++i) add(w - w * i / steps, h);
  for (int i = 0; i < steps; ++i) add(0, h - h * i / steps);
  ring->closeRings();
  auto polygon = std::make_unique<OGRPolygon>();
  polygon->addRingDirectly(ring.release());
  return polygon;
}

std::unique_ptr<OGRGeometry> transformed(const OGRGeometry& geometry,
                                         OGRCoordinateTransformation* transform,
                                         const std::string& what) {
  std::unique_ptr<OGRGeometry> copy(geometry.clone());
  if (copy->transform(transform) != OGRERR_NONE) {
    throw InputError(what +
                     ": coordinates cannot be transformed to the task-map CRS; check the "
                     "file's CRS");
  }
  return copy;
}

// How stored values become physical ones. Sentinel-2 products store reflectance as integers
// x10000 (often without a scale tag); a scale/offset tag, when present, wins.
struct ValueScaling {
  double scale = 1.0;
  double offset = 0.0;
  bool zero_is_nodata = false;  // Sentinel-2 integer reflectance: 0 means "no data"
};

// A CCC (or any single-value) band: its scale/offset tags, if any, give physical values (NDVI
// stored x250 with scale 0.004), so thresholds and floors are in the units the tags describe.
ValueScaling taggedScaling(GDALRasterBand* band) {
  ValueScaling scaling;
  int has_scale = 0;
  int has_offset = 0;
  const double scale = band->GetScale(&has_scale);
  const double offset = band->GetOffset(&has_offset);
  if (has_scale) scaling.scale = scale;
  if (has_offset) scaling.offset = offset;
  return scaling;
}

// A reflectance band: its tags, or else integers taken as x10000.
ValueScaling reflectanceScaling(GDALRasterBand* band) {
  ValueScaling scaling = taggedScaling(band);
  const bool integer = GDALDataTypeIsInteger(band->GetRasterDataType());
  if (integer && scaling.scale == 1.0 && scaling.offset == 0.0) scaling.scale = 1.0 / 10000.0;
  scaling.zero_is_nodata = integer;
  return scaling;
}

// --scale/--offset win over whatever the file says.
ValueScaling withOverrides(ValueScaling scaling, const TaskMapOptions& options) {
  if (options.scale) {
    scaling.scale = *options.scale;
    scaling.offset = 0.0;
  }
  if (options.offset) scaling.offset = *options.offset;
  return scaling;
}

// The metric grid of the task map.
struct TargetGrid {
  OGRSpatialReference srs;
  std::string definition;  // e.g. "EPSG:32651"
  std::string wkt;
  double min_x = 0, max_y = 0, cell = 20;
  int rows = 0, cols = 0;

  void geoTransform(double out[6]) const {
    out[0] = min_x;
    out[1] = cell;
    out[2] = 0;
    out[3] = max_y;
    out[4] = 0;
    out[5] = -cell;
  }
};

// A MEM dataset over caller-owned buffers (no copy), one band per buffer.
DatasetPtr memDataset(int width, int height, const double transform[6], const std::string& wkt,
                      std::vector<std::pair<void*, GDALDataType>> bands) {
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  DatasetPtr ds(mem->Create("", width, height, 0, GDT_Byte, nullptr));
  if (!ds) throw InputError("cannot create an in-memory raster: " + lastGdalMessage());
  for (auto& [data, type] : bands) {
    char pointer[64];
    std::snprintf(pointer, sizeof pointer, "DATAPOINTER=%p", data);
    const char* options[] = {pointer, nullptr};
    ds->AddBand(type, const_cast<char**>(options));
  }
  ds->SetGeoTransform(const_cast<double*>(transform));
  ds->SetProjection(wkt.c_str());
  return ds;
}

// Receives one rectangle of the warped grid: w x h values, row after row, at column x, row y.
using ChunkFn = std::function<void(int x, int y, int w, int h, const float* values)>;

// A write-only destination for GDAL's warper that hands every chunk it writes to a function, so
// the caller reduces each chunk to what it keeps (one byte per cell) while the chunk is still in
// the cache, instead of holding a whole-grid float raster (330 MB at 10000 x 8000 cells) that is
// filled, faulted in and read again. Reads (the warper makes none with INIT_DEST) give nodata.
class ChunkSink : public GDALDataset {
 public:
  ChunkSink(const TargetGrid& grid, ChunkFn on_chunk) : on_chunk_(std::move(on_chunk)) {
    nRasterXSize = grid.cols;
    nRasterYSize = grid.rows;
    eAccess = GA_Update;
    grid.geoTransform(transform_);
    // As the MEM driver sets it from the same WKT, so the warper builds the same transformer.
    srs_.importFromWkt(grid.wkt.c_str());
    srs_.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    SetBand(1, new Band(this));
  }
  CPLErr GetGeoTransform(double* transform) override {
    std::copy(transform_, transform_ + 6, transform);
    return CE_None;
  }
  const OGRSpatialReference* GetSpatialRef() const override { return &srs_; }

 private:
  class Band : public GDALRasterBand {
   public:
    explicit Band(ChunkSink* ds) {
      poDS = ds;
      nBand = 1;
      eDataType = GDT_Float32;
      eAccess = GA_Update;
      nRasterXSize = ds->GetRasterXSize();
      nRasterYSize = ds->GetRasterYSize();
      nBlockXSize = nRasterXSize;
      nBlockYSize = 1;
    }
    CPLErr SetNoDataValue(double value) override {
      nodata_ = value;
      return CE_None;
    }
    double GetNoDataValue(int* has) override {
      if (has) *has = TRUE;
      return nodata_;
    }
    CPLErr IReadBlock(int, int, void* data) override {
      std::fill_n(static_cast<float*>(data), nBlockXSize, static_cast<float>(nodata_));
      return CE_None;
    }
    CPLErr IWriteBlock(int, int block_y, void* data) override {
      static_cast<ChunkSink*>(poDS)->on_chunk_(0, block_y, nBlockXSize, 1,
                                               static_cast<const float*>(data));
      return CE_None;
    }
    // Whole-resolution writes bypass the block cache: the warper's chunk goes straight to the
    // function (converted to Float32 first if the warper worked in another type).
    CPLErr IRasterIO(GDALRWFlag flag, int x, int y, int w, int h, void* data, int buf_w, int buf_h,
                     GDALDataType buf_type, GSpacing pixel_space, GSpacing line_space,
                     GDALRasterIOExtraArg* extra) override {
      if (buf_w != w || buf_h != h) {
        return GDALRasterBand::IRasterIO(flag, x, y, w, h, data, buf_w, buf_h, buf_type,
                                         pixel_space, line_space, extra);
      }
      auto* sink = static_cast<ChunkSink*>(poDS);
      const int type_size = GDALGetDataTypeSizeBytes(buf_type);
      if (flag == GF_Read) {
        const float fill = static_cast<float>(nodata_);
        for (int r = 0; r < h; ++r) {
          GDALCopyWords64(&fill, GDT_Float32, 0, static_cast<GByte*>(data) + r * line_space,
                          buf_type, static_cast<int>(pixel_space), w);
        }
        return CE_None;
      }
      if (buf_type == GDT_Float32 && pixel_space == type_size && line_space == GSpacing{4} * w) {
        sink->on_chunk_(x, y, w, h, static_cast<const float*>(data));
        return CE_None;
      }
      std::vector<float>& row = sink->row_;
      row.resize(w);
      for (int r = 0; r < h; ++r) {
        GDALCopyWords64(static_cast<const GByte*>(data) + r * line_space, buf_type,
                        static_cast<int>(pixel_space), row.data(), GDT_Float32, 4, w);
        sink->on_chunk_(x, y + r, w, 1, row.data());
      }
      return CE_None;
    }

   private:
    double nodata_ = std::numeric_limits<double>::quiet_NaN();
  };

  ChunkFn on_chunk_;
  double transform_[6];
  OGRSpatialReference srs_;
  std::vector<float> row_;
};

// One band resampled onto the target grid: the mean of the valid source pixels (NaN where there
// are none) and the valid share in percent.
struct WarpedBand {
  std::vector<float> value;
  std::vector<std::uint8_t> valid_percent;
};

// What the warper reads: one source band seen through a cleaning step, padded with an invalid
// border. It shows either the value (NaN where the pixel is nodata, NaN, +-inf, or 0 for integer
// reflectance; scaled otherwise) or the validity (100 valid, 0 not). Blocks are made on demand
// when the warper asks for them, so a large source is never copied whole. The border makes a cell
// hanging over the raster's edge get a valid share below 1, instead of the share of only the part
// that is covered.
class CleanedSource : public GDALDataset {
 public:
  static constexpr int kBlockRows = 64;
  enum class Shows { Value, Validity };

  CleanedSource(const RasterSource& source, const ValueScaling& scaling, bool use_nodata,
                double nodata, int pad, Shows shows)
      : source_(source),
        scaling_(scaling),
        use_nodata_(use_nodata),
        nodata_(static_cast<float>(nodata)),
        pad_(pad) {
    nRasterXSize = source.width + 2 * pad;
    nRasterYSize = source.height + 2 * pad;
    std::copy(source.transform, source.transform + 6, transform_);
    transform_[0] -= pad * (source.transform[1] + source.transform[2]);
    transform_[3] -= pad * (source.transform[4] + source.transform[5]);
    srs_ = source.srs;
    SetBand(1, new Band(this, shows == Shows::Value ? GDT_Float32 : GDT_Byte));
  }
  CPLErr GetGeoTransform(double* transform) override {
    std::copy(transform_, transform_ + 6, transform);
    return CE_None;
  }
  const OGRSpatialReference* GetSpatialRef() const override { return &srs_; }
  // Invalid pixels of the source (not counting the border) among the blocks read so far.
  long long invalidPixelsRead() const { return invalid_read_; }

 private:
  class Band : public GDALRasterBand {
   public:
    Band(CleanedSource* ds, GDALDataType type) {
      poDS = ds;
      nBand = 1;
      eDataType = type;
      nRasterXSize = ds->GetRasterXSize();
      nRasterYSize = ds->GetRasterYSize();
      nBlockXSize = nRasterXSize;
      nBlockYSize = kBlockRows;
    }
    CPLErr IReadBlock(int, int block_y, void* data) override {
      auto* ds = static_cast<CleanedSource*>(poDS);
      return eDataType == GDT_Float32
                 ? ds->makeBlock(block_y, static_cast<float*>(data), nullptr)
                 : ds->makeBlock(block_y, nullptr, static_cast<std::uint8_t*>(data));
    }
  };

  // Fills one block of the value or the validity.
  CPLErr makeBlock(int block_y, float* values, std::uint8_t* valid) {
    const int width = nRasterXSize;
    const int rows = std::min(kBlockRows, nRasterYSize - block_y * kBlockRows);
    const std::size_t block = static_cast<std::size_t>(width) * kBlockRows;
    if (values) std::fill_n(values, block, kNaN);
    if (valid) std::fill_n(valid, block, std::uint8_t{0});
    // Source rows covered by this block.
    const int first = std::max(0, block_y * kBlockRows - pad_);
    const int last = std::min(source_.height, block_y * kBlockRows + rows - pad_);
    if (last <= first) return CE_None;
    line_.resize(static_cast<std::size_t>(source_.width) * (last - first));
    GDALRasterBand* band = source_.ds->GetRasterBand(source_.band);
    if (band->RasterIO(GF_Read, 0, first, source_.width, last - first, line_.data(), source_.width,
                       last - first, GDT_Float32, 0, 0, nullptr) != CE_None) {
      return CE_Failure;
    }
    long long invalid = 0;
    for (int r = first; r < last; ++r) {
      const std::size_t out_row =
          static_cast<std::size_t>(r + pad_ - block_y * kBlockRows) * width + pad_;
      const float* in = line_.data() + static_cast<std::size_t>(r - first) * source_.width;
      for (int c = 0; c < source_.width; ++c) {
        const float v = in[c];
        if (!std::isfinite(v) || (use_nodata_ && v == nodata_) ||
            (scaling_.zero_is_nodata && v == 0.0f)) {
          ++invalid;
          continue;
        }
        if (values) values[out_row + c] = static_cast<float>(v * scaling_.scale + scaling_.offset);
        if (valid) valid[out_row + c] = kValidPercent;
      }
    }
    invalid_read_ += invalid;
    return CE_None;
  }

  const RasterSource& source_;
  ValueScaling scaling_;
  bool use_nodata_;
  float nodata_;
  int pad_;
  double transform_[6];
  OGRSpatialReference srs_;
  std::vector<float> line_;
  std::atomic<long long> invalid_read_{0};
};

std::vector<std::uint8_t> rasterize(const std::vector<OGRGeometry*>& geometries,
                                    const TargetGrid& grid, bool all_touched,
                                    const std::string& what);

struct XY {
  double x, y;
};

// Area of the part of polygon `ring` (any simple ring, convex or not; first point not repeated)
// inside the rectangle [x0, x1] x [y0, y1]. Sutherland-Hodgman clipping against the four sides
// is exact for a convex clip window: a concave ring can leave zero-width slivers along the
// sides, which add no area. `a` and `b` are scratch space, kept by the caller between cells.
double clippedArea(const std::vector<XY>& ring, double x0, double y0, double x1, double y1,
                   std::vector<XY>& a, std::vector<XY>& b) {
  a = ring;
  // Keeps the points with sign * (coordinate - limit) >= 0, on x (axis 0) or y (axis 1).
  auto clip = [&](int axis, double limit, double sign) {
    b.clear();
    const std::size_t n = a.size();
    for (std::size_t i = 0; i < n; ++i) {
      const XY p = a[i], q = a[(i + 1) % n];
      const double dp = sign * ((axis == 0 ? p.x : p.y) - limit);
      const double dq = sign * ((axis == 0 ? q.x : q.y) - limit);
      if (dp >= 0) b.push_back(p);
      if ((dp >= 0) != (dq >= 0)) {
        const double t = dp / (dp - dq);
        b.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
      }
    }
    a.swap(b);
  };
  clip(0, x0, 1);
  clip(0, x1, -1);
  clip(1, y0, 1);
  clip(1, y1, -1);
  double twice = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const XY p = a[i], q = a[(i + 1) % a.size()];
    twice += p.x * q.y - q.x * p.y;
  }
  return std::abs(twice) / 2;
}

// The valid share of each cell when every source pixel is valid: the share of the cell the
// raster covers. Cells the outline crosses get their exact overlap area; the rest are 0 or 100.
// The overlaps are clipped here rather than with GEOS, whose Intersection() of the 128-point
// outline with each of the ~40000 crossed cells took half a second on the benchmark.
std::vector<std::uint8_t> coverageShare(const RasterSource& source, const TargetGrid& grid) {
  TransformPtr to_grid = makeTransform(source.srs, grid.srs);
  const std::unique_ptr<OGRGeometry> outline =
      transformed(*footprint(source), to_grid.get(), source.what);
  const std::unique_ptr<OGRGeometry> edge(outline->Boundary());
  const std::vector<std::uint8_t> crossed = rasterize({edge.get()}, grid, true, source.what);
  std::vector<std::uint8_t> share = rasterize({outline.get()}, grid, false, source.what);
  std::vector<XY> ring;
  const OGRLinearRing* exterior = outline->toPolygon()->getExteriorRing();
  for (int i = 0; i + 1 < exterior->getNumPoints(); ++i) {  // the last point repeats the first
    ring.push_back({exterior->getX(i), exterior->getY(i)});
  }
  std::vector<XY> scratch_a, scratch_b;
  const double cell_area = grid.cell * grid.cell;
  for (std::size_t i = 0; i < share.size(); ++i) {
    if (!crossed[i]) {
      share[i] = share[i] ? kValidPercent : 0;
      continue;
    }
    const int row = static_cast<int>(i / grid.cols), col = static_cast<int>(i % grid.cols);
    const double x0 = grid.min_x + col * grid.cell, y1 = grid.max_y - row * grid.cell;
    const double area =
        clippedArea(ring, x0, y1 - grid.cell, x0 + grid.cell, y1, scratch_a, scratch_b);
    share[i] = static_cast<std::uint8_t>(
        std::lround(std::clamp(area / cell_area, 0.0, 1.0) * kValidPercent));
  }
  return share;
}

// One GDAL warp of a single-band source onto a single-band grid dataset `dst` (MEM over a buffer,
// or a ChunkSink).
void warpInto(GDALDataset* src, GDALDataset* dst, Resampling resampling, const char* src_nodata,
              const char* dst_nodata, const ProgressFn& progress, double from, double to,
              const std::string& what) {
  const char* method = resampling == Resampling::Average    ? "average"
                       : resampling == Resampling::Bilinear ? "bilinear"
                                                            : "near";
  // Single-threaded like gdalwarp's default, so the benchmark against it is like for like (and
  // the kernel threads bought nothing on a busy machine). No -multi either: its I/O thread
  // allocates its chunk buffers in its own malloc arena, where they are mapped and faulted in
  // afresh each time (measured: 2.8x the page faults, +50% CPU on the benchmark). The 256 MB
  // chunks fix the chunking and so, through the approximate transformer, the results.
  const char* args[] = {"-r",         method,     "-srcnodata", src_nodata,
                        "-dstnodata", dst_nodata, "-wo",        "INIT_DEST=NO_DATA",
                        "-wm",        "256",      nullptr};
  QuietGdalErrors quiet;
  GDALWarpAppOptions* warp_options = GDALWarpAppOptionsNew(const_cast<char**>(args), nullptr);
  struct ProgressRange {
    const ProgressFn* fn;
    double from, to;
  } range{&progress, from, to};
  if (progress) {
    GDALWarpAppOptionsSetProgress(
        warp_options,
        [](double done, const char*, void* data) -> int {
          auto* r = static_cast<ProgressRange*>(data);
          return (*r->fn)(r->from + done * (r->to - r->from), "warp") ? TRUE : FALSE;
        },
        &range);
  }
  GDALDatasetH sources[] = {GDALDataset::ToHandle(src)};
  int usage_error = FALSE;
  GDALDatasetH result =
      GDALWarp(nullptr, GDALDataset::ToHandle(dst), 1, sources, warp_options, &usage_error);
  GDALWarpAppOptionsFree(warp_options);
  if (result == nullptr) throw InputError(what + ": reprojection failed: " + lastGdalMessage());
}

// Resamples one band onto the grid with GDAL's warper: the mean of the valid pixels, then the
// valid share by warping the validity mask the same way (average of 0/100). When the source
// turned out to have no invalid pixel at all, the share is only the raster's coverage of each
// cell, which the outline gives without a second pass over the pixels. With `on_chunk` the
// values go to it chunk by chunk (NaN where there are none) and WarpedBand::value stays empty.
WarpedBand warpBand(const RasterSource& source, const ValueScaling& scaling,
                    std::optional<double> nodata, const TargetGrid& grid, Resampling resampling,
                    const ProgressFn& progress, double progress_from, double progress_to,
                    const ChunkFn& on_chunk = {}) {
  GDALRasterBand* band = source.ds->GetRasterBand(source.band);
  int has_nodata = 0;
  const double file_nodata = band->GetNoDataValue(&has_nodata);
  const bool use_nodata = nodata.has_value() || has_nodata;
  const double nodata_value = nodata.has_value() ? nodata.value() : file_nodata;

  // Pixel size in metres, roughly, to know how many border pixels one cell can reach.
  double pixel = std::min(std::hypot(source.transform[1], source.transform[4]),
                          std::hypot(source.transform[2], source.transform[5]));
  if (source.srs.IsGeographic()) pixel *= 111320.0 * 0.5;  // cos(60 deg): safe at any latitude
  const int pad = std::min(256, static_cast<int>(std::ceil(grid.cell / std::max(pixel, 1e-9))) + 1);

  WarpedBand out;
  const std::size_t cells = static_cast<std::size_t>(grid.rows) * grid.cols;
  double grid_transform[6];
  grid.geoTransform(grid_transform);
  const double middle = (progress_from + progress_to) / 2;
  CleanedSource values(source, scaling, use_nodata, nodata_value, pad, CleanedSource::Shows::Value);
  {
    DatasetPtr dst;
    if (on_chunk) {
      dst.reset(new ChunkSink(grid, on_chunk));
    } else {
      out.value.assign(cells, kNaN);
      dst = memDataset(grid.cols, grid.rows, grid_transform, grid.wkt,
                       {{out.value.data(), GDT_Float32}});
    }
    warpInto(&values, dst.get(), resampling, "nan", "nan", progress, progress_from, middle,
             source.what);
  }
  if (values.invalidPixelsRead() == 0) {
    out.valid_percent = coverageShare(source, grid);
  } else {
    out.valid_percent.assign(cells, 0);
    // 255 never occurs in the mask: every pixel counts, so the average is the valid share.
    CleanedSource validity(source, scaling, use_nodata, nodata_value, pad,
                           CleanedSource::Shows::Validity);
    DatasetPtr dst = memDataset(grid.cols, grid.rows, grid_transform, grid.wkt,
                                {{out.valid_percent.data(), GDT_Byte}});
    warpInto(&validity, dst.get(), resampling, "255", "0", progress, middle, progress_to,
             source.what);
  }
  if (progress) progress(progress_to, "warp");
  return out;
}

// ---------------------------------------------------------------------------------------------
// Vectors

using Geometries = std::vector<std::unique_ptr<OGRGeometry>>;

// Every feature geometry of every layer, transformed into `to`. A layer without a CRS is taken
// as WGS84 longitude/latitude, which is what GeoJSON means.
Geometries readGeometries(const std::string& path, const std::string& what,
                          const OGRSpatialReference& to) {
  if (!fileExists(path)) throw InputError(what + ": file not found; check the path");
  QuietGdalErrors quiet;
  DatasetPtr ds(GDALDataset::Open(vectorPath(path).c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY));
  if (!ds) {
    throw InputError(what +
                     ": not a vector file OGR can read; give GeoJSON, shapefile, "
                     "GeoPackage, KML or a .zip of one");
  }
  Geometries out;
  const OGRSpatialReference wgs84 = detail::wgs84LonLat();
  for (OGRLayer* layer : ds->GetLayers()) {
    const OGRSpatialReference* layer_srs = layer->GetSpatialRef();
    TransformPtr transform = makeTransform(layer_srs ? *layer_srs : wgs84, to);
    if (!transform) {
      throw InputError(what + ": its CRS cannot be transformed to the task-map CRS; reproject it");
    }
    layer->ResetReading();
    for (auto& feature : *layer) {
      const OGRGeometry* geometry = feature->GetGeometryRef();
      if (!geometry || geometry->IsEmpty()) continue;
      out.push_back(transformed(*geometry, transform.get(), what));
    }
  }
  return out;
}

// The union of the polygons (linearised), or nullptr when there are none.
std::unique_ptr<OGRGeometry> polygonUnion(const Geometries& geometries) {
  auto collection = std::make_unique<OGRMultiPolygon>();
  for (const auto& g : geometries) {
    std::unique_ptr<OGRGeometry> linear(g->getLinearGeometry());
    if (!linear) continue;
    const OGRwkbGeometryType type = wkbFlatten(linear->getGeometryType());
    if (type == wkbPolygon) {
      collection->addGeometry(linear.get());
    } else if (type == wkbMultiPolygon || type == wkbGeometryCollection) {
      for (const OGRGeometry* part : *linear->toGeometryCollection()) {
        if (wkbFlatten(part->getGeometryType()) == wkbPolygon) collection->addGeometry(part);
      }
    }
  }
  if (collection->IsEmpty()) return nullptr;
  std::unique_ptr<OGRGeometry> merged(collection->UnionCascaded());
  if (!merged) return std::unique_ptr<OGRGeometry>(collection.release());
  return merged;
}

std::vector<std::uint8_t> rasterize(const std::vector<OGRGeometry*>& geometries,
                                    const TargetGrid& grid, bool all_touched,
                                    const std::string& what) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(grid.rows) * grid.cols, 0);
  if (geometries.empty()) return mask;
  double transform[6];
  grid.geoTransform(transform);
  DatasetPtr ds = memDataset(grid.cols, grid.rows, transform, grid.wkt, {{mask.data(), GDT_Byte}});
  int band = 1;
  std::vector<double> burn(geometries.size(), 1.0);
  std::vector<OGRGeometryH> handles;
  for (OGRGeometry* g : geometries) handles.push_back(OGRGeometry::ToHandle(g));
  const char* options[] = {all_touched ? "ALL_TOUCHED=TRUE" : "ALL_TOUCHED=FALSE", nullptr};
  QuietGdalErrors quiet;
  if (GDALRasterizeGeometries(GDALDataset::ToHandle(ds.get()), 1, &band,
                              static_cast<int>(handles.size()), handles.data(), nullptr, nullptr,
                              burn.data(), const_cast<char**>(options), nullptr,
                              nullptr) != CE_None) {
    throw InputError(what + ": cannot be rasterised: " + lastGdalMessage());
  }
  return mask;
}

// ---------------------------------------------------------------------------------------------
// Classification

struct Thresholds {
  std::vector<double> values;  // K+1
  std::string method;
};

void checkThresholds(const std::vector<double>& t, int levels, const std::string& option) {
  if (static_cast<int>(t.size()) != levels + 1) {
    throw InputError(option + ": " + std::to_string(t.size()) + " values given for " +
                     std::to_string(levels) + " levels; give " + std::to_string(levels + 1) +
                     " strictly increasing values (the non-task floor, the level boundaries, "
                     "the upper cap or inf)");
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (std::isnan(t[i]) || (i > 0 && !(t[i] > t[i - 1]))) {
      throw InputError(option + ": values " + joinNumbers(t) +
                       " are not strictly increasing; give them from the non-task floor up");
    }
  }
}

// Level of a value under thresholds t (K+1 values); 0 for non-task. Bins are [t_i, t_i+1): a
// value on a boundary belongs to the higher bin, and the paper's 410000 is priority I.
int classify(double v, const std::vector<double>& t, bool invert) {
  const int levels = static_cast<int>(t.size()) - 1;
  if (!(v >= t.front()) || v > t.back()) return 0;
  const int bin = static_cast<int>(std::upper_bound(t.begin(), t.end() - 1, v) - t.begin()) - 1;
  return invert ? bin + 1 : levels - bin;
}

// Merges priority patches smaller than min_cells (8-connected) into the level most common on
// their border, or drops them to non-task when no priority cell touches them. Repeated because a
// merge can make a patch big enough or leave another one isolated.
int mergeSmallPatches(std::vector<std::uint8_t>& levels_of, int rows, int cols, int levels,
                      int min_cells) {
  int merged = 0;
  for (int pass = 0; pass < 8; ++pass) {
    bool changed = false;
    for (int level = 1; level <= levels; ++level) {
      cv::Mat mask(rows, cols, CV_8U);
      for (int i = 0; i < rows * cols; ++i) mask.data[i] = levels_of[i] == level ? 1 : 0;
      cv::Mat labels, stats, centroids;
      const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
      for (int id = 1; id < count; ++id) {
        if (stats.at<int>(id, cv::CC_STAT_AREA) >= min_cells) continue;
        const int left = stats.at<int>(id, cv::CC_STAT_LEFT);
        const int top = stats.at<int>(id, cv::CC_STAT_TOP);
        const int width = stats.at<int>(id, cv::CC_STAT_WIDTH);
        const int height = stats.at<int>(id, cv::CC_STAT_HEIGHT);
        std::vector<int> votes(levels + 1, 0);
        for (int r = std::max(0, top - 1); r < std::min(rows, top + height + 1); ++r) {
          for (int c = std::max(0, left - 1); c < std::min(cols, left + width + 1); ++c) {
            const int neighbour = levels_of[r * cols + c];
            if (neighbour == 0 || neighbour == level || labels.at<int>(r, c) == id) continue;
            // Only cells that touch the patch vote.
            bool touches = false;
            for (int dr = -1; dr <= 1 && !touches; ++dr) {
              for (int dc = -1; dc <= 1 && !touches; ++dc) {
                const int rr = r + dr, cc = c + dc;
                touches =
                    rr >= 0 && rr < rows && cc >= 0 && cc < cols && labels.at<int>(rr, cc) == id;
              }
            }
            if (touches) ++votes[neighbour];
          }
        }
        int best = 0;
        for (int k = 1; k <= levels; ++k) {
          // Ties go to the level closer to the patch's own, then to the higher priority.
          if (votes[k] > votes[best] || (best != 0 && votes[k] == votes[best] && votes[k] > 0 &&
                                         std::abs(k - level) < std::abs(best - level))) {
            best = k;
          }
        }
        for (int r = top; r < top + height; ++r) {
          for (int c = left; c < left + width; ++c) {
            if (labels.at<int>(r, c) == id)
              levels_of[r * cols + c] = static_cast<std::uint8_t>(best);
          }
        }
        ++merged;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return merged;
}

std::string isoTime(std::time_t t) {
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return text;
}

void recordFile(std::map<std::string, std::string>& meta, const std::string& key,
                const std::string& path) {
  std::error_code ec;
  meta[key] = std::filesystem::absolute(path, ec).lexically_normal().string();
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0) {
    meta[key + "_size_bytes"] = std::to_string(info.st_size);
    meta[key + "_modified"] = isoTime(info.st_mtime);
  }
}

std::string lonLatText(LonLat p) {
  return number(p.lon) + "," + number(p.lat);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::vector<double> paperThresholds() {
  return {100000.0, 230000.0, 410000.0, kInf};
}

const char* indexName(ChlorophyllIndex index) {
  switch (index) {
    case ChlorophyllIndex::None:
      return "none";
    case ChlorophyllIndex::CIRedEdge:
      return "cire";
    case ChlorophyllIndex::NDRE:
      return "ndre";
    case ChlorophyllIndex::NDVI:
      return "ndvi";
    case ChlorophyllIndex::MTCI:
      return "mtci";
    case ChlorophyllIndex::CCC:
      return "ccc";
  }
  return "none";
}

ChlorophyllIndex parseIndex(const std::string& name) {
  for (ChlorophyllIndex i :
       {ChlorophyllIndex::None, ChlorophyllIndex::CIRedEdge, ChlorophyllIndex::NDRE,
        ChlorophyllIndex::NDVI, ChlorophyllIndex::MTCI, ChlorophyllIndex::CCC}) {
    if (name == indexName(i)) return i;
  }
  throw InputError("--index '" + name + "' is not known; use cire, ndre, ndvi, mtci or ccc");
}

Resampling parseResampling(const std::string& name) {
  if (name == "average") return Resampling::Average;
  if (name == "bilinear") return Resampling::Bilinear;
  if (name == "nearest") return Resampling::Nearest;
  throw InputError("--resampling '" + name + "' is not known; use average, bilinear or nearest");
}

BandSource parseBandSource(const std::string& text, const std::string& option) {
  BandSource source{text, 1};
  const std::size_t colon = text.rfind(':');
  if (colon != std::string::npos && colon + 1 < text.size() &&
      text.find_first_not_of("0123456789", colon + 1) == std::string::npos) {
    source.path = text.substr(0, colon);
    source.band = std::stoi(text.substr(colon + 1));
  }
  if (source.path.empty()) {
    throw InputError(option + " '" + text + "': give a raster file or FILE:BAND");
  }
  return source;
}

LonLat parseLonLat(const std::string& text, const std::string& option) {
  LonLat p;
  char comma = 0;
  std::istringstream in(text);
  if (!(in >> p.lon >> comma >> p.lat) || comma != ',' || !(in >> std::ws).eof() ||
      std::abs(p.lon) > 180 || std::abs(p.lat) > 90) {
    // A latitude above 90 that would be a fine longitude is a LAT,LON pair.
    const bool swapped = std::abs(p.lat) > 90 && std::abs(p.lat) <= 180 && std::abs(p.lon) <= 90;
    throw InputError(option + " '" + text +
                     "': give WGS84 longitude,latitude in degrees, e.g. 125.35,43.88" +
                     (swapped ? " (this looks like LAT,LON: give LONGITUDE,LATITUDE)" : ""));
  }
  return p;
}

std::vector<double> parseThresholds(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || std::isnan(v)) {
      throw InputError(option + " '" + text + "': '" + item +
                       "' is not a number; give comma-separated values such as "
                       "100000,230000,410000,inf");
    }
    values.push_back(v);
  }
  return values;
}

int utmEpsgFor(double lon, double lat) {
  const int zone = std::clamp(static_cast<int>(std::floor((lon + 180.0) / 6.0)) + 1, 1, 60);
  return (lat >= 0 ? 32600 : 32700) + zone;
}

namespace {

// A station or start given by the user, in the grid's CRS.
struct Place {
  grid::PointXY xy;
  std::string what;              // how the message names it
  std::optional<LonLat> given;   // the coordinates as typed, for the LAT,LON hint
  bool station = true;           // false: the start
};

// How far outside the area a station or start may be and still grow the grid to hold it.
constexpr double kMaxPlaceDistanceM = 1000.0;

// Distance from `p` to the rectangle `e` (0 inside); NaN coordinates are infinitely far.
double distanceOutside(const OGREnvelope& e, grid::PointXY p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::numeric_limits<double>::infinity();
  const double dx = std::max({e.MinX - p.x, 0.0, p.x - e.MaxX});
  const double dy = std::max({e.MinY - p.y, 0.0, p.y - e.MaxY});
  return std::hypot(dx, dy);
}

}  // namespace

grid::TaskMap buildTaskMap(const TaskMapOptions& given, const ProgressFn& progress) {
  GDALAllRegister();
  // CCC from the network is in ug/cm^2, not the paper's unknown unit: its levels come from
  // quantiles (the paper's own method, section 5) unless thresholds are given.
  const bool ccc_index = given.index == ChlorophyllIndex::CCC;
  TaskMapOptions options = given;
  if (ccc_index && options.thresholds.empty()) options.quantiles = true;
  // A single value per pixel to warp and classify: a CCC product, or CCC computed per pixel.
  const bool single_value = options.index == ChlorophyllIndex::None || ccc_index;
  auto report = [&](double fraction, const std::string& stage) {
    if (progress && !progress(fraction, stage)) throw InputError("cancelled by the user");
  };

  // -- Plain option checks first: they are cheap and need no file.
  if (!(options.cell_size > 0) || !std::isfinite(options.cell_size)) {
    throw InputError("--cell-size " + number(options.cell_size) +
                     ": the cell size must be a positive number of metres, e.g. 20");
  }
  if (options.levels < 1 || options.levels > grid::kMaxLevels) {
    throw InputError("--levels " + std::to_string(options.levels) + ": give 1.." +
                     std::to_string(grid::kMaxLevels) + " priority levels");
  }
  if (!(options.min_valid >= 0 && options.min_valid <= 1)) {
    throw InputError("--min-valid " + number(options.min_valid) + ": give a share in 0..1");
  }
  if (options.min_patch_cells < 0) {
    throw InputError("--min-patch-cells: give 0 (off) or a positive number of cells");
  }
  if (!(options.obstacle_buffer >= 0) || !std::isfinite(options.obstacle_buffer)) {
    throw InputError("--obstacle-buffer: give a safety margin of 0 or more metres");
  }
  if (!options.thresholds.empty()) {
    checkThresholds(options.thresholds, options.levels, "--thresholds");
  } else if (!options.quantiles) {
    if (options.index != ChlorophyllIndex::None) {
      throw InputError(std::string("--index ") + indexName(options.index) +
                       ": the paper's CCC thresholds do not fit an index; add --quantiles or "
                       "--thresholds");
    }
    if (options.levels != 3) {
      throw InputError("--levels " + std::to_string(options.levels) +
                       ": the paper's thresholds define 3 levels; add --quantiles or --thresholds "
                       "with " +
                       std::to_string(options.levels + 1) + " values");
    }
  }

  // -- Open the rasters.
  std::vector<std::pair<std::string, BandSource>> wanted;  // option name, source
  if (ccc_index) {
    // Opened, checked and evaluated at the bands' own resolution below, once the AOI is known.
    wanted = cccBandSources(options);
  } else if (options.index == ChlorophyllIndex::None) {
    if (options.input.empty()) throw InputError("INPUT: give the CCC raster to classify");
    wanted.push_back({"INPUT", {options.input, options.band}});
  } else {
    std::vector<std::pair<std::string, const BandSource*>> needed;
    switch (options.index) {
      case ChlorophyllIndex::CIRedEdge:
      case ChlorophyllIndex::NDRE:
        needed = {{"--b5", &options.b5}, {"--b8a", &options.b8a}};
        break;
      case ChlorophyllIndex::NDVI:
        needed = {{"--b4", &options.b4}, {"--b8", &options.b8}};
        break;
      case ChlorophyllIndex::MTCI:
        needed = {{"--b4", &options.b4}, {"--b5", &options.b5}, {"--b6", &options.b6}};
        break;
      case ChlorophyllIndex::None:
      case ChlorophyllIndex::CCC:
        break;
    }
    for (const auto& [name, source] : needed) {
      if (source->empty()) {
        std::string list;
        for (const auto& n : needed) list += (list.empty() ? "" : " ") + n.first;
        throw InputError(std::string("--index ") + indexName(options.index) + " needs " + list +
                         "; " + name + " is missing (a file, or FILE:BAND of a stack)");
      }
      wanted.push_back({name, *source});
    }
  }
  std::vector<RasterSource> rasters;
  for (const auto& [name, source] : wanted) {
    if (ccc_index) break;
    const bool is_input = name == "INPUT";
    rasters.push_back(openRaster(source.path, source.band,
                                 is_input ? source.path : name + " " + source.path,
                                 is_input ? "--band" : name + " FILE:"));
  }
  report(0.02, "open");

  // -- The area: the AOI or the raster footprint(s), in WGS84 to choose the CRS.
  const OGRSpatialReference wgs84 = detail::wgs84LonLat();
  std::unique_ptr<OGRGeometry> aoi_wgs84;
  if (!options.aoi.empty()) {
    Geometries geometries = readGeometries(options.aoi, options.aoi, wgs84);
    aoi_wgs84 = polygonUnion(geometries);
    if (!aoi_wgs84) {
      throw InputError(options.aoi +
                       ": the field boundary has no polygons; give a polygon "
                       "layer (points and lines cannot bound a field)");
    }
  }
  // -- CCC per pixel, on the bands' own grid; it then stands for the input raster.
  CccRaster ccc;
  if (ccc_index) {
    ccc = computeCccRaster(options, aoi_wgs84.get(), [&](double done) {
      return !progress || progress(0.02 + 0.03 * done, "ccc");
    });
    RasterSource source;
    source.what = "--index ccc";
    source.path = wanted.front().second.path;
    source.ds = std::move(ccc.ds);
    const OGRSpatialReference* srs = source.ds->GetSpatialRef();
    source.srs = *srs;
    source.srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    source.ds->GetGeoTransform(source.transform);
    source.width = source.ds->GetRasterXSize();
    source.height = source.ds->GetRasterYSize();
    if (!ccc.metadata.count("ccc_min")) {  // no pixel with a value
      throw InputError("--index ccc: no pixel" + std::string(aoi_wgs84 ? " in the AOI" : "") +
                       " has a valid CCC (" + ccc.metadata["ccc_invalid_pixels"] +
                       " invalid: outside the network's definition domain, clouds or no "
                       "data); check the bands, their scaling (--scale/--offset) and the angles");
    }
    rasters.push_back(std::move(source));
  }
  std::unique_ptr<OGRGeometry> footprint_wgs84;
  for (const RasterSource& r : rasters) {
    TransformPtr to_wgs84 = makeTransform(r.srs, wgs84);
    if (!to_wgs84) throw InputError(r.what + ": its CRS cannot be transformed to WGS84");
    auto outline = transformed(*footprint(r), to_wgs84.get(), r.what);
    footprint_wgs84 =
        footprint_wgs84 ? std::unique_ptr<OGRGeometry>(footprint_wgs84->Intersection(outline.get()))
                        : std::move(outline);
  }
  const OGRGeometry& area_wgs84 = aoi_wgs84 ? *aoi_wgs84 : *footprint_wgs84;
  OGREnvelope area_envelope;
  area_wgs84.getEnvelope(&area_envelope);

  // -- The target CRS.
  TargetGrid grid;
  grid.cell = options.cell_size;
  if (options.crs == "auto") {
    const double lon = (area_envelope.MinX + area_envelope.MaxX) / 2;
    const double lat = (area_envelope.MinY + area_envelope.MaxY) / 2;
    grid.definition = "EPSG:" + std::to_string(utmEpsgFor(lon, lat));
  } else {
    grid.definition = options.crs;
  }
  grid.wkt = grid::crsToWkt(grid.definition, "--crs");
  grid.srs.importFromWkt(grid.wkt.c_str());
  grid.srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (!grid.srs.IsProjected() || std::abs(grid.srs.GetLinearUnits() - 1.0) > 1e-9) {
    throw InputError("--crs " + grid.definition +
                     ": the task map needs a projected CRS in metres (a UTM zone); use auto");
  }
  // A UTM zone far from the area distorts distances and areas (a 125 E field in zone 1 comes out
  // at twice its width): accepted, since it may be the farm's convention, but said.
  std::vector<std::string> warnings;
  {
    int north = 0;
    const int zone = grid.srs.GetUTMZone(&north);
    const double lon = (area_envelope.MinX + area_envelope.MaxX) / 2;
    const int area_zone = utmEpsgFor(lon, 0.0) - 32600;
    const int apart = std::min(std::abs(zone - area_zone), 60 - std::abs(zone - area_zone));
    if (zone != 0 && apart > 2) {
      warnings.push_back("--crs " + grid.definition + " is UTM zone " + std::to_string(zone) +
                         ", " + std::to_string(apart) + " zones from the area's zone " +
                         std::to_string(area_zone) +
                         "; distances and areas will be distorted (use --crs auto)");
    }
  }

  // -- The grid's extent, snapped to the cell size.
  TransformPtr wgs84_to_grid = makeTransform(wgs84, grid.srs);
  std::unique_ptr<OGRGeometry> aoi;
  if (aoi_wgs84) aoi = transformed(*aoi_wgs84, wgs84_to_grid.get(), options.aoi);
  std::unique_ptr<OGRGeometry> raster_area;
  for (const RasterSource& r : rasters) {
    TransformPtr to_grid = makeTransform(r.srs, grid.srs);
    auto outline = transformed(*footprint(r), to_grid.get(), r.what);
    raster_area = raster_area
                      ? std::unique_ptr<OGRGeometry>(raster_area->Intersection(outline.get()))
                      : std::move(outline);
  }
  if (aoi && !aoi->Intersects(raster_area.get())) {
    throw InputError(options.aoi + ": the field boundary does not overlap the raster " +
                     rasters.front().what + "; check that they cover the same place");
  }
  OGREnvelope extent;
  (aoi ? aoi.get() : raster_area.get())->getEnvelope(&extent);
  const double width_m = extent.MaxX - extent.MinX;
  const double height_m = extent.MaxY - extent.MinY;
  if (grid.cell > width_m || grid.cell > height_m) {
    throw InputError("--cell-size " + number(grid.cell) + ": larger than the area (" +
                     number(std::round(width_m)) + " m x " + number(std::round(height_m)) +
                     " m); choose a smaller cell size");
  }

  // -- Stations and start, in the grid's CRS. One a little outside the area (a farm track beside
  // the field, a yard across the road) grows the grid to hold it, with non-task cells between;
  // farther away it is refused below, as a likely mistake (a swapped LAT,LON, another field).
  std::vector<Place> places;
  for (const std::string& path : options.station_files) {
    int points = 0;
    for (const auto& g : readGeometries(path, path, grid.srs)) {
      std::vector<const OGRPoint*> found;
      if (wkbFlatten(g->getGeometryType()) == wkbPoint) {
        found.push_back(g->toPoint());
      } else if (wkbFlatten(g->getGeometryType()) == wkbMultiPoint) {
        for (const OGRGeometry* part : *g->toMultiPoint()) found.push_back(part->toPoint());
      }
      for (const OGRPoint* point : found) {
        ++points;
        places.push_back({{point->getX(), point->getY()},
                          path + ": station " + std::to_string(points), std::nullopt, true});
      }
    }
    if (points == 0) {
      throw InputError(path + ": no points in the charging-station file; give a point layer");
    }
  }
  auto projected = [&](LonLat p) {
    double x = p.lon, y = p.lat;
    if (!wgs84_to_grid->Transform(1, &x, &y)) return grid::PointXY{NAN, NAN};
    return grid::PointXY{x, y};
  };
  for (LonLat p : options.stations) {
    places.push_back({projected(p), "--station " + lonLatText(p), p, true});
  }
  if (options.start) {
    places.push_back(
        {projected(*options.start), "--start " + lonLatText(*options.start), *options.start, false});
  }
  const OGREnvelope area_extent = extent;
  for (const Place& place : places) {
    if (distanceOutside(area_extent, place.xy) <= kMaxPlaceDistanceM) {
      extent.Merge(place.xy.x, place.xy.y);
    }
  }

  // Snapped outwards to whole cells. The tolerance keeps an edge that lies on a cell multiple
  // (an AOI drawn on the grid) from gaining an empty row through rounding in the reprojection.
  const double snap = 1e-6;
  grid.min_x = std::floor(extent.MinX / grid.cell + snap) * grid.cell;
  grid.max_y = std::ceil(extent.MaxY / grid.cell - snap) * grid.cell;
  grid.cols = static_cast<int>(std::llround(
      (std::ceil(extent.MaxX / grid.cell - snap) * grid.cell - grid.min_x) / grid.cell));
  grid.rows = static_cast<int>(std::llround(
      (grid.max_y - std::floor(extent.MinY / grid.cell + snap) * grid.cell) / grid.cell));
  if (static_cast<double>(grid.rows) * grid.cols > 4.0e8) {
    throw InputError("--cell-size " + number(grid.cell) + ": the grid would have " +
                     std::to_string(grid.rows) + " x " + std::to_string(grid.cols) +
                     " cells; choose a larger cell size or a smaller --aoi");
  }

  // -- Thresholds, when the data does not decide them: then a single band can be classified
  // chunk by chunk as the warper writes it, and no whole-grid float raster is ever kept.
  Thresholds thresholds;
  if (options.quantiles) {
    // Computed from the values below.
  } else if (!options.thresholds.empty()) {
    thresholds.values = options.thresholds;
    thresholds.method = "given (--thresholds)";
  } else {
    thresholds.values = paperThresholds();
    thresholds.method = "paper CCC thresholds (Fu et al. 2025, section 2.1)";
  }
  // Each cell's level (0 for non-task) by its value alone, or kNoValue where the value is NaN
  // (no valid pixel, or an index that is undefined there); the valid share and the AOI are
  // applied afterwards.
  constexpr std::uint8_t kNoValue = 0xff;
  auto levelOfValue = [&](float v) {
    return std::isfinite(v)
               ? static_cast<std::uint8_t>(classify(v, thresholds.values, options.invert))
               : kNoValue;
  };

  // -- Warp every band onto the grid and compute the value to classify.
  const std::size_t cells = static_cast<std::size_t>(grid.rows) * grid.cols;
  std::vector<std::uint8_t> level_of;
  std::vector<std::uint8_t> valid_percent;
  std::vector<float> value;
  if (single_value && !options.quantiles) {
    // Chunks the warper skips (no source pixel in them) are never written: they stay kNoValue.
    level_of.assign(cells, kNoValue);
    const ChunkFn classify_chunk = [&](int x, int y, int w, int h, const float* values) {
      for (int r = 0; r < h; ++r) {
        std::uint8_t* out = level_of.data() + static_cast<std::size_t>(y + r) * grid.cols + x;
        const float* in = values + static_cast<std::size_t>(r) * w;
        for (int c = 0; c < w; ++c) out[c] = levelOfValue(in[c]);
      }
    };
    const RasterSource& r = rasters.front();
    // Computed CCC is already physical, with NaN for invalid pixels: --scale, --offset and
    // --nodata were the bands'.
    valid_percent =
        warpBand(r,
                 ccc_index ? ValueScaling{}
                           : withOverrides(taggedScaling(r.ds->GetRasterBand(r.band)), options),
                 ccc_index ? std::nullopt : options.nodata, grid, options.resampling, progress,
                 0.05, 0.85, classify_chunk)
            .valid_percent;
  } else {
    std::vector<WarpedBand> warped;
    for (std::size_t i = 0; i < rasters.size(); ++i) {
      const RasterSource& r = rasters[i];
      const ValueScaling scaling =
          ccc_index ? ValueScaling{}
                    : withOverrides(options.index == ChlorophyllIndex::None
                                        ? taggedScaling(r.ds->GetRasterBand(r.band))
                                        : reflectanceScaling(r.ds->GetRasterBand(r.band)),
                                    options);
      const double from = 0.05 + 0.8 * i / rasters.size();
      const double to = 0.05 + 0.8 * (i + 1) / rasters.size();
      warped.push_back(warpBand(r, scaling, ccc_index ? std::nullopt : options.nodata, grid,
                                options.resampling, progress, from, to));
    }
    if (single_value) {
      value = std::move(warped[0].value);
      valid_percent = std::move(warped[0].valid_percent);
    } else {
      value.assign(cells, kNaN);
      valid_percent.assign(cells, 0);
      for (std::size_t c = 0; c < cells; ++c) {
        std::uint8_t share = 255;
        for (const WarpedBand& w : warped) share = std::min(share, w.valid_percent[c]);
        valid_percent[c] = share;
        auto band = [&](std::size_t k) { return static_cast<double>(warped[k].value[c]); };
        double v = NAN;
        // Band order is that of `needed` above.
        switch (options.index) {
          case ChlorophyllIndex::CIRedEdge:
            v = band(1) / band(0) - 1.0;
            break;
          case ChlorophyllIndex::NDRE:
            v = (band(1) - band(0)) / (band(1) + band(0));
            break;
          case ChlorophyllIndex::NDVI:
            v = (band(1) - band(0)) / (band(1) + band(0));
            break;
          case ChlorophyllIndex::MTCI:
            v = (band(2) - band(1)) / (band(1) - band(0));
            break;
          case ChlorophyllIndex::None:
          case ChlorophyllIndex::CCC:
            break;
        }
        value[c] = std::isfinite(v) ? static_cast<float>(v) : kNaN;
      }
    }
  }
  report(0.86, "classify");

  // -- Which cells may be classified: enough valid pixels, and inside the AOI.
  std::vector<std::uint8_t> inside;
  if (aoi) {
    // Cell centres decide, not all-touched: a cell mostly outside the boundary is not sprayed.
    inside = rasterize({aoi.get()}, grid, false, options.aoi);
  }
  const double min_percent = options.min_valid * 100.0 - 1e-9;
  auto usable = [&](std::size_t c) {
    return std::isfinite(value[c]) && valid_percent[c] >= min_percent && (!aoi || inside[c]);
  };

  // -- Thresholds from the data. The cells cropped away below are all NaN or outside the AOI,
  // so they would not count here either.
  std::string quantile_warning;
  if (options.quantiles) {
    // No --floor means no floor: every valid cell is a task cell. The paper's CCC floor would
    // be in another unit than an index or a rescaled band, and naming a floor the user never
    // gave in an error helps nobody.
    const double floor = options.floor                 ? *options.floor
                         : !options.thresholds.empty() ? options.thresholds.front()
                                                       : -kInf;
    const double cap = options.thresholds.empty() ? kInf : options.thresholds.back();
    std::vector<float> above;
    for (std::size_t c = 0; c < cells; ++c) {
      if (usable(c) && value[c] >= floor && value[c] <= cap) above.push_back(value[c]);
    }
    if (above.empty()) {
      throw InputError(std::isfinite(floor) ? "--floor " + number(floor) +
                                                  ": no cell reaches the non-task floor; lower "
                                                  "--floor or check the input"
                                            : rasters.front().what +
                                                  ": no valid cell to classify; check the input "
                                                  "and --nodata");
    }
    thresholds.values.push_back(floor);
    for (int k = 1; k < options.levels; ++k) {
      const std::size_t at = above.size() * k / options.levels;
      std::nth_element(above.begin(), above.begin() + at, above.end());
      thresholds.values.push_back(above[at]);
    }
    thresholds.values.push_back(cap);
    // Heavily tied data can repeat a quantile; nudge it up so the bins stay well-formed.
    for (std::size_t i = 1; i + 1 < thresholds.values.size(); ++i) {
      if (!(thresholds.values[i] > thresholds.values[i - 1])) {
        thresholds.values[i] = std::nextafter(static_cast<float>(thresholds.values[i - 1]), kInf);
      }
    }
    thresholds.method =
        "equal-count quantiles of " + std::to_string(above.size()) +
        (std::isfinite(floor) ? " cells at or above the floor"
                              : " valid cells (no --floor: every valid cell is a task cell)");
    // Classes whose boundaries lie closer than a few percent of the values' spread are noise,
    // not crop: say so rather than plan priorities on them.
    const auto [lowest, highest] = std::minmax_element(above.begin(), above.end());
    const double spread = static_cast<double>(*highest) - *lowest;
    for (std::size_t i = 1; i + 2 < thresholds.values.size(); ++i) {
      const double gap = thresholds.values[i + 1] - thresholds.values[i];
      if (spread > 0 && gap < 0.02 * spread) {
        quantile_warning = "levels " + std::to_string(i) + " and " + std::to_string(i + 1) +
                           " are split by only " + number(gap) + " (" +
                           number(100.0 * gap / spread) +
                           " % of the value range): the classes may be noise; use fewer "
                           "--levels or fixed --thresholds";
        break;
      }
    }
  }
  if (level_of.empty()) {
    level_of.resize(cells);
    for (std::size_t c = 0; c < cells; ++c) level_of[c] = levelOfValue(value[c]);
    value = {};
  }

  // Without an AOI the extent is that of the valid data: trim empty rows and columns.
  int top = grid.rows, bottom = -1, left = grid.cols, right = -1;
  for (int r = 0; r < grid.rows; ++r) {
    const std::uint8_t* row = level_of.data() + static_cast<std::size_t>(r) * grid.cols;
    const std::uint8_t* row_inside =
        aoi ? inside.data() + static_cast<std::size_t>(r) * grid.cols : nullptr;
    int first = -1, last = -1;
    for (int c = 0; c < grid.cols; ++c) {
      if (row[c] == kNoValue || (row_inside && !row_inside[c])) continue;
      if (first < 0) first = c;
      last = c;
    }
    if (first < 0) continue;
    top = std::min(top, r), bottom = std::max(bottom, r);
    left = std::min(left, first), right = std::max(right, last);
  }
  if (bottom < 0) {
    throw InputError(rasters.front().what +
                     ": every pixel in the area is nodata (nodata value, "
                     "NaN or inf); check --band, --nodata and --aoi");
  }
  // The trim keeps the stations and the start that grew the grid.
  for (const Place& place : places) {
    const double col = std::floor((place.xy.x - grid.min_x) / grid.cell);
    const double row = std::floor((grid.max_y - place.xy.y) / grid.cell);
    if (!(row >= 0 && row < grid.rows && col >= 0 && col < grid.cols)) continue;
    top = std::min(top, int(row)), bottom = std::max(bottom, int(row));
    left = std::min(left, int(col)), right = std::max(right, int(col));
  }

  // -- Classify: a level only where the share of valid pixels is enough, inside the AOI.
  for (std::size_t c = 0; c < cells; ++c) {
    const std::uint8_t level = level_of[c];
    level_of[c] = level != kNoValue && valid_percent[c] >= min_percent && (!aoi || inside[c])
                      ? level
                      : std::uint8_t{0};
  }
  valid_percent = {};
  inside = {};
  if (!aoi && (top > 0 || left > 0 || bottom < grid.rows - 1 || right < grid.cols - 1)) {
    const int rows = bottom - top + 1, cols = right - left + 1;
    // In place: every row moves to an earlier (or the same) position.
    for (int r = 0; r < rows; ++r) {
      std::memmove(level_of.data() + static_cast<std::size_t>(r) * cols,
                   level_of.data() + static_cast<std::size_t>(r + top) * grid.cols + left, cols);
    }
    level_of.resize(static_cast<std::size_t>(rows) * cols);
    level_of.shrink_to_fit();
    grid.min_x += left * grid.cell;
    grid.max_y -= top * grid.cell;
    grid.rows = rows;
    grid.cols = cols;
  }
  const std::size_t grid_cells = static_cast<std::size_t>(grid.rows) * grid.cols;
  int merged_patches = 0;
  if (options.min_patch_cells > 1) {
    merged_patches =
        mergeSmallPatches(level_of, grid.rows, grid.cols, options.levels, options.min_patch_cells);
  }
  report(0.9, "obstacles");

  grid::TaskMap map(grid.rows, grid.cols, options.levels);
  map.geo().crs_wkt = grid.wkt;
  map.geo().crs_definition = grid.definition;
  map.geo().origin_x = grid.min_x;
  map.geo().origin_y = grid.max_y;
  map.geo().cell_size = grid.cell;
  // Final codes are settled here first (in the levels' buffer), and copied into the map only
  // once the start and the stations are known (the map refuses a task cell under its start).
  std::vector<std::uint8_t>& code = level_of;

  // -- Obstacles.
  for (const std::string& path : options.obstacles) {
    Geometries geometries = readGeometries(path, path, grid.srs);
    std::vector<std::unique_ptr<OGRGeometry>> buffered;
    std::vector<OGRGeometry*> burn;
    for (auto& g : geometries) {
      if (options.obstacle_buffer > 0) {
        buffered.emplace_back(g->Buffer(options.obstacle_buffer, 8));
        if (buffered.back()) burn.push_back(buffered.back().get());
      } else {
        burn.push_back(g.get());
      }
    }
    const std::vector<std::uint8_t> mask = rasterize(burn, grid, true, path);
    for (std::size_t c = 0; c < grid_cells; ++c) {
      if (mask[c]) code[c] = grid::TaskMap::kObstacleCode;
    }
  }

  // -- Stations and start. They take their cell out of the task area.
  auto placeLonLat = [&](LonLat p) { return map.geo().cellAt(projected(p)); };
  auto checkPlace = [&](grid::Cell cell, const std::string& what, const std::string& hint = "") {
    if (!map.inBounds(cell)) {
      throw InputError(what + ": outside the task-map grid (" + std::to_string(map.rows()) + " x " +
                       std::to_string(map.cols()) + " cells) and more than " +
                       number(kMaxPlaceDistanceM) + " m from the area; place it nearer" + hint);
    }
    if (code[map.index(cell)] == grid::TaskMap::kObstacleCode) {
      throw InputError(what + ": on an obstacle cell (row " + std::to_string(cell.row) + ", col " +
                       std::to_string(cell.col) + "); move it off the obstacle");
    }
    code[map.index(cell)] = 0;
  };
  // A point given as LAT,LON lands far away; when the swapped pair falls on the grid, say so.
  auto lonLatHint = [&](const std::optional<LonLat>& given) {
    if (!given || !(std::abs(given->lon) <= 90.0)) return std::string();
    const LonLat p = *given;
    return map.inBounds(placeLonLat({p.lat, p.lon}))
               ? std::string("; swapped, ") + lonLatText({p.lat, p.lon}) +
                     " is on the grid: give LONGITUDE,LATITUDE"
               : std::string();
  };
  std::vector<std::pair<grid::Cell, std::string>> stations;
  std::vector<std::string> hints;  // per station: the LAT,LON hint of a --station
  for (const Place& place : places) {
    if (!place.station) continue;
    stations.push_back({map.geo().cellAt(place.xy), place.what});
    hints.push_back(lonLatHint(place.given));
  }
  std::vector<grid::Cell> station_cells;
  for (std::size_t i = 0; i < stations.size(); ++i) {
    const auto& [cell, what] = stations[i];
    checkPlace(cell, what, hints[i]);
    // Two stations in one cell count once.
    if (std::find(station_cells.begin(), station_cells.end(), cell) == station_cells.end()) {
      station_cells.push_back(cell);
    }
  }
  std::string start_source;
  std::optional<grid::Cell> start;
  if (options.start) {
    const std::string what = "--start " + lonLatText(*options.start);
    start = placeLonLat(*options.start);
    checkPlace(*start, what, lonLatHint(options.start));
    start_source = what;
  } else if (!station_cells.empty()) {
    start = station_cells.front();
    start_source = "first charging station";
  } else {
    // No station and no start: the home base is the free (non-task, non-obstacle) cell nearest
    // the centre of the task cells (a track or a gap in the crop), so that every sortie starts
    // close to its work and a full battery reaches the whole field from it; in a grid of task
    // cells only, the grid-edge cell nearest that centre, taken out of the task area (as --start
    // would). Ties go to the first cell in row order.
    double sum_row = 0, sum_col = 0, task_cells = 0;
    for (std::size_t c = 0; c < grid_cells; ++c) {
      if (code[c] != 0 && code[c] != grid::TaskMap::kObstacleCode) {
        sum_row += static_cast<double>(c / grid.cols);
        sum_col += static_cast<double>(c % grid.cols);
        ++task_cells;
      }
    }
    const double centre_row = task_cells > 0 ? sum_row / task_cells : 0.0;
    const double centre_col = task_cells > 0 ? sum_col / task_cells : 0.0;
    auto nearest = [&](auto&& eligible) {
      std::optional<grid::Cell> best;
      double best_d2 = 0;
      for (std::size_t c = 0; c < grid_cells; ++c) {
        const grid::Cell cell = map.cellOf(static_cast<int>(c));
        if (!eligible(c, cell)) continue;
        const double d2 = (cell.row - centre_row) * (cell.row - centre_row) +
                          (cell.col - centre_col) * (cell.col - centre_col);
        if (!best || d2 < best_d2 - 1e-9) {
          best = cell;
          best_d2 = d2;
        }
      }
      return best;
    };
    auto on_edge = [&](grid::Cell cell) {
      return cell.row == 0 || cell.col == 0 || cell.row == grid.rows - 1 ||
             cell.col == grid.cols - 1;
    };
    start = nearest([&](std::size_t c, grid::Cell) { return code[c] == 0; });
    start_source = "home base: the free cell nearest the field's centre (no --start or station)";
    if (!start) {
      start = nearest([&](std::size_t c, grid::Cell cell) {
        return on_edge(cell) && code[c] != grid::TaskMap::kObstacleCode;
      });
      start_source =
          "home base: the grid-edge cell nearest the field's centre, taken out of the task (no "
          "--start or station, and no free cell)";
    }
    if (!start) {
      throw InputError("--obstacles: every cell is an obstacle; there is nothing to plan");
    }
    code[map.index(*start)] = 0;
  }
  map.setStart(*start);
  for (grid::Cell s : station_cells) map.addStation(s);
  std::vector<grid::CellClass> classes(options.levels + 1);
  for (int k = 1; k <= options.levels; ++k) classes[k] = grid::CellClass::priority(k);
  for (int r = 0; r < grid.rows; ++r) {
    const std::uint8_t* row = code.data() + static_cast<std::size_t>(r) * grid.cols;
    for (int c = 0; c < grid.cols; ++c) {
      if (row[c] == 0) continue;
      map.set({r, c}, row[c] == grid::TaskMap::kObstacleCode ? grid::CellClass::obstacle()
                                                             : classes[row[c]]);
    }
  }
  if (map.taskCellCount() == 0) {
    throw InputError(rasters.front().what + ": no cell is a task cell under thresholds " +
                     joinNumbers(thresholds.values) + "; lower the thresholds or --floor");
  }

  // -- Provenance: everything a later reader needs to trust or redo the map.
  auto& meta = map.metadata();
  if (options.index == ChlorophyllIndex::None) {
    recordFile(meta, "source", options.input);
    meta["source_band"] = std::to_string(options.band);
    meta["value"] = "CCC (band values as stored)";
  } else {
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      const std::string key = "source_" + wanted[i].first.substr(2);
      recordFile(meta, key, wanted[i].second.path);
      meta[key + "_band"] = std::to_string(wanted[i].second.band);
    }
    meta["value"] = ccc_index
                        ? "CCC in ug/cm^2 from L2A reflectance by the SL2P LAI_Cab network (S2 "
                          "Toolbox biophysical processor), per band pixel before resampling"
                        : std::string(indexName(options.index)) +
                              " from reflectance (integers divided by 10000 unless a scale tag "
                              "is set)";
    for (const auto& [key, text] : ccc.metadata) meta[key] = text;
  }
  meta["source_size_px"] =
      std::to_string(rasters.front().width) + "x" + std::to_string(rasters.front().height);
  if (options.nodata) meta["nodata_override"] = number(*options.nodata);
  if (options.scale) meta["scale_override"] = number(*options.scale);
  if (options.offset) meta["offset_override"] = number(*options.offset);
  meta["crs"] = grid.definition + (options.crs == "auto" ? " (auto: UTM zone of the area)" : "");
  meta["cell_size_m"] = number(grid.cell);
  meta["resampling"] = options.resampling == Resampling::Average    ? "average"
                       : options.resampling == Resampling::Bilinear ? "bilinear"
                                                                    : "nearest";
  meta["levels"] = std::to_string(options.levels);
  meta["thresholds"] = joinNumbers(thresholds.values);
  meta["threshold_method"] = thresholds.method;
  if (!quantile_warning.empty()) warnings.push_back(quantile_warning);
  std::string warning_text;
  for (const std::string& w : warnings) warning_text += (warning_text.empty() ? "" : "; ") + w;
  if (!warning_text.empty()) meta["warning"] = warning_text;
  meta["level_order"] =
      options.invert ? "lowest values are level 1 (--invert)" : "highest values are level 1";
  meta["min_valid"] = number(options.min_valid);
  meta["min_patch_cells"] = std::to_string(options.min_patch_cells);
  meta["patches_merged"] = std::to_string(merged_patches);
  if (!options.aoi.empty()) recordFile(meta, "aoi", options.aoi);
  // The boundary itself, in the map's CRS: exports close the sprayer outside it.
  if (aoi) meta[kBoundaryMetadataKey] = aoi->exportToWkt();
  std::string obstacle_files;
  for (const std::string& path : options.obstacles) {
    obstacle_files += (obstacle_files.empty() ? "" : ";") + path;
  }
  if (!obstacle_files.empty()) meta["obstacles"] = obstacle_files;
  meta["obstacle_buffer_m"] = number(options.obstacle_buffer);
  meta["start_source"] = start_source;
  const grid::ClassCounts counts = map.counts();
  for (int k = 1; k <= options.levels; ++k) {
    meta["cells_level_" + std::to_string(k)] = std::to_string(counts.per_level[k - 1]);
    meta["hectares_level_" + std::to_string(k)] = number(map.hectares(counts.per_level[k - 1]));
  }
  meta["cells_non_task"] = std::to_string(counts.non_task);
  meta["cells_obstacle"] = std::to_string(counts.obstacle);
  meta["hectares_task"] = number(map.hectares(counts.task()));
  report(1.0, "done");
  return map;
}

}  // namespace hcpp::geo
