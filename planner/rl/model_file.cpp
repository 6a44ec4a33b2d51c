#include "planner/rl/model_file.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "grid/errors.h"

namespace hcpp::planner::rl {

namespace {

nlohmann::json shapeJson(const ObservationShape& s) {
  return {{"channels", s.channels},       {"height", s.height}, {"width", s.width},
          {"global_size", s.global_size}, {"scalars", s.scalars}};
}

}  // namespace

nlohmann::json modelMeta(const AgentSpec& spec, const ObservationSettings& observation) {
  RlSettings rl{spec.network, spec.training};
  grid::SettingsRegistry registry;
  registerRlSettings(registry, rl);
  ObservationSettings obs = observation;
  registerObservationSettings(registry, obs);
  return {{"format", "hcpp-model"},
          {"version", kModelFormatVersion},
          {"algorithm", algorithmName(spec.algorithm)},
          {"settings", registry.toJson()},
          {"shape", shapeJson(spec.shape)}};
}

void specFromMeta(const nlohmann::json& meta, const std::string& source, AgentSpec& spec,
                  ObservationSettings& observation) {
  try {
    if (meta.value("format", "") != "hcpp-model") {
      throw InputError(source + ": not an hcpp model file");
    }
    if (meta.at("version").get<int>() != kModelFormatVersion) {
      throw InputError(source + ": model format version " + meta.at("version").dump() +
                       " is not supported (expected " + std::to_string(kModelFormatVersion) + ")");
    }
    spec.algorithm = parseAlgorithm(meta.at("algorithm").get<std::string>());
    RlSettings rl;
    grid::SettingsRegistry registry;
    registerRlSettings(registry, rl);
    registerObservationSettings(registry, observation);
    registry.applyJson(meta.at("settings"), source);
    spec.network = rl.network;
    spec.training = rl.training;
    const nlohmann::json& s = meta.at("shape");
    spec.shape.channels = s.at("channels");
    spec.shape.height = s.at("height");
    spec.shape.width = s.at("width");
    spec.shape.global_size = s.at("global_size");
    spec.shape.scalars = s.at("scalars");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": damaged model metadata (" + e.what() + ")");
  }
}

std::string shippedModelPath(Algorithm algorithm) {
  if (algorithm != Algorithm::MoeD3qn) return "";
  const char* override_dir = std::getenv("HCPP_MODELS_DIR");
  const std::filesystem::path dir = override_dir && *override_dir ? override_dir : HCPP_MODELS_DIR;
  const std::filesystem::path file = dir / (std::string(algorithmName(algorithm)) + "-general.pt");
  std::error_code ec;
  return std::filesystem::is_regular_file(file, ec) ? file.string() : std::string();
}

int generalModelMaxSide(const nlohmann::json& meta) {
  if (!meta.contains("trained_for") || !meta["trained_for"].is_object()) return 0;
  return meta["trained_for"].value("max_side", 0);
}

LoadedModel loadModel(const std::string& path, const std::string& device) {
  LoadedModel model;
  const std::string text = Agent::readMeta(path);
  model.meta = nlohmann::json::parse(text, nullptr, false);
  if (model.meta.is_discarded()) throw InputError(path + ": damaged model metadata");
  specFromMeta(model.meta, path, model.spec, model.observation);
  model.spec.device = device;
  model.plan_tau = model.meta.value("plan_tau", model.spec.training.tau_min);
  model.agent = std::make_unique<Agent>(model.spec, 0);
  model.agent->loadModelWeights(path);
  return model;
}

}  // namespace hcpp::planner::rl
