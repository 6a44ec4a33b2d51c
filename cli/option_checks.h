#pragma once
// Number checks for command-line options. CLI11's own NonNegativeNumber / PositiveNumber name
// their range's upper end when they refuse a value, which for a double is a 309-digit number.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

#include "grid/errors.h"

namespace hcpp::cli {

// Runs a library check of an option's value (geo's rules for output names): what it refuses is
// a usage error (exit 1), like CLI11's own checks, not an unusable file (exit 2).
template <class Check>
void asUsageError(Check check) {
  try {
    check();
  } catch (const InputError& e) {
    throw CLI::ValidationError(e.what());
  }
}

inline CLI::Validator numberCheck(bool allow_zero) {
  return CLI::Validator(
      [allow_zero](std::string& text) {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool number = !text.empty() && end && *end == '\0' && std::isfinite(v);
        if (number && (allow_zero ? v >= 0 : v > 0)) return std::string();
        return "'" + text + "' is not a " + (allow_zero ? "non-negative" : "positive") +
               " finite number";
      },
      allow_zero ? "NONNEGATIVE" : "POSITIVE");
}

// The help of --search, which plan and run share.
inline constexpr const char* kSearchHelp =
    "Learned algorithms: greedy; beam:W, a Q-guided beam search of width W; or rollout:K, which "
    "tries the K moves of highest Q at every decision and lets the policy finish each "
    "(deterministic; both keep the greedy route when they find nothing better)";

inline CLI::Validator nonNegativeNumber() { return numberCheck(true); }
inline CLI::Validator positiveNumber() { return numberCheck(false); }

}  // namespace hcpp::cli
