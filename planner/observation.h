#pragma once
// Turns the environment's state into what a network sees (kept apart from stepping, and free of
// torch: plain float buffers that planner/rl/ copies into tensors at learning time).
//
// Channels, each H x W, in this order (K = the map's number of levels):
//   0..K-1   uncovered cells of level k+1 (coverable ones)
//   K        covered task cells
//   K+1      non-task ground (stations included)
//   K+2      obstacles, and everything outside the map
//   K+3      charging stations
//   K+4      the UAV
//   K+5      uncovered cells of the current level k*
// Large maps get an egocentric local crop of local_size x local_size around the UAV plus a global
// view of global_size x global_size cells, each the mean over a block of the map (the global-local
// scheme of Theile et al.'s UAV coverage work), so one network size fits any map. Small maps (auto
// mode) get a smaller egocentric crop plus the whole map as the "global" view, one cell per block:
// the crop puts what is next to the UAV at fixed inputs whatever its position, which a network
// sees far more easily than the UAV's plane in a map-fixed view (on two_level.map D3QN's first
// complete greedy route came at 28 000 steps instead of 60 000: docs/benchmarks.md). Mode "full"
// is the map alone (H x W = rows x cols).
// Mode "general" is for one model that serves every map (the shipped general model): the same
// inputs whatever the map's size and number of levels. Its channels are relative to the current
// level, not one per level (see kGeneral* below), its global view is egocentric too (global_size
// x global_size blocks of global_block x global_block cells, centred on the UAV, off-map cells
// reading as obstacles), and its scalars hold no per-level entries and measure offsets in cells of
// that view instead of shares of the map.
// Scalars: battery share, payload share, step share of T_max, share of N_max since the last
// cover, then per level the share still uncovered, then per level a one-hot of k*, then the UAV's
// row and column as shares of the map's, and the offset (rows, cols, as shares of the map's) and
// distance (share of the map's diagonal) to the nearest uncovered cell of k* (zeros when done).
#include <string>
#include <vector>

#include "grid/settings_registry.h"
#include "planner/environment.h"

namespace hcpp::planner {

struct ObservationSettings {
  std::string mode = "auto";  // auto | full | local_full | local_global
  int full_map_max = 32;      // auto: maps up to this many cells a side get local_full
  int local_size = 17;        // local_global's crop; odd: the UAV sits in the centre cell
  int small_local_size = 9;   // local_full's crop
  int global_size = 16;
  int global_block = 5;  // general: cells per side of one block of the egocentric global view
};

// Channels of mode "general".
inline constexpr int kGeneralChannels = 7;  // k* uncovered, later levels uncovered, covered,
                                            // non-task, obstacle / off map, station, UAV
inline constexpr int kGeneralScalars = 10;

void registerObservationSettings(grid::SettingsRegistry& registry, ObservationSettings& settings);

struct ObservationShape {
  int channels = 0;
  int height = 0;  // of the full map or the local crop
  int width = 0;
  int global_size = 0;  // 0 in full-map mode
  int scalars = 0;
  bool operator==(const ObservationShape& o) const {
    return channels == o.channels && height == o.height && width == o.width &&
           global_size == o.global_size && scalars == o.scalars;
  }
  std::string describe() const;
};

// Mode general only: the part of the current level the policy should cover now (a window of
// hierarchical planning). Uncovered cells of k* outside it read as non-task ground, and the
// scalars' share left and way to the next cell are the focus's.
struct ObservationFocus {
  const std::vector<std::uint8_t>* cells = nullptr;  // per map cell, 1 = in the focus
  int remaining = 0;                                 // uncovered cells of the focus
  int total = 0;                                     // cells of the focus
  int target = -1;                                   // nearest uncovered focus cell (map index)
  double target_distance = 0;                        // in cells
};

struct Observation {
  std::vector<float> grid;    // channels x height x width, row-major
  std::vector<float> global;  // channels x global_size x global_size, empty in full-map mode
  std::vector<float> scalars;
};

class ObservationBuilder {
 public:
  // Throws InputError when the settings do not fit (even local_size, sizes < 1).
  ObservationBuilder(const grid::TaskMap& map, const ObservationSettings& settings);
  const ObservationShape& shape() const { return shape_; }
  bool fullMap() const { return shape_.global_size == 0; }
  // Fills `out` (buffers are resized once and then reused). A focus needs mode general
  // (InputError otherwise).
  void build(const Environment& env, Observation& out,
             const ObservationFocus* focus = nullptr) const;

 private:
  void fillMapChannels(const Environment& env, std::vector<float>& planes) const;
  // The channels a cell lights up: its class channel, and the current-level channel for an
  // uncovered k* cell (-1 when none). Stations and the UAV are added separately.
  void cellChannels(const Environment& env, int index, int& primary, int& current,
                    const ObservationFocus* focus = nullptr) const;
  void buildScalars(const Environment& env, Observation& out) const;
  void buildGeneralScalars(const Environment& env, Observation& out,
                           const ObservationFocus* focus) const;
  void buildGeneralGlobal(const Environment& env, Observation& out,
                          const ObservationFocus* focus) const;
  ObservationShape shape_;
  bool general_ = false;
  int global_block_ = 1;
  // Channel indices that differ between the per-level modes and "general".
  int obstacle_channel_ = 0;
  int station_channel_ = 0;
  int uav_channel_ = 0;
  int levels_ = 0;
  int rows_ = 0;
  int cols_ = 0;
  // Global view: the block each map cell pools into, and 1 / cells per block.
  std::vector<int> block_of_cell_;
  std::vector<float> block_weight_;
};

}  // namespace hcpp::planner
