#pragma once
// Where to fly to a station along a fixed visiting order, chosen to minimise the path length
// (the paper's metric) while every stretch between recharges fits in one battery and one tank.
#include <functional>
#include <vector>

#include "planner/environment.h"
#include "planner/grid_paths.h"

namespace hcpp::planner {

// `order` is the sequence of cells to visit from the environment's current position with a full
// battery and tank. Returns, per index of `order`, whether to fly to a station right after
// visiting that cell. Uses the environment's own energy model and return paths, so the plan
// agrees with what auto recharge would accept; auto recharge stays on as a safety net.
// When `stop` returns true it gives up and returns no stops (auto recharge then places them).
std::vector<bool> planRechargeStops(const Environment& env, PathFinder& paths,
                                    const std::vector<grid::Cell>& order,
                                    const std::function<bool()>& stop = {});

}  // namespace hcpp::planner
