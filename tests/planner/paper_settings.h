#pragma once
// Most planner tests reproduce the paper: its per-cell energy model (the "paper" preset), with
// batteries and tanks counted in cells. Tests of the physical model build their own settings.
#include "planner/settings.h"

namespace hcpp::planner {

inline PlannerSettings paperSettings() {
  PlannerSettings settings;
  applyPaperPreset(settings);
  return settings;
}

}  // namespace hcpp::planner
