#pragma once
// The study of `hcpp sensitivity` (the paper's Table 3): one numeric setting at a time moved by
// +-delta (relative) around its configured value, each variant retrained and planned greedily.
// Here: the variants and the table's text. The caller trains, solves and keeps each variant's
// run (solve/resume_book.h). Library code: it throws and never prints.
#include <cstdint>
#include <string>
#include <vector>

#include "grid/route.h"
#include "grid/settings_registry.h"

namespace hcpp::experiment {

struct SensitivityVariant {
  std::string name;             // "default", "reward.cover +30 %"
  std::string key;              // "" for the default
  double value = 0;             // the moved value
  std::string tag = "default";  // its files in OUT/runs/: default, KEY_plus, KEY_minus
};

// The default, then KEY +delta and KEY -delta for each comma-separated key of `params`, moved
// from its value in `registry`. Throws InputError naming `--param KEY` for a key that is not a
// numeric setting.
std::vector<SensitivityVariant> sensitivityVariants(const grid::SettingsRegistry& registry,
                                                    const std::string& params, double delta);

// The table's title, the study's description and the column header; `init_model` is the model
// every variant was fine-tuned from ("" when each was trained from nothing).
std::string sensitivityTableHead(const std::string& algo, const std::string& map_path, double delta,
                                 std::uint64_t seed, long training_steps,
                                 const std::string& init_model = "");
// One variant's row: its value, completion, cells covered, efficiency, redundancy, length.
std::string sensitivityTableRow(const SensitivityVariant& variant, const grid::Route& route);

}  // namespace hcpp::experiment
