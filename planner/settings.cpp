#include "planner/settings.h"

namespace hcpp::planner {

void registerPlannerSettings(grid::SettingsRegistry& r, PlannerSettings& s) {
  constexpr double kBig = 1e9;
  r.addChoice("env.distance", &s.env.distance, {"euclidean", "geodesic"},
              "metric of the nearest-distance guidance d_t");
  r.addChoice("env.recharge", &s.env.recharge, {"auto", "agent"},
              "auto: fly to the nearest station when the battery or payload requires it; agent: "
              "the policy must return itself");
  r.addInt("env.t_max", &s.env.t_max, 0, 100000000, "episode step limit T_max; 0 = 4*cells+100");
  r.addInt("env.n_max", &s.env.n_max, 0, 100000000,
           "steps without covering a cell before the episode ends; 0 = 2*(rows+cols)+20");

  r.addChoice("energy.units", &s.energy.units, {"si", "cells"},
              "si: the UAV of uav.* in Wh, litres, metres and seconds; cells: the paper's "
              "per-cell model of the energy.* keys marked (cells) (--preset paper)");
  r.addDouble("energy.battery_capacity", &s.energy.battery_capacity, 1e-6, kBig,
              "battery energy when full");
  r.addDouble("energy.e_base", &s.energy.e_base, 0, kBig, "energy per cell flown with no payload");
  r.addDouble("energy.k_load", &s.energy.k_load, 0, kBig,
              "extra energy per cell per unit payload mass");
  r.addDouble("energy.k_wind", &s.energy.k_wind, 0, kBig,
              "extra energy per cell per m/s of headwind");
  r.addDouble("energy.wind_speed", &s.energy.wind_speed, 0, 100, "wind speed, m/s");
  r.addDouble("energy.wind_from_deg", &s.energy.wind_from_deg, 0, 360,
              "direction the wind blows from, degrees clockwise from north");
  r.addDouble("energy.noise_sigma", &s.energy.noise_sigma, 0, kBig,
              "standard deviation of the per-move energy noise (seeded)");
  r.addDouble("energy.payload_capacity", &s.energy.payload_capacity, 0, kBig,
              "payload mass when full");
  r.addDouble("energy.dose_per_cell", &s.energy.dose_per_cell, 0, kBig,
              "payload used to spray one task cell");
  r.addDouble("energy.safety_margin", &s.energy.safety_margin, 0, 0.9,
              "share of battery capacity kept in reserve for the way back");

  r.addDouble("uav.battery_wh", &s.uav.battery_wh, 1e-3, kBig, "battery energy when full, Wh");
  r.addDouble("uav.power_empty_w", &s.uav.power_empty_w, 1e-3, kBig,
              "power flying with an empty tank, W");
  r.addDouble("uav.power_full_w", &s.uav.power_full_w, 1e-3, kBig,
              "power flying with a full tank, W (at least power_empty_w)");
  r.addDouble("uav.hover_min_empty", &s.uav.hover_min_empty, 0, 10000,
              "flight time with an empty tank, minutes; with hover_min_full > 0 it sets "
              "power_empty_w = battery_wh / time (0: use the powers)");
  r.addDouble("uav.hover_min_full", &s.uav.hover_min_full, 0, 10000,
              "flight time with a full tank, minutes (see hover_min_empty)");
  r.addDouble("uav.tank_l", &s.uav.tank_l, 1e-6, 100000, "spray tank, litres");
  r.addDouble("uav.load_l", &s.uav.load_l, 0, 100000,
              "litres loaded before each sortie, at most uav.tank_l; 0 = a full tank (less on "
              "board costs less power, so a battery-limited sortie sprays more)");
  r.addBool("uav.auto_load", &s.uav.auto_load,
            "choose uav.load_l for the shortest flight: plans with a full tank and lighter "
            "loads (30-100 % of the tank; about eight plans in all) and keeps the route that "
            "covers most, then flies fastest; the route records the load (leave load_l at 0)");
  r.addDouble("uav.application_rate_l_ha", &s.uav.application_rate_l_ha, 1e-6, 100000,
              "application rate, litres per hectare");
  r.addDouble("uav.swath_m", &s.uav.swath_m, 0.1, 1000,
              "effective spray width, m (the default task-map cell size)");
  r.addDouble("uav.spray_speed_m_s", &s.uav.spray_speed_m_s, 0.1, 100,
              "ground speed while spraying, m/s");
  r.addDouble("uav.transit_speed_m_s", &s.uav.transit_speed_m_s, 0.1, 100,
              "ground speed on transit moves, m/s");
  r.addDouble("uav.reserve", &s.uav.reserve, 0, 0.9, "share of the battery kept in reserve");
  r.addDouble("uav.turn_s_per_180", &s.uav.turn_s_per_180, 0, 3600,
              "extra seconds a 180-degree turn costs (pro rata by angle)");
  r.addDouble("uav.headwind_w_per_m_s", &s.uav.headwind_w_per_m_s, 0, kBig,
              "extra power per m/s of headwind, W");

  r.addDouble("reward.cover", &s.reward.cover, -kBig, kBig, "cover a cell of the current level");
  r.addDouble("reward.early", &s.reward.early, -kBig, kBig,
              "enter an uncovered lower-priority cell before the current level is done");
  r.addDouble("reward.repeat", &s.reward.repeat, -kBig, kBig, "revisit a covered task cell");
  r.addDouble("reward.non_task", &s.reward.non_task, -kBig, kBig,
              "move onto non-task ground (the base cost)");
  r.addDouble("reward.distance", &s.reward.distance, -kBig, kBig,
              "weight of the distance guidance d_{t-1} - d_t");
  r.addDouble("reward.energy", &s.reward.energy, -kBig, kBig, "reward per unit of energy used");
  r.addDouble("reward.completion", &s.reward.completion, -kBig, kBig, "all levels covered");
  r.addDouble("reward.collision", &s.reward.collision, -kBig, kBig,
              "enter an obstacle or leave the map (ends the episode)");
  r.addDouble("reward.depletion", &s.reward.depletion, -kBig, kBig,
              "battery depleted (ends the episode)");

  r.addInt("ga.population", &s.ga.population, 4, 100000, "GA population size");
  r.addInt("ga.generations", &s.ga.generations, 1, 10000000, "GA generations");
  r.addDouble("ga.crossover_rate", &s.ga.crossover_rate, 0, 1, "probability of order crossover");
  r.addDouble("ga.mutation_rate", &s.ga.mutation_rate, 0, 1,
              "probability of a swap or inversion mutation per child");
  r.addInt("ga.tournament", &s.ga.tournament, 1, 1000, "tournament size for selection");
  r.addInt("ga.elites", &s.ga.elites, 0, 1000, "best individuals copied unchanged");

  r.addInt("tsp.exact_distance_limit", &s.tsp.exact_distance_limit, 0, 100000,
           "levels with at most this many cells use exact geodesic distances");
  r.addInt("tsp.neighbours", &s.tsp.neighbours, 2, 100, "candidate neighbours per cell");
  r.addInt("tsp.improvement_rounds", &s.tsp.improvement_rounds, 0, 100000,
           "passes of 2-opt and Or-opt per level");
  r.addInt("tsp.retour_limit", &s.tsp.retour_limit, 0, 100000000,
           "maps with more task cells than this skip the second recharge strategy (re-touring "
           "from the station), which doubles the planning time");

  r.addInt("hierarchy.window", &s.hierarchy.window, 3, 255,
           "general learned model on a map larger than it was trained for: side of the windows "
           "(cells) it covers one at a time, in a classical tour order per level");
  r.addInt("hierarchy.stall_steps", &s.hierarchy.stall_steps, 0, 100000,
           "policy moves without a cover in its window before tsp finishes the window (0: 2 x "
           "hierarchy.window)");
  r.addDouble("hierarchy.policy_reach", &s.hierarchy.policy_reach, 0, 1000,
              "general learned model on a larger map: A* flies to the window's next open cell "
              "when it is farther than this many radii of the policy's crop (the policy flies "
              "nearer ones itself, the way to the cell among its inputs)");
  r.addBool("hierarchy.split_pieces", &s.hierarchy.split_pieces,
            "general learned model on a larger map: one window per connected piece of each "
            "tile, not one per tile");
  r.addDouble("hierarchy.turn_penalty", &s.hierarchy.turn_penalty, 0, 1000,
              "general learned model on a larger map: the policy picks the move of highest Q "
              "minus this per 180 degrees of heading change (0: plain greedy)");
  r.addDouble("hierarchy.repeat_penalty", &s.hierarchy.repeat_penalty, 0, 1000,
              "general learned model on a larger map: what the policy's move is charged, on top "
              "of its Q-value, for entering a cell already sprayed (0: nothing)");
  r.addInt("hierarchy.window_trials", &s.hierarchy.window_trials, 1, 4,
           "general learned model on a larger map: flights tried per window, each with other "
           "move penalties; the one that spends the least energy there is kept (1: one)");
  r.addDouble("hierarchy.pass_penalty", &s.hierarchy.pass_penalty, 0, 1000,
              "general learned model on a larger map: what the policy's move is charged, on top "
              "of its Q-value, for leaving the straight line when the cell ahead is an open "
              "cell of its window (0: nothing)");

  r.addChoice("swath.heading", &s.swath.heading, {"auto", "rows", "columns"},
              "pass heading: auto picks, per connected region of a level, the one with fewer "
              "passes; rows: east-west passes; columns: north-south passes");
  r.addDouble("swath.split_share", &s.swath.split_share, 0, 1,
              "a pass that does not fit in what is left of a sortie is split there only when the "
              "part that fits is at least this share of a full tank; otherwise the UAV returns "
              "at the end of the previous pass");
  r.addDouble("swath.sprayed_detour", &s.swath.sprayed_detour, 0, 100,
              "transit cost of a cell of sprayed ground, on top of its length (detours round it)");
  r.addDouble("swath.uncovered_detour", &s.swath.uncovered_detour, 0, 100,
              "transit cost of an unsprayed cell of the current level, on top of its length");
  r.addBool("swath.sprayer_off_transits", &s.swath.sprayer_off_transits,
            "physical units: transits fly over unsprayed cells of the current level with the "
            "sprayer off, leaving them to their own passes (false: sprayed on the way)");
  r.addBool("swath.diagonal_spray", &s.swath.diagonal_spray,
            "physical units: false holds the sprayer off on diagonal transit moves, whose "
            "spray band does not fit the cells, leaving those cells to their own passes, and "
            "makes a pass opened by a diagonal cost a cell more");
  r.addDouble("swath.transit_turn_cost", &s.swath.transit_turn_cost, 0, 100,
              "transit cost of a change of heading in cells, on top of the turn's flight time "
              "(uav.turn_s_per_180): straighter paths home and between fields");
  r.addInt("swath.improvement_rounds", &s.swath.improvement_rounds, 0, 100000,
           "passes of 2-opt and Or-opt over each level's tour of fields");
  r.addInt("swath.variant_limit", &s.swath.variant_limit, 0, 100000000,
           "maps with at most this many task cells are flown in variants (with heading auto "
           "all-rows and all-columns too, with swath.mid_detour and swath.low_repeat_detour, "
           "with tour_order auto "
           "all three orders) and the best route kept (flight time, or moves with --preset "
           "paper)");
  r.addDouble("swath.low_repeat_detour", &s.swath.low_repeat_detour, 0, 100,
              "maps with at most swath.variant_limit task cells are also flown with this "
              "sprayed_detour (0: not), for a route that crosses less sprayed crop");
  r.addDouble("swath.mid_detour", &s.swath.mid_detour, 0, 100,
              "maps with at most swath.variant_limit task cells are also flown with this "
              "sprayed_detour (0: not), a step from the default that lands the transits elsewhere");
  r.addDouble("swath.repeat_tolerance", &s.swath.repeat_tolerance, 0, 1,
              "per heading, the fastest variant gives way to the one with the fewest repeats "
              "(entries into sprayed cells) among those of at most this share more flight time "
              "(moves with --preset paper); 0: never");
  r.addChoice("swath.tour_order", &s.swath.tour_order,
              {"auto", "near_first", "reversed", "far_first"},
              "order of each level's fields: near_first outwards from where the UAV is; reversed "
              "the same from its start flown backwards, ending near the base; far_first in rings "
              "round where the UAV is (the start, for the first level), outermost first, so the "
              "ways out cross unsprayed ground; auto: all three on maps of up to "
              "swath.variant_limit task cells, reversed on larger ones");
}

void applyPaperPreset(PlannerSettings& settings) { settings.energy.units = "cells"; }

}  // namespace hcpp::planner
