#include "experiment/sensitivity.h"

#include <iomanip>
#include <sstream>

#include "grid/errors.h"

namespace hcpp::experiment {

std::vector<SensitivityVariant> sensitivityVariants(const grid::SettingsRegistry& registry,
                                                    const std::string& params, double delta) {
  std::vector<SensitivityVariant> variants{{"default", "", 0, "default"}};
  std::stringstream list(params);
  for (std::string key; std::getline(list, key, ',');) {
    if (key.empty()) continue;
    const nlohmann::json value = registry.value(key);
    if (!value.is_number()) {
      throw InputError("--param " + key + ": not a numeric setting; `hcpp config dump` lists them");
    }
    const double v = value.get<double>();
    for (int sign : {+1, -1}) {
      std::ostringstream name;
      name << key << " " << (sign > 0 ? "+" : "-") << std::fixed << std::setprecision(0)
           << 100 * delta << " %";
      const double moved = v * (1.0 + sign * delta);
      // Named by the side it moved to (a negative weight moves down for +delta).
      variants.push_back({name.str(), key, moved, key + (moved > v ? "_plus" : "_minus")});
    }
  }
  return variants;
}

std::string sensitivityTableHead(const std::string& algo, const std::string& map_path, double delta,
                                 std::uint64_t seed, long training_steps,
                                 const std::string& init_model) {
  std::ostringstream md;
  md << "# hcpp sensitivity: " << algo << " on " << map_path << "\n\n"
     << "One setting at a time moved by +-" << 100 * delta << " %; seed " << seed << ", "
     << training_steps << " training steps per variant"
     << (init_model.empty() ? "" : ", each fine-tuned from `" + init_model + "`")
     << "; greedy routes, no repair.\n\n"
     << "| variant | value | complete | covered | coverage efficiency | redundancy | path length "
        "|\n|---|---|---|---|---|---|---|\n";
  return md.str();
}

std::string sensitivityTableRow(const SensitivityVariant& variant, const grid::Route& route) {
  const grid::RouteMetrics& m = route.metrics;
  std::ostringstream md;
  md << "| " << variant.name << " | ";
  if (variant.key.empty()) {
    md << "-";
  } else {
    md << std::setprecision(6) << variant.value;
  }
  const bool complete = route.status == grid::RouteStatus::Complete;
  md << " | " << (complete ? "yes" : "no") << " | " << m.covered << "/" << m.task_cells << " | "
     << std::fixed << std::setprecision(4);
  // covered / steps of a route that stopped early would read as better than a complete one's.
  if (complete) {
    md << m.coverage_efficiency;
  } else {
    md << "n/a (incomplete)";
  }
  md << " | " << std::setprecision(2) << 100 * m.redundancy_rate << " % | " << m.path_length
     << " |\n";
  return md.str();
}

}  // namespace hcpp::experiment
