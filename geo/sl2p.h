#pragma once
// Canopy chlorophyll content (CCC = LAI x Cab, ug/cm^2) from Sentinel-2 L2A surface reflectance
// with the SL2P "LAI_Cab" network of the S2 Toolbox biophysical processor (Weiss & Baret, ATBD
// S2ToolBox L2B v1.1), the method the paper used in Google Earth Engine (section 2.1).
//
// The coefficients are GPL-licensed and not part of hcpp: they are read at run time from a
// folder holding S2A/LAI_Cab and S2B/LAI_Cab (the s2tbx repository's auxdata/3_0, or a SNAP
// installation's auxdata folder as it is). docs/geo.md describes the inputs and the checks.
//
// Inputs, in the network's order: B3, B4, B5, B6, B7, B8A, B11, B12 (reflectance 0-1), then
// cos(view zenith), cos(sun zenith), cos(sun azimuth - view azimuth). A pixel is valid when
//   - every band lies in the definition domain's band ranges (DefinitionDomain_MinMax), and
//   - its cell of the 10-step grid over those ranges is one of the listed cells
//     (DefinitionDomain_Grid, the convex hull of the training set approximated on that grid), and
//   - the output is within the extreme cases: below min - tolerance or above max + tolerance is
//     invalid, within the tolerance it is clamped to min or max (LAI_Cab_ExtremeCases).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hcpp::geo {

enum class Satellite { S2A, S2B };

const char* satelliteName(Satellite satellite);
// "S2A"/"S2B" (also "Sentinel-2A", any case); throws InputError naming `option`.
Satellite parseSatellite(const std::string& text, const std::string& option);

// What the evaluator decided for one pixel.
enum class Sl2pStatus : std::uint8_t {
  Valid = 0,
  OutOfRange,     // a band outside DefinitionDomain_MinMax
  OutsideHull,    // inside the ranges, but its grid cell is not in DefinitionDomain_Grid
  OutputTooLow,   // network output below min - tolerance
  OutputTooHigh,  // network output above max + tolerance
  NoData,         // a band is nodata (or masked by the caller) and was not evaluated
};
constexpr int kSl2pStatusCount = 6;

// Per-status pixel counts.
struct Sl2pCounts {
  std::array<long long, kSl2pStatusCount> by_status{};
  long long& operator[](Sl2pStatus s) { return by_status[static_cast<int>(s)]; }
  long long operator[](Sl2pStatus s) const { return by_status[static_cast<int>(s)]; }
  long long total() const;
  void add(const Sl2pCounts& other);
};

// The three angle inputs of one scene, in degrees.
struct ViewSunAngles {
  double sun_zenith = 0;
  double sun_azimuth = 0;
  double view_zenith = 0;
  double view_azimuth = 0;
};

class Sl2pNetwork {
 public:
  static constexpr int kBands = 8;
  static constexpr int kInputs = 11;

  // Reads the LAI_Cab coefficients of `satellite` under `dir` (see sl2pCoefficientFolder);
  // throws InputError, one line naming `option` (e.g. "--sl2p") and where to get the files.
  static Sl2pNetwork load(const std::string& dir, Satellite satellite,
                          const std::string& option = "--sl2p");

  // The LAI_Cab folder actually read.
  const std::string& folder() const { return folder_; }
  double outputMin() const { return extreme_min_; }
  double outputMax() const { return extreme_max_; }

  // Which checks make a pixel invalid: all of them (rasters), or only the extreme cases (the
  // toolbox's LAI_Cab_TestCases hold the network's output for inputs inside and outside the
  // definition domain alike, as the processor outputs a value for both and only flags them).
  // FlagDomain: what the processor's output band holds, a value for pixels outside the
  // definition domain too, their status still saying so.
  enum class Checks { All, OutputOnly, FlagDomain };

  // One pixel of all 11 inputs (the angle terms already as cosines, as in LAI_Cab_TestCases):
  // the CCC after the extreme-case clamping, or NaN when the pixel is invalid; `status` says why.
  double evaluate(const double inputs[kInputs], Sl2pStatus* status = nullptr,
                  Checks checks = Checks::All) const;

  // Many pixels of one scene (one set of angles): bands[b][i] is band b of pixel i. Pixels whose
  // status[i] is already NoData on entry are skipped; every other pixel gets its CCC in ccc[i]
  // (NaN when invalid) and its status. Adds the statuses to `counts` when given.
  void evaluate(const float* const bands[kBands], std::size_t count, const ViewSunAngles& angles,
                float* ccc, Sl2pStatus* status, Sl2pCounts* counts = nullptr,
                Checks checks = Checks::All) const;

 private:
  Sl2pNetwork() = default;
  Sl2pStatus domainStatus(const double band[kBands]) const;
  double clampOutput(double raw, Sl2pStatus* status) const;

  std::string folder_;
  // x_n = scale * x + shift per input (the Normalisation file's min/max folded in).
  std::array<double, kInputs> in_scale_{}, in_shift_{};
  int hidden_ = 0;
  std::vector<double> w1_;  // hidden_ x kInputs
  std::vector<double> b1_;  // hidden_
  std::vector<double> w2_;  // hidden_
  double b2_ = 0;
  double out_scale_ = 1, out_shift_ = 0;  // y = out_scale * y_n + out_shift
  double tolerance_ = 0, extreme_min_ = 0, extreme_max_ = 0;
  std::array<double, kBands> domain_min_{}, domain_max_{};
  std::vector<std::uint32_t> hull_;  // sorted grid cells, 4 bits per band
};

// The LAI_Cab folder of `satellite` under `dir`: dir/S2A/LAI_Cab, dir/3_0/S2A/LAI_Cab or
// dir/biophysical/3_0/S2A/LAI_Cab (a SNAP auxdata folder), or dir itself when it is that
// LAI_Cab folder. Throws InputError naming `option` when none exists.
std::string sl2pCoefficientFolder(const std::string& dir, Satellite satellite,
                                  const std::string& option = "--sl2p");

// A comma-separated table of numbers, one row per line (the S2 Toolbox's coefficient format);
// throws InputError naming the file and the line when a value is not a number.
std::vector<std::vector<double>> readSl2pTable(const std::string& path);

}  // namespace hcpp::geo
