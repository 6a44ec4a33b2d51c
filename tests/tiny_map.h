#pragma once
// The 5 x 5 two-level map with a station and an obstacle that several modules' tests plan on:
// small enough for every planner (and a learned one's short training) in well under a second.
namespace hcpp::testing {

inline constexpr const char* kTinyMapText =
    "B..11\n"
    "..1..\n"
    ".#...\n"
    "22..1\n"
    "2...2\n";

}  // namespace hcpp::testing
