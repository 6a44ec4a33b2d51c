#include <cmath>
#include <filesystem>

#include "geo/export.h"
#include "grid/errors.h"

namespace hcpp::geo {

namespace {

constexpr const char* kSection = "export";
constexpr double kMinAltitude = 0.1, kMaxAltitude = 500;
constexpr double kMinSpeed = 0.1, kMaxSpeed = 50;

std::string keyName(const std::string& key) {
  return std::string(kSection) + "." + key;
}

template <typename T>
void readValue(const nlohmann::json& json, const std::string& key, T& value) {
  try {
    value = json.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(keyName(key) + ": expected a " +
                     (std::is_same_v<T, std::string> ? std::string("string")
                      : std::is_integral_v<T>        ? std::string("whole number")
                                                     : std::string("number")) +
                     ", got " + json.at(key).dump());
  }
}

}  // namespace

void to_json(nlohmann::json& json, const ExportSettings& s) {
  json = {{"altitude_m", s.altitude_m},
          {"speed_m_s", s.speed_m_s},
          {"transit_speed_m_s", s.transit_speed_m_s},
          {"spray_command", s.spray_command},
          {"servo_channel", s.servo_channel},
          {"servo_pwm_on", s.servo_pwm_on},
          {"servo_pwm_off", s.servo_pwm_off},
          {"max_mission_items", s.max_mission_items}};
}

void from_json(const nlohmann::json& json, ExportSettings& settings) {
  if (!json.is_object()) {
    throw InputError(std::string(kSection) + ": expected an object of settings, got " +
                     json.dump());
  }
  ExportSettings s = settings;
  for (const auto& [key, value] : json.items()) {
    if (key == "altitude_m") {
      readValue(json, key, s.altitude_m);
    } else if (key == "speed_m_s") {
      readValue(json, key, s.speed_m_s);
    } else if (key == "transit_speed_m_s") {
      readValue(json, key, s.transit_speed_m_s);
    } else if (key == "spray_command") {
      readValue(json, key, s.spray_command);
    } else if (key == "servo_channel") {
      readValue(json, key, s.servo_channel);
    } else if (key == "servo_pwm_on") {
      readValue(json, key, s.servo_pwm_on);
    } else if (key == "servo_pwm_off") {
      readValue(json, key, s.servo_pwm_off);
    } else if (key == "max_mission_items") {
      readValue(json, key, s.max_mission_items);
    } else {
      throw InputError(keyName(key) +
                       ": unknown setting; known: altitude_m, speed_m_s, transit_speed_m_s, spray_command, "
                       "servo_channel, servo_pwm_on, servo_pwm_off, max_mission_items");
    }
    (void)value;
  }
  validateExportSettings(s, kSection);
  settings = s;
}

void validateExportSettings(const ExportSettings& s, const std::string& source) {
  const auto fail = [&](const std::string& key, const std::string& rule) {
    throw InputError(source + "." + key + ": " + rule);
  };
  if (!std::isfinite(s.altitude_m) || s.altitude_m < kMinAltitude || s.altitude_m > kMaxAltitude) {
    fail("altitude_m", "must be 0.1 to 500 m");
  }
  if (!std::isfinite(s.transit_speed_m_s) ||
      (s.transit_speed_m_s != 0 &&
       (s.transit_speed_m_s < kMinSpeed || s.transit_speed_m_s > kMaxSpeed))) {
    fail("transit_speed_m_s", "must be 0 (the cruise speed) or 0.1 to 50 m/s");
  }
  if (!std::isfinite(s.speed_m_s) || s.speed_m_s < kMinSpeed || s.speed_m_s > kMaxSpeed) {
    fail("speed_m_s", "must be 0.1 to 50 m/s");
  }
  if (s.spray_command != "servo" && s.spray_command != "sprayer") {
    fail("spray_command",
         "must be \"servo\" (MAV_CMD_DO_SET_SERVO) or \"sprayer\" "
         "(MAV_CMD_DO_SPRAYER), got \"" +
             s.spray_command + "\"");
  }
  if (s.servo_channel < 1 || s.servo_channel > 32) fail("servo_channel", "must be 1..32");
  if (s.servo_pwm_on < 800 || s.servo_pwm_on > 2200) fail("servo_pwm_on", "must be 800..2200");
  if (s.servo_pwm_off < 800 || s.servo_pwm_off > 2200) {
    fail("servo_pwm_off", "must be 800..2200");
  }
  if (s.max_mission_items < 1) fail("max_mission_items", "must be at least 1");
}

void registerExportSettings(grid::SettingsRegistry& r, ExportSettings& s) {
  r.addDouble("export.altitude_m", &s.altitude_m, kMinAltitude, kMaxAltitude,
              "mission flight altitude above home, m");
  r.addDouble("export.speed_m_s", &s.speed_m_s, kMinSpeed, kMaxSpeed,
              "cruise ground speed for missions and leg times, m/s (spraying speed when "
              "transit_speed_m_s is set)");
  r.addDouble("export.transit_speed_m_s", &s.transit_speed_m_s, 0, kMaxSpeed,
              "ground speed between spray legs, m/s; 0: speed_m_s throughout");
  r.addChoice("export.spray_command", &s.spray_command, {"servo", "sprayer"},
              "spray switch in missions: servo (MAV_CMD_DO_SET_SERVO) or sprayer "
              "(MAV_CMD_DO_SPRAYER)");
  r.addInt("export.servo_channel", &s.servo_channel, 1, 32, "servo output driving the pump");
  r.addInt("export.servo_pwm_on", &s.servo_pwm_on, 800, 2200, "PWM for spraying on, us");
  r.addInt("export.servo_pwm_off", &s.servo_pwm_off, 800, 2200, "PWM for spraying off, us");
  r.addInt("export.max_mission_items", &s.max_mission_items, 1, 1000000,
           "warn when a mission has more items than this");
}

const char* exportFormatName(ExportFormat format) {
  switch (format) {
    case ExportFormat::GeoJson:
      return "geojson";
    case ExportFormat::Kml:
      return "kml";
    case ExportFormat::Gpkg:
      return "gpkg";
    case ExportFormat::Plan:
      return "plan";
    case ExportFormat::Waypoints:
      return "waypoints";
  }
  return "geojson";
}

ExportFormat parseExportFormat(const std::string& name, const std::string& option) {
  for (ExportFormat f : {ExportFormat::GeoJson, ExportFormat::Kml, ExportFormat::Gpkg,
                         ExportFormat::Plan, ExportFormat::Waypoints}) {
    if (name == exportFormatName(f)) return f;
  }
  throw InputError(option + " " + name +
                   ": unknown export format; use geojson, kml, gpkg, plan or waypoints");
}

ExportFormat exportFormatFromPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".geojson" || ext == ".json") return ExportFormat::GeoJson;
  if (ext == ".kml") return ExportFormat::Kml;
  if (ext == ".gpkg") return ExportFormat::Gpkg;
  if (ext == ".plan") return ExportFormat::Plan;
  if (ext == ".waypoints") return ExportFormat::Waypoints;
  throw InputError(path + ": cannot tell the export format from the extension '" + ext +
                   "'; use .geojson, .kml, .gpkg, .plan or .waypoints, or give --format");
}

}  // namespace hcpp::geo
