#pragma once
// Error types shared by every module. Library code throws these; only cli/ maps them to exit codes.
#include <stdexcept>
#include <string>

namespace hcpp {

// A file or argument value the user supplied is unusable (missing, malformed, out of range).
// The message is one line that names the file or option and says what to do.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The inputs were fine but planning or training could not produce a result.
class PlanningError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hcpp
