#include "grid/settings_registry.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include "grid/atomic_file.h"
#include "grid/errors.h"

namespace hcpp::grid {

namespace {

std::string rangeText(double min, double max) {
  std::ostringstream out;
  out << "[" << min << ", " << max << "]";
  return out.str();
}

// Flattens {"a": {"b": 1}} into ("a.b", 1) pairs; "_doc" objects are documentation only.
void flatten(const nlohmann::json& json, const std::string& prefix,
             std::vector<std::pair<std::string, nlohmann::json>>& out) {
  for (auto it = json.begin(); it != json.end(); ++it) {
    if (it.key() == "_doc") continue;
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) {
      flatten(*it, key, out);
    } else {
      out.emplace_back(key, *it);
    }
  }
}

void insertAt(nlohmann::json& root, const std::string& key, nlohmann::json value) {
  nlohmann::json* node = &root;
  std::size_t begin = 0;
  for (std::size_t dot; (dot = key.find('.', begin)) != std::string::npos; begin = dot + 1) {
    node = &(*node)[key.substr(begin, dot - begin)];
  }
  (*node)[key.substr(begin)] = std::move(value);
}

}  // namespace

void SettingsRegistry::add(Entry entry) {
  if (find(entry.key)) throw std::logic_error("setting registered twice: " + entry.key);
  entries_.push_back(std::move(entry));
}

