#pragma once
// The planner's settings: environment, energy, reward and each classical planner. Every field has
// a documented default (docs/algorithms.md) and is bound to a key of the settings tree by
// registerPlannerSettings, so it can be set from a config file or `--set key=value`.
#include <string>

#include "grid/settings_registry.h"

namespace hcpp::planner {

// Eq. 7: e_t = (e_base + k_load * m_t) * L + k_wind * max(0, headwind_t) * L + noise.
// Energy units are arbitrary (think Wh); L is in cells, so e_base is energy per cell flown.
struct EnergySettings {
  double battery_capacity = 90.0;  // a full battery flies about 45 loaded cells
  double e_base = 1.0;             // energy per cell flown empty
  double k_load = 0.1;             // extra energy per cell per unit of payload mass
  double k_wind = 0.2;             // energy per cell per m/s of headwind
  double wind_speed = 0.0;         // m/s
  double wind_from_deg = 0.0;      // direction the wind blows FROM, degrees clockwise from north
  double noise_sigma = 0.0;        // standard deviation of the Gaussian noise per move
  double payload_capacity = 10.0;  // payload mass when full (kg)
  double dose_per_cell = 0.2;      // payload sprayed on one task cell (kg)
  double safety_margin = 0.05;     // share of capacity kept in reserve when deciding to return
};

struct RewardSettings {
  double cover = 10.0;        // entering an uncovered cell of the current level k* (Eq. 16, +)
  double early = -3.0;        // entering an uncovered lower-level cell before k* is done (Eq. 16)
  double repeat = -2.0;       // entering an already covered task cell (Eq. 15)
  double non_task = -1.0;     // base cost of a move onto non-task ground (Eq. 15)
  double distance = 1.0;      // r_dist * (d_{t-1} - d_t), nearest-distance guidance (Eq. 6, 15)
  double energy = -0.1;       // weight per unit of energy used
  double completion = 100.0;  // all levels covered (Eq. 17)
  double collision = -50.0;   // obstacle or boundary entry; ends the episode
  double depletion = -50.0;   // battery below zero; ends the episode
};

struct EnvSettings {
  std::string distance = "euclidean";  // nearest-distance metric: euclidean (paper) | geodesic
  std::string recharge = "auto";       // auto: fly to a station when needed | agent: policy must
  int t_max = 0;                       // step limit; 0 = 4 * cells + 100
  int n_max = 0;                       // steps without a cover; 0 = 2 * (rows + cols) + 20
};

struct GaSettings {
  int population = 60;
  int generations = 300;
  double crossover_rate = 0.9;
  double mutation_rate = 0.3;
  int tournament = 3;
  int elites = 2;
};

struct TspSettings {
  int exact_distance_limit = 2500;  // levels up to this many cells use exact geodesic distances
  int neighbours = 10;              // candidate neighbours per cell for 2-opt / Or-opt
  int improvement_rounds = 50;      // passes of 2-opt + Or-opt per level (stop early when stuck)
  int retour_limit = 5000;          // maps with more task cells skip the re-touring strategy
};

struct PlannerSettings {
  EnvSettings env;
  EnergySettings energy;
  RewardSettings reward;
  GaSettings ga;
  TspSettings tsp;
};

// Binds every field of `settings` to the tree (keys env.*, energy.*, reward.*, ga.*, tsp.*).
// `settings` must outlive the registry.
void registerPlannerSettings(grid::SettingsRegistry& registry, PlannerSettings& settings);

}  // namespace hcpp::planner
