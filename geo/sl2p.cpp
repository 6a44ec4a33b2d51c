#include "geo/sl2p.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "grid/errors.h"

namespace hcpp::geo {

namespace fs = std::filesystem;

namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;
constexpr const char* kWhereToGetThem =
    "get them from the S2 Toolbox (github.com/senbox-org/s2tbx, "
    "s2tbx-biophysical/src/main/resources/auxdata/3_0) or a SNAP installation's auxdata folder";

// The definition-domain grid has 10 steps per band range (values 1..11 with the upper edge):
// 4 bits per band, 8 bands, one 32-bit key per grid cell.
constexpr int kGridSteps = 10;

std::uint32_t gridKey(const int cell[Sl2pNetwork::kBands]) {
  std::uint32_t key = 0;
  for (int b = 0; b < Sl2pNetwork::kBands; ++b)
    key |= static_cast<std::uint32_t>(cell[b]) << (4 * b);
  return key;
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

const char* satelliteName(Satellite satellite) {
  return satellite == Satellite::S2A ? "S2A" : "S2B";
}

Satellite parseSatellite(const std::string& text, const std::string& option) {
  const std::string u = upper(text);
  if (u == "S2A" || u == "SENTINEL-2A") return Satellite::S2A;
  if (u == "S2B" || u == "SENTINEL-2B") return Satellite::S2B;
  throw InputError(option + " '" + text +
                   "': give S2A or S2B (the SL2P coefficients exist for these two)");
}

long long Sl2pCounts::total() const {
  long long sum = 0;
  for (long long n : by_status) sum += n;
  return sum;
}

void Sl2pCounts::add(const Sl2pCounts& other) {
  for (int i = 0; i < kSl2pStatusCount; ++i) by_status[i] += other.by_status[i];
}

std::vector<std::vector<double>> readSl2pTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read; " + kWhereToGetThem);
  std::vector<std::vector<double>> rows;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<double> row;
    std::stringstream items(line);
    std::string item;
    while (std::getline(items, item, ',')) {
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      while (end && (*end == ' ' || *end == '\t')) ++end;
      // NaN is read (the test cases' expected output for some rows); load() refuses it in
      // a coefficient.
      if (item.empty() || end == item.c_str() || *end != '\0' || std::isinf(v)) {
        throw InputError(path + ": line " + std::to_string(number) + ": '" + item +
                         "' is not a number; the file is damaged, " + kWhereToGetThem);
      }
      row.push_back(v);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string sl2pCoefficientFolder(const std::string& dir, Satellite satellite,
                                  const std::string& option) {
  if (dir.empty()) {
    throw InputError(option +
                     ": no SL2P coefficient folder given; give --sl2p DIR (a folder "
                     "with S2A/LAI_Cab and S2B/LAI_Cab); " +
                     kWhereToGetThem);
  }
  const fs::path root(dir);
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw InputError(option + " " + dir + ": not a folder; " + kWhereToGetThem);
  }
  const std::string sat = satelliteName(satellite);
  const std::vector<fs::path> candidates = {
      root / sat / "LAI_Cab", root / "3_0" / sat / "LAI_Cab",
      root / "biophysical" / "3_0" / sat / "LAI_Cab",
      root / "s2tbx" / "biophysical" / "3_0" / sat / "LAI_Cab"};
  for (const fs::path& c : candidates) {
    if (fs::is_directory(c, ec)) return c.string();
  }
  // The LAI_Cab folder itself, when it is the requested satellite's.
  if (root.filename() == "LAI_Cab" && root.parent_path().filename() == sat) return root.string();
  throw InputError(option + " " + dir + ": no " + sat + "/LAI_Cab coefficients in it (looked in " +
                   sat + "/LAI_Cab and 3_0/" + sat + "/LAI_Cab); " + kWhereToGetThem);
}

Sl2pNetwork Sl2pNetwork::load(const std::string& dir, Satellite satellite,
                              const std::string& option) {
  Sl2pNetwork net;
  net.folder_ = sl2pCoefficientFolder(dir, satellite, option);
  const fs::path folder(net.folder_);
  auto table = [&](const std::string& name, std::size_t rows, std::size_t cols) {
    const fs::path path = folder / ("LAI_Cab_" + name);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      throw InputError(option + " " + dir + ": " + path.string() + " is missing; " +
                       kWhereToGetThem);
    }
    std::vector<std::vector<double>> t = readSl2pTable(path.string());
    const bool any_rows = rows == 0;
    bool ok = !t.empty() && (any_rows || t.size() == rows);
    for (const auto& row : t) {
      ok = ok && row.size() == cols;
      for (double v : row) ok = ok && std::isfinite(v);
    }
    if (!ok) {
      throw InputError(path.string() + ": expected " +
                       (any_rows ? std::string("rows") : std::to_string(rows) + " rows") + " of " +
                       std::to_string(cols) +
                       " comma-separated finite numbers; the file is "
                       "damaged, " +
                       kWhereToGetThem);
    }
    return t;
  };
  const auto normalisation = table("Normalisation", kInputs, 2);
  const auto layer1 = table("Weights_Layer1_Neurons", 0, kInputs);
  net.hidden_ = static_cast<int>(layer1.size());
  const auto bias1 = table("Weights_Layer1_Bias", 1, net.hidden_);
  const auto layer2 = table("Weights_Layer2_Neurons", 1, net.hidden_);
  const auto bias2 = table("Weights_Layer2_Bias", 1, 1);
  const auto denormalisation = table("Denormalisation", 1, 2);
  const auto extreme = table("ExtremeCases", 1, 3);
  const auto minmax = table("DefinitionDomain_MinMax", 2, kBands);
  const auto grid = table("DefinitionDomain_Grid", 0, kBands);

  for (int i = 0; i < kInputs; ++i) {
    const double lo = normalisation[i][0], hi = normalisation[i][1];
    if (!(hi > lo)) {
      throw InputError(folder.string() + "/LAI_Cab_Normalisation: line " + std::to_string(i + 1) +
                       ": min must be below max; the file is damaged, " + kWhereToGetThem);
    }
    // x_n = 2 (x - min) / (max - min) - 1
    net.in_scale_[i] = 2.0 / (hi - lo);
    net.in_shift_[i] = -2.0 * lo / (hi - lo) - 1.0;
  }
  for (const auto& row : layer1) net.w1_.insert(net.w1_.end(), row.begin(), row.end());
  net.b1_ = bias1[0];
  net.w2_ = layer2[0];
  net.b2_ = bias2[0][0];
  // y = 0.5 (y_n + 1) (dmax - dmin) + dmin
  const double dmin = denormalisation[0][0], dmax = denormalisation[0][1];
  net.out_scale_ = 0.5 * (dmax - dmin);
  net.out_shift_ = 0.5 * (dmax - dmin) + dmin;
  net.tolerance_ = std::abs(extreme[0][0]);
  net.extreme_min_ = extreme[0][1];
  net.extreme_max_ = extreme[0][2];
  for (int b = 0; b < kBands; ++b) {
    net.domain_min_[b] = minmax[0][b];
    net.domain_max_[b] = minmax[1][b];
    if (!(net.domain_max_[b] > net.domain_min_[b])) {
      throw InputError(folder.string() + "/LAI_Cab_DefinitionDomain_MinMax: column " +
                       std::to_string(b + 1) + ": min must be below max; the file is damaged, " +
                       kWhereToGetThem);
    }
  }
  net.hull_.reserve(grid.size());
  for (std::size_t r = 0; r < grid.size(); ++r) {
    int cell[kBands];
    for (int b = 0; b < kBands; ++b) {
      const double v = grid[r][b];
      if (v != std::floor(v) || v < 0 || v > kGridSteps + 1) {
        throw InputError(folder.string() + "/LAI_Cab_DefinitionDomain_Grid: line " +
                         std::to_string(r + 1) + ": grid cells are whole numbers 0.." +
                         std::to_string(kGridSteps + 1) + "; the file is damaged, " +
                         kWhereToGetThem);
      }
      cell[b] = static_cast<int>(v);
    }
    net.hull_.push_back(gridKey(cell));
  }
  std::sort(net.hull_.begin(), net.hull_.end());
  net.hull_.erase(std::unique(net.hull_.begin(), net.hull_.end()), net.hull_.end());
  return net;
}

Sl2pStatus Sl2pNetwork::domainStatus(const double band[kBands]) const {
  int cell[kBands];
  for (int b = 0; b < kBands; ++b) {
    const double lo = domain_min_[b], hi = domain_max_[b];
    // Written so that NaN fails too.
    if (!(band[b] >= lo && band[b] <= hi)) return Sl2pStatus::OutOfRange;
    cell[b] = static_cast<int>(std::floor(kGridSteps * (band[b] - lo) / (hi - lo) + 1));
  }
  return std::binary_search(hull_.begin(), hull_.end(), gridKey(cell)) ? Sl2pStatus::Valid
                                                                       : Sl2pStatus::OutsideHull;
}

double Sl2pNetwork::clampOutput(double raw, Sl2pStatus* status) const {
  if (raw < extreme_min_ - tolerance_) {
    *status = Sl2pStatus::OutputTooLow;
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (raw > extreme_max_ + tolerance_) {
    *status = Sl2pStatus::OutputTooHigh;
    return std::numeric_limits<double>::quiet_NaN();
  }
  *status = Sl2pStatus::Valid;
  return std::clamp(raw, extreme_min_, extreme_max_);
}

double Sl2pNetwork::evaluate(const double inputs[kInputs], Sl2pStatus* status,
                             Checks checks) const {
  Sl2pStatus s = checks == Checks::OutputOnly ? Sl2pStatus::Valid : domainStatus(inputs);
  double out = std::numeric_limits<double>::quiet_NaN();
  if (s == Sl2pStatus::Valid || checks == Checks::FlagDomain) {
    double y = b2_;
    for (int j = 0; j < hidden_; ++j) {
      double a = b1_[j];
      for (int i = 0; i < kInputs; ++i) {
        a += w1_[j * kInputs + i] * (in_scale_[i] * inputs[i] + in_shift_[i]);
      }
      y += w2_[j] * std::tanh(a);
    }
    Sl2pStatus extreme;
    out = clampOutput(out_scale_ * y + out_shift_, &extreme);
    // FlagDomain keeps a domain flag unless the output is extreme.
    if (s == Sl2pStatus::Valid || extreme != Sl2pStatus::Valid) s = extreme;
  }
  if (status) *status = s;
  return out;
}

void Sl2pNetwork::evaluate(const float* const bands[kBands], std::size_t count,
                           const ViewSunAngles& angles, float* ccc, Sl2pStatus* status,
                           Sl2pCounts* counts, Checks checks) const {
  // The angles are the same for every pixel of the scene: their terms, and the normalisation
  // of the bands, fold into each hidden neuron's bias and weights once, so a pixel costs 8
  // multiply-adds and one tanh per neuron.
  const double angle_inputs[3] = {std::cos(angles.view_zenith * kDegree),
                                  std::cos(angles.sun_zenith * kDegree),
                                  std::cos((angles.sun_azimuth - angles.view_azimuth) * kDegree)};
  std::vector<double> weight(static_cast<std::size_t>(hidden_) * kBands);
  std::vector<double> bias(hidden_);
  for (int j = 0; j < hidden_; ++j) {
    double a = b1_[j];
    for (int b = 0; b < kBands; ++b) {
      a += w1_[j * kInputs + b] * in_shift_[b];
      weight[j * kBands + b] = w1_[j * kInputs + b] * in_scale_[b];
    }
    for (int k = 0; k < 3; ++k) {
      const int i = kBands + k;
      a += w1_[j * kInputs + i] * (in_scale_[i] * angle_inputs[k] + in_shift_[i]);
    }
    bias[j] = a;
  }

  // Blocks of pixels: the network runs over a whole block in straight loops the compiler
  // vectorises; the domain checks, which branch, run per pixel beside them.
  constexpr std::size_t kBlock = 256;
  double x[kBands][kBlock];
  double sum[kBlock];
  double pre[kBlock];
  Sl2pCounts local;
  for (std::size_t start = 0; start < count; start += kBlock) {
    const std::size_t n = std::min(kBlock, count - start);
    for (int b = 0; b < kBands; ++b) {
      const float* in = bands[b] + start;
      for (std::size_t i = 0; i < n; ++i) x[b][i] = in[i];
    }
    for (std::size_t i = 0; i < n; ++i) sum[i] = b2_;
    for (int j = 0; j < hidden_; ++j) {
      const double* w = &weight[static_cast<std::size_t>(j) * kBands];
      for (std::size_t i = 0; i < n; ++i) pre[i] = bias[j];
      for (int b = 0; b < kBands; ++b) {
        const double wb = w[b];
        for (std::size_t i = 0; i < n; ++i) pre[i] += wb * x[b][i];
      }
      const double w2 = w2_[j];
      for (std::size_t i = 0; i < n; ++i) sum[i] += w2 * std::tanh(pre[i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t p = start + i;
      if (status[p] == Sl2pStatus::NoData) {
        ccc[p] = std::numeric_limits<float>::quiet_NaN();
        ++local[Sl2pStatus::NoData];
        continue;
      }
      double band[kBands];
      for (int b = 0; b < kBands; ++b) band[b] = x[b][i];
      Sl2pStatus s = checks == Checks::OutputOnly ? Sl2pStatus::Valid : domainStatus(band);
      double value = std::numeric_limits<double>::quiet_NaN();
      if (s == Sl2pStatus::Valid) {
        value = clampOutput(out_scale_ * sum[i] + out_shift_, &s);
      } else if (checks == Checks::FlagDomain) {
        // The value is kept; the status keeps the domain flag unless the output is extreme.
        Sl2pStatus extreme;
        value = clampOutput(out_scale_ * sum[i] + out_shift_, &extreme);
        if (extreme != Sl2pStatus::Valid) s = extreme;
      }
      ccc[p] = static_cast<float>(value);
      status[p] = s;
      ++local[s];
    }
  }
  if (counts) counts->add(local);
}

}  // namespace hcpp::geo