const SettingsRegistry::Entry* SettingsRegistry::find(const std::string& key) const {
  for (const Entry& e : entries_) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

void SettingsRegistry::addDouble(const std::string& key, double* value, double min, double max,
                                 const std::string& description) {
  add({key, description, *value, [value] { return nlohmann::json(*value); },
       [value, min, max](const nlohmann::json& j, bool commit) -> std::string {
         if (!j.is_number()) return "must be a number in " + rangeText(min, max);
         const double v = j.get<double>();
         if (!std::isfinite(v) || v < min || v > max) {
           return "is " + j.dump() + ", must be in " + rangeText(min, max);
         }
         if (commit) *value = v;
         return "";
       }});
}

void SettingsRegistry::addInt(const std::string& key, int* value, int min, int max,
                              const std::string& description) {
  add({key, description, *value, [value] { return nlohmann::json(*value); },
       [value, min, max](const nlohmann::json& j, bool commit) -> std::string {
         if (!j.is_number() || (j.is_number_float() && j.get<double>() != std::floor(j.get<double>()))) {
           return "must be a whole number in " + rangeText(min, max);
         }
         const double v = j.get<double>();
         if (v < min || v > max) return "is " + j.dump() + ", must be in " + rangeText(min, max);
         if (commit) *value = static_cast<int>(v);
         return "";
       }});
}

void SettingsRegistry::addBool(const std::string& key, bool* value,
                               const std::string& description) {
  add({key, description, *value, [value] { return nlohmann::json(*value); },
       [value](const nlohmann::json& j, bool commit) -> std::string {
         if (!j.is_boolean()) return "must be true or false";
         if (commit) *value = j.get<bool>();
         return "";
       }});
}

void SettingsRegistry::addString(const std::string& key, std::string* value,
                                 const std::string& description) {
  add({key, description, *value, [value] { return nlohmann::json(*value); },
       [value](const nlohmann::json& j, bool commit) -> std::string {
         if (!j.is_string()) return "is " + j.dump() + ", must be a string";
         if (commit) *value = j.get<std::string>();
         return "";
       }});
}

void SettingsRegistry::addNumberText(const std::string& key, std::string* value,
                                     const std::string& description) {
  add({key, description, *value, [value] { return nlohmann::json(*value); },
       [value](const nlohmann::json& j, bool commit) -> std::string {
         std::string text;
         if (j.is_number()) {
           if (!std::isfinite(j.get<double>())) return "is " + j.dump() + ", must be finite";
           text = j.dump();
         } else if (j.is_string()) {
           text = j.get<std::string>();
           char* end = nullptr;
           const double v = std::strtod(text.c_str(), &end);
           if (!text.empty() && (*end != '\0' || !std::isfinite(v))) {
             return "is " + j.dump() + ", must be a number or \"\" (none)";
           }
         } else {
           return "is " + j.dump() + ", must be a number or \"\" (none)";
         }
         if (commit) *value = text;
         return "";
       }});
}

void SettingsRegistry::addChoice(const std::string& key, std::string* value,
                                 std::vector<std::string> choices,
                                 const std::string& description) {
  std::string joined;
  for (const std::string& c : choices) joined += (joined.empty() ? "" : "|") + c;
  add({key, description + " (" + joined + ")", *value, [value] { return nlohmann::json(*value); },
       [value, choices, joined](const nlohmann::json& j, bool commit) -> std::string {
         if (!j.is_string() ||
             std::find(choices.begin(), choices.end(), j.get<std::string>()) == choices.end()) {
           return "is " + j.dump() + ", must be one of " + joined;
         }
         if (commit) *value = j.get<std::string>();
         return "";
       }});
}

namespace {

// Levenshtein distance; the registry's few hundred short keys make the quadratic table cheap.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The known key a typo most likely meant: the closest within two edits, if only one is.
std::string nearestKey(const std::string& key, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_distance = 3, ties = 0;
  for (const std::string& k : known) {
    const std::size_t d = editDistance(key, k);
    if (d < best_distance) {
      best = k, best_distance = d, ties = 0;
    } else if (d == best_distance) {
      ++ties;
    }
  }
  return ties == 0 ? best : "";
}

}  // namespace

std::string SettingsRegistry::problemWith(const std::string& key, const nlohmann::json& value,
                                          const std::string& source) const {
  const Entry* entry = find(key);
  if (!entry) {
    // A section given a value ({"uav": 5}) is a known prefix, not an unknown setting.
    const std::string prefix = key + ".";
    for (const std::string& known : keys()) {
      if (known.rfind(prefix, 0) == 0) {
        return source + ": '" + key + "' is a section of settings, so it takes an " +
               "object (e.g. {\"" + known.substr(prefix.size()) + "\": ...}), not " + value.dump();
      }
    }
    const std::string near = nearestKey(key, keys());
    return source + ": unknown setting '" + key + "'" +
           (near.empty() ? "" : "; did you mean '" + near + "'?") +
           "; `hcpp config dump` lists the known ones";
  }
  const std::string error = entry->set(value, false);
  return error.empty() ? "" : source + ": setting '" + key + "' " + error;
}

namespace {

// The first problem, and how many more a file has: commands stop at one line, `hcpp config
// check` lists them all.
[[noreturn]] void throwFirstOf(const std::vector<std::string>& problems) {
  std::string message = problems.front();
  if (problems.size() > 1) {
    // "at least": config check also tries the settings together (the energy model, exports).
    message += " (and at least " + std::to_string(problems.size() - 1) +
               " more; `hcpp config check` " + "lists every problem)";
  }
  throw InputError(message);
}

}  // namespace

void SettingsRegistry::applyJson(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object()) throw InputError(source + ": settings must be a JSON object");
  std::vector<std::pair<std::string, nlohmann::json>> pairs;
  flatten(json, "", pairs);
  // Check everything first so a bad file changes nothing.
  std::vector<std::string> problems;
  for (const auto& [key, value] : pairs) {
    std::string problem = problemWith(key, value, source);
    if (!problem.empty()) problems.push_back(std::move(problem));
  }
  if (!problems.empty()) throwFirstOf(problems);
  for (const auto& [key, value] : pairs) {
    find(key)->set(value, true);
    assigned_.insert(key);
  }
}

