// Task map: opening rasters and resampling them onto the metric grid (GDAL's warper).
#include "geo/taskmap_parts.h"

#include <cpl_vsi.h>
#include <gdal_utils.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "grid/errors.h"

namespace hcpp::geo::taskmap_detail {

using detail::lastGdalMessage;
using detail::makeTransform;
using detail::QuietGdalErrors;
using detail::TransformPtr;

// GDAL's virtual file systems (/vsizip/, /vsicurl/...) are asked through GDAL itself.
bool fileExists(const std::string& path) {
  if (path.rfind("/vsi", 0) == 0) {
    VSIStatBufL stat;
    return VSIStatL(path.c_str(), &stat) == 0;
  }
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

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

std::unique_ptr<OGRGeometry> transformedLonLat(const OGRGeometry& geometry,
                                               OGRCoordinateTransformation* transform,
                                               const std::string& what) {
  std::unique_ptr<OGRGeometry> copy(geometry.clone());
  if (copy->transform(transform) == OGRERR_NONE) return copy;
  OGREnvelope box;
  geometry.getEnvelope(&box);
  char span[160];
  std::snprintf(span, sizeof span, "x %.6g to %.6g, y %.6g to %.6g", box.MinX, box.MaxX, box.MinY,
                box.MaxY);
  throw InputError(what + ": coordinates cannot be transformed to the task-map CRS: they are " +
                   "read as longitude, latitude in degrees (WGS84, longitude first), and these " +
                   "span " + span + "; if they are metres, tag the file's CRS (ogr2ogr -a_srs " +
                   "EPSG:NNNN), if latitude comes first, swap them");
}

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

namespace {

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

}  // namespace

namespace {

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

}  // namespace

// Resamples one band onto the grid with GDAL's warper: the mean of the valid pixels, then the
// valid share by warping the validity mask the same way (average of 0/100). When the source
// turned out to have no invalid pixel at all, the share is only the raster's coverage of each
// cell, which the outline gives without a second pass over the pixels. With `on_chunk` the
// values go to it chunk by chunk (NaN where there are none) and WarpedBand::value stays empty.
WarpedBand warpBand(const RasterSource& source, const ValueScaling& scaling,
                    std::optional<double> nodata, const TargetGrid& grid, Resampling resampling,
                    const ProgressFn& progress, double progress_from, double progress_to,
                    const ChunkFn& on_chunk) {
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

}  // namespace hcpp::geo::taskmap_detail
