#pragma once
// One settings tree for the whole program. Each module binds its own settings structs' fields to
// dotted keys ("reward.cover", "export.altitude_m") with a default, a range and a one-line
// description; the registry then reads JSON config files, applies `key=value` overrides from the
// command line, rejects unknown keys and out-of-range values by name, and dumps the tree.
// It knows nothing about what the settings mean, so grid/ stays free of planner or export detail.
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hcpp::grid {

class SettingsRegistry {
 public:
  void addDouble(const std::string& key, double* value, double min, double max,
                 const std::string& description);
  void addInt(const std::string& key, int* value, int min, int max,
              const std::string& description);
  void addBool(const std::string& key, bool* value, const std::string& description);
  // Any text (a path); "" allowed.
  void addString(const std::string& key, std::string* value, const std::string& description);
  // A number kept as text, "" for none (an optional value): accepts a JSON number (stored as
  // its JSON text) or a string that is "" or one finite number, so `--set K=-9999` works.
  void addNumberText(const std::string& key, std::string* value, const std::string& description);
  void addChoice(const std::string& key, std::string* value, std::vector<std::string> choices,
                 const std::string& description);

  // Applies a nested JSON object ({"reward": {"cover": 12}}). Throws InputError prefixed with
  // `source` naming the first unknown key or bad value; on error nothing is changed.
  // When there is more than one problem, the message says how many more.
  void applyJson(const nlohmann::json& json, const std::string& source);
  void applyFile(const std::string& path);
  // For `hcpp config check`: every problem of the file, one line each (a duplicated key, an
  // unknown key, a bad value), with the valid settings applied so that checks of the values
  // together can follow. Throws InputError only when the file cannot be read or parsed.
  std::vector<std::string> applyFileListingProblems(const std::string& path);
  // "reward.cover=12"; throws InputError naming `option` (e.g. "--set").
  void applyOverride(const std::string& assignment, const std::string& option);

  // The current values as a nested JSON object.
  nlohmann::json toJson() const;
  // The current value of one setting ("reward.cover"); null when no setting has that key.
  nlohmann::json value(const std::string& key) const;
  // A config file with every setting's current value; each section also gets a "_doc" object with
  // one line per setting (description and default), which applyJson skips.
  nlohmann::json dump() const;
  std::vector<std::string> keys() const;
  // Whether a config file or an override gave `key` a value (a default left alone is not; a value
  // equal to the default given on purpose is).
  bool assigned(const std::string& key) const { return assigned_.count(key) > 0; }

 private:
  struct Entry {
    std::string key;
    std::string description;
    nlohmann::json default_value;
    std::function<nlohmann::json()> get;
    // Validates and converts; returns an error text or "" and leaves the value untouched on error.
    std::function<std::string(const nlohmann::json&, bool commit)> set;
  };
  const Entry* find(const std::string& key) const;
  // "" when `value` is acceptable for `key`, else the one-line message prefixed with `source`.
  std::string problemWith(const std::string& key, const nlohmann::json& value,
                          const std::string& source) const;
  // Reads and checks a settings file once and returns every problem; applies its valid
  // settings, or with `only_if_all_valid` none unless the file has no problem.
  std::vector<std::string> applyFileSettings(const std::string& path, bool only_if_all_valid);
  void add(Entry entry);
  std::vector<Entry> entries_;
  std::set<std::string> assigned_;
};

}  // namespace hcpp::grid