namespace {

struct ParsedSettingsFile {
  nlohmann::json json;
  std::vector<std::string> duplicate_keys;  // dotted, each once, in file order
};

ParsedSettingsFile parseSettingsFile(const std::string& path) {
  const std::string text = readTextFile(path);
  ParsedSettingsFile parsed_file;
  // JSON readers keep the last of two equal keys, so a section written twice would silently lose
  // the first one's settings: found while parsing, per object, and refused.
  std::vector<std::set<std::string>> keys_per_object;
  std::vector<std::string> key_path;  // the key that opened each open object
  std::string last_key;
  const auto on_event = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      keys_per_object.emplace_back();
      key_path.push_back(last_key);
    } else if (event == Event::object_end) {
      if (!keys_per_object.empty()) keys_per_object.pop_back();
      if (!key_path.empty()) key_path.pop_back();
    } else if (event == Event::key && !keys_per_object.empty()) {
      last_key = parsed.get<std::string>();
      if (!keys_per_object.back().insert(last_key).second) {
        std::string duplicate;
        for (const std::string& part : key_path) {
          if (!part.empty()) duplicate += part + ".";
        }
        duplicate += last_key;
        std::vector<std::string>& found = parsed_file.duplicate_keys;
        if (std::find(found.begin(), found.end(), duplicate) == found.end()) {
          found.push_back(duplicate);
        }
      }
    } else if (event == Event::array_start) {
      last_key.clear();
    }
    return true;
  };
  try {
    parsed_file.json = nlohmann::json::parse(text, on_event);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  return parsed_file;
}

std::string duplicateKeyProblem(const std::string& path, const std::string& key) {
  return path + ": '" + key +
         "' appears twice in one object; merge them (only the last would count)";
}

}  // namespace

std::vector<std::string> SettingsRegistry::applyFileListingProblems(const std::string& path) {
  return applyFileSettings(path, /*only_if_all_valid=*/false);
}

void SettingsRegistry::applyFile(const std::string& path) {
  // Every problem is found before anything is applied, so a bad file changes nothing.
  const std::vector<std::string> problems = applyFileSettings(path, /*only_if_all_valid=*/true);
  if (!problems.empty()) throwFirstOf(problems);
}

std::vector<std::string> SettingsRegistry::applyFileSettings(const std::string& path,
                                                             bool only_if_all_valid) {
  const ParsedSettingsFile parsed = parseSettingsFile(path);
  std::vector<std::string> problems;
  for (const std::string& key : parsed.duplicate_keys) {
    problems.push_back(duplicateKeyProblem(path, key));
  }
  if (!parsed.json.is_object()) {
    problems.push_back(path + ": settings must be a JSON object");
    return problems;
  }
  std::vector<std::pair<std::string, nlohmann::json>> pairs;
  flatten(parsed.json, "", pairs);
  std::vector<bool> valid;
  for (const auto& [key, value] : pairs) {
    std::string problem = problemWith(key, value, path);
    valid.push_back(problem.empty());
    if (!problem.empty()) problems.push_back(std::move(problem));
  }
  if (only_if_all_valid && !problems.empty()) return problems;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (valid[i]) {
      find(pairs[i].first)->set(pairs[i].second, true);
      assigned_.insert(pairs[i].first);
    }
  }
  return problems;
}

void SettingsRegistry::applyOverride(const std::string& assignment, const std::string& option) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(option + " '" + assignment + "': expected KEY=VALUE, e.g. reward.cover=12");
  }
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  nlohmann::json value;
  try {
    value = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    value = text;  // a bare word such as `geodesic` is a string (and 1e999 is refused as one)
  }
  nlohmann::json tree = nlohmann::json::object();
  insertAt(tree, key, value);
  applyJson(tree, option);
}

nlohmann::json SettingsRegistry::toJson() const {
  nlohmann::json root = nlohmann::json::object();
  for (const Entry& e : entries_) insertAt(root, e.key, e.get());
  return root;
}

nlohmann::json SettingsRegistry::value(const std::string& key) const {
  const Entry* e = find(key);
  return e ? e->get() : nlohmann::json();
}

nlohmann::json SettingsRegistry::dump() const {
  nlohmann::json root = toJson();
  for (const Entry& e : entries_) {
    const auto dot = e.key.rfind('.');
    const std::string section = dot == std::string::npos ? "" : e.key.substr(0, dot);
    const std::string leaf = dot == std::string::npos ? e.key : e.key.substr(dot + 1);
    insertAt(root, section.empty() ? "_doc." + leaf : section + "._doc." + leaf,
             e.description + " [default " + e.default_value.dump() + "]");
  }
  return root;
}

std::vector<std::string> SettingsRegistry::keys() const {
  std::vector<std::string> keys;
  for (const Entry& e : entries_) keys.push_back(e.key);
  return keys;
}

}  // namespace hcpp::grid
