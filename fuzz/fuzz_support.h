#pragma once
// Shared by the libFuzzer targets: the one rule every target checks, and a scratch file for the
// readers that take a path.
//
// A reader given any bytes may refuse them with hcpp::InputError (the one-line message the CLI
// prints, exit 2): that is the expected outcome of most inputs. Anything else escaping (another
// exception type, such as nlohmann::json's type_error, which the CLI would report as an internal
// error) is a finding: it is printed and the process aborts, so libFuzzer saves the input. Crashes
// and sanitizer reports are findings by themselves.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

#include "grid/errors.h"

namespace hcpp::fuzz {

template <typename Body>
void expectOnlyInputErrors(Body&& body) {
  try {
    body();
  } catch (const InputError&) {
    // Refused with a message naming the problem: fine.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hcpp fuzz finding: escaped a reader as a non-InputError: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "hcpp fuzz finding: a non-std exception escaped a reader\n");
    std::abort();
  }
}

// One file per process (libFuzzer -fork/-jobs run several), rewritten for every input, so the
// readers run exactly as the CLI runs them: from a path. Under /dev/shm when it exists (no disk
// traffic at thousands of inputs per second).
inline const std::string& scratchPath(const char* extension) {
  static const std::string path = [extension] {
    const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    return std::string(dir) + "/hcpp-fuzz-" + std::to_string(getpid()) + extension;
  }();
  return path;
}

inline const std::string& writeScratch(const std::uint8_t* data, std::size_t size,
                                       const char* extension) {
  const std::string& path = scratchPath(extension);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "hcpp fuzz: cannot write the scratch file %s\n", path.c_str());
    std::abort();
  }
  return path;
}

}  // namespace hcpp::fuzz
