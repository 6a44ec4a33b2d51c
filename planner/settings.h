#pragma once
// The planner's settings: environment, energy, reward and each classical planner. Every field has
// a documented default (docs/algorithms.md) and is bound to a key of the settings tree by
// registerPlannerSettings, so it can be set from a config file or `--set key=value`.
#include <string>

#include "grid/settings_registry.h"

namespace hcpp::planner {

// Eq. 7: e_t = (e_base + k_load * m_t) * L + k_wind * max(0, headwind_t) * L + noise.
// With units "cells" (the paper's preset) energy units are arbitrary and L is in cells, so e_base
// is energy per cell flown. With units "si" (the default) the same form is evaluated from the UAV's
// spec sheet (UavSettings) in Wh, litres, metres and seconds, plus a turn term; the fields below
// marked (cells) are then unused. planner/energy_model.h turns either into per-move energies.
struct EnergySettings {
  std::string units = "si";        // si: physical UAV (uav.*) | cells: the paper's per-cell model
  double battery_capacity = 90.0;  // (cells) a full battery flies about 45 loaded cells
  double e_base = 1.0;             // (cells) energy per cell flown empty
  double k_load = 0.1;             // (cells) extra energy per cell per unit of payload mass
  double k_wind = 0.2;             // (cells) energy per cell per m/s of headwind
  double wind_speed = 0.0;         // m/s
  double wind_from_deg = 0.0;      // direction the wind blows FROM, degrees clockwise from north
  double noise_sigma = 0.0;        // standard deviation of the Gaussian noise per move
  double payload_capacity = 10.0;  // (cells) payload mass when full (kg)
  double dose_per_cell = 0.2;      // (cells) payload sprayed on one task cell (kg)
  double safety_margin = 0.05;     // (cells) share of capacity kept in reserve
};

// A spray UAV as its spec sheet describes it (units "si"). Defaults: DJI Agras T40, a common 40 L
// class sprayer (docs/algorithms.md cites the sheet); the turn and headwind terms are estimates.
struct UavSettings {
  double battery_wh = 1566.0;            // DB1560: 30 000 mAh at 52.22 V
  double power_empty_w = 5220.0;         // 1566 Wh over the 18 min hover with an empty tank
  double power_full_w = 13422.9;         // 1566 Wh over the 7 min hover with a full tank
  // Flight times from a spec sheet instead of powers: when both are > 0, each power is
  // battery_wh divided by its time.
  double hover_min_empty = 0.0;
  double hover_min_full = 0.0;
  double tank_l = 40.0;                  // spray tank
  // Litres loaded before each sortie; 0: a full tank. The power the spec sheet gives for a full
  // tank rises with the litres on board, so a battery-limited sortie that sprays less than a
  // tank flies further with less on board (docs/benchmarks.md, "Loading less than a tank").
  double load_l = 0.0;
  // Search the load_l that gives the shortest flight (planner/load_search.h): the planner runs
  // about ten times; the route records the load it chose.
  bool auto_load = false;
  double application_rate_l_ha = 15.0;   // dose; litres per cell follow from the cell area
  double swath_m = 11.0;                 // effective spray width; the default task-map cell size
  double spray_speed_m_s = 7.0;          // ground speed while spraying
  double transit_speed_m_s = 10.0;       // ground speed on every other move
  double reserve = 0.2;                  // share of the battery never planned for (landing, wind)
  double turn_s_per_180 = 4.0;           // extra seconds a 180-degree turn costs, pro rata by angle
  double headwind_w_per_m_s = 200.0;     // extra power per m/s of headwind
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

// The swath planner (docs/algorithms.md, "swath"): straight passes per field.
struct SwathSettings {
  std::string heading = "auto";    // auto: per region the heading with fewer passes; rows; columns
  double split_share = 0.25;       // a pass that does not fit is split only when the part that
                                   // fits is at least this share of a full tank; else return first
  double sprayed_detour = 0.2;     // transits: extra cost per cell of sprayed ground (x length)
  double uncovered_detour = 0.0;   // transits: extra cost per cell of the current level not yet
                                   // sprayed (crossing it would spray it out of pass order)
  // Physical units: transits fly over the current level's unsprayed cells with the sprayer off,
  // leaving them to their own passes: fewer overflights of sprayed ground (with sprayed_detour
  // about 1) for more flight time (docs/benchmarks.md, "Swath planner"). false: a transit
  // sprays what it crosses, which keeps sorties few.
  bool sprayer_off_transits = false;
  // Physical units: false holds the sprayer off on diagonal transit moves over unsprayed cells
  // (they are left to their own passes), since a diagonal's spray band does not fit the cells it
  // crosses: corners of the neighbours sprayed twice, of the cell itself missed. The move into
  // a pass's first cell sprays whatever its direction, but a path that opens a pass by a
  // diagonal costs a cell more.
  bool diagonal_spray = false;
  double transit_turn_cost = 0.05;  // transits: cost of a change of heading, in cells, on top
                                    // of the turn's flight time (uav.turn_s_per_180)
  int improvement_rounds = 20;     // passes of 2-opt and Or-opt over each level's field tour
  // Maps up to this many task cells are flown in variants and the best route kept: with heading
  // auto also all-rows and all-columns, each heading also with mid_detour and low_repeat_detour
  // as sprayed_detour (0: not), and with tour_order auto in all three orders. Per heading the
  // fastest route gives way to the one with the fewest repeats among those of at most
  // repeat_tolerance more flight time (moves with the paper's units).
  int variant_limit = 50000;
  double low_repeat_detour = 1.0;
  // Small maps are also flown with this sprayed_detour (0: not): a step from the default whose
  // routes differ from it by where the transits happen to fall more than by how far they detour.
  double mid_detour = 0.25;
  double repeat_tolerance = 0.02;
  // The order each level's fields are flown in. near_first: nearest neighbour from where the
  // UAV is (the last level's exit); reversed: nearest neighbour from the UAV's start, flown
  // backwards, so the level ends near the base; far_first: rings of distance round where the
  // UAV is (the start, for the first level), outermost first, so the sorties work back towards
  // it and their ways out cross ground the level has not sprayed yet. auto: all three on maps
  // of up to variant_limit task cells, reversed on larger ones.
  std::string tour_order = "auto";
};

// A general learned model on a map larger than it was trained for (docs/algorithms.md,
// "Hierarchical planning"): per level, windows of the level's cells in a classical tour order;
// the policy covers each window, A* flies between them, tsp finishes a window where it stalls.
struct HierarchySettings {
  int window = 12;      // side of a window, in cells
  int stall_steps = 0;  // policy moves without a cover in its window before tsp takes over;
                        // 0 = 2 x window
  double policy_reach = 2.0;  // A* flies to the window's next open cell when it is farther than
                              // this many radii of the policy's crop; nearer, the policy flies
  bool split_pieces = true;  // a window per connected piece of each tile (maps larger than
                             // the model's, where A* flies between windows)
  // On a map larger than the model was trained for, the policy's move is the argmax of Q minus
  // these (both 0: the plain greedy move, as on the maps it was trained for).
  double turn_penalty = 1.0;    // per 180 degrees of heading change: fewer turns
  double repeat_penalty = 2.0;  // for a move into a sprayed cell: fewer overflights
  double pass_penalty = 1.0;    // for leaving a pass whose next cell is open: longer passes
  int window_trials = 1;        // flights tried per window (penalty sets), the cheapest kept
};

struct PlannerSettings {
  EnvSettings env;
  EnergySettings energy;
  UavSettings uav;
  RewardSettings reward;
  GaSettings ga;
  TspSettings tsp;
  SwathSettings swath;
  HierarchySettings hierarchy;
};

// Binds every field of `settings` to the tree (keys env.*, energy.*, uav.*, reward.*, ga.*, tsp.*,
// swath.*, hierarchy.*).
// `settings` must outlive the registry.
void registerPlannerSettings(grid::SettingsRegistry& registry, PlannerSettings& settings);

// The paper's preset: units "cells" (battery and tank counted per cell, no turn term), so the
// paper's experiments and the scenario maps' benchmark rows stay reproducible.
void applyPaperPreset(PlannerSettings& settings);

}  // namespace hcpp::planner
