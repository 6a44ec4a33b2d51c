#include <cmath>
#include <filesystem>

#include "geo/export.h"
#include "grid/errors.h"

namespace hcpp::geo {

namespace {

constexpr double kMinAltitude = 0.1, kMaxAltitude = 500;
constexpr double kMinSpeed = 0.1, kMaxSpeed = 50;

}  // namespace

void validateExportSettings(const ExportSettings& s, const std::string& source) {
  // The settings tree's own ranges (registerExportSettings) are the rules: the values are put
  // through a registry of their own, which names the first bad one.
  ExportSettings checked = s;
  grid::SettingsRegistry registry;
  registerExportSettings(registry, checked);
  registry.applyJson(registry.toJson(), source);
  // The one rule a range cannot say: 0 means "the cruise speed", anything else is a speed.
  if (s.transit_speed_m_s != 0 && s.transit_speed_m_s < kMinSpeed) {
    throw InputError(source + ": setting 'export.transit_speed_m_s' is " +
                     std::to_string(s.transit_speed_m_s) +
                     "; give 0 (the cruise speed) or 0.1 to 50 m/s");
  }
  if (s.spray_command == "actuator" && s.servo_channel > 6) {
    throw InputError(source + ": export.servo_channel (--servo-channel) is " +
                     std::to_string(s.servo_channel) +
                     ", and MAV_CMD_DO_SET_ACTUATOR drives actuator sets 1 to 6; give the set the "
                     "pump is assigned to");
  }
  // A servo switched between two equal pulse widths never opens (or never closes) the pump.
  if (s.spray_command == "servo" && s.servo_pwm_on == s.servo_pwm_off) {
    throw InputError(source + ": export.servo_pwm_on and export.servo_pwm_off are both " +
                     std::to_string(s.servo_pwm_on) +
                     " us, so the sprayer would never switch; give the pump's on and off pulse " +
                     "widths");
  }
}

void registerExportSettings(grid::SettingsRegistry& r, ExportSettings& s) {
  r.addDouble("export.altitude_m", &s.altitude_m, kMinAltitude, kMaxAltitude,
              "mission flight altitude above home, m");
  r.addDouble("export.speed_m_s", &s.speed_m_s, kMinSpeed, kMaxSpeed,
              "cruise ground speed for missions and leg times, m/s (spraying speed when "
              "transit_speed_m_s is set)");
  r.addDouble("export.transit_speed_m_s", &s.transit_speed_m_s, 0, kMaxSpeed,
              "ground speed between spray legs, m/s; 0: speed_m_s throughout");
  r.addChoice("export.spray_command", &s.spray_command, {"servo", "sprayer", "actuator"},
              "spray switch in missions: servo (MAV_CMD_DO_SET_SERVO, ArduPilot), sprayer "
              "(MAV_CMD_DO_SPRAYER, ArduPilot's sprayer library) or actuator "
              "(MAV_CMD_DO_SET_ACTUATOR, PX4: 1 on, -1 off on actuator set servo_channel)");
  r.addInt("export.servo_channel", &s.servo_channel, 1, 32,
           "servo output driving the pump (actuator: PX4's actuator set, 1-6)");
  r.addInt("export.servo_pwm_on", &s.servo_pwm_on, 800, 2200, "PWM for spraying on, us");
  r.addInt("export.servo_pwm_off", &s.servo_pwm_off, 800, 2200, "PWM for spraying off, us");
  r.addInt("export.max_mission_items", &s.max_mission_items, 1, 1000000,
           "warn when a mission has more items than this");
  r.addBool("export.straight_transits", &s.straight_transits,
            "missions fly sprayer-off stretches as straight lines where no obstacle is in the "
            "way (false: through every corner of the route)");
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
