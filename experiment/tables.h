#pragma once
// The comparison's outputs as data and text: OUT/table.md (medians and ranges over the seeds, with
// each map's coverage bound and the paper's own figures), OUT/table.csv, which run each route
// picture shows and the reward curves of the paper's Figures 7-8. Pure functions of the results;
// the caller writes and draws them.
#include <string>
#include <vector>

#include "experiment/comparison.h"

namespace hcpp::experiment {

// table.md: a header naming the seeds (0..seeds-1) and the training budget (none said when
// `training_steps` is 0: no learned row), then per map its bound and one row per algorithm, then
// the paper's rows for the paper's maps. `init_model`: the model the learned rows were
// fine-tuned from ("" when they trained from nothing).
std::string compareMarkdown(const std::vector<MapResults>& maps, int seeds, long training_steps,
                            const std::string& init_model = "");
// table.csv: one line per map and algorithm, medians (and the path length's and efficiency's
// range).
std::string compareCsv(const std::vector<MapResults>& maps);

// The paper's own figures (section 5 and Table 3 prose) as table rows, on its maps ("two_level",
// "three_level"), not ours; "" for any other map.
std::string paperRows(const std::string& map_stem);

// The run a route picture shows: the first whose path length is the median (the median of an
// even count truncated), else the first. `runs` is not empty.
const RunRecord& medianRun(const std::vector<RunRecord>& runs);

// One curve of a map's reward plot: a learned row's first run (seed 0 when it finished), its
// episode rewards as a moving average over 20 episodes against the training step.
struct RewardCurve {
  std::string algo;
  bool emphasised = false;  // the paper's method, moe-d3qn
  std::vector<double> steps;
  std::vector<double> rewards;
};
std::vector<RewardCurve> rewardCurves(const MapResults& map);

}  // namespace hcpp::experiment
