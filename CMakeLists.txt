cmake_minimum_required(VERSION 3.25)
project(hcpp VERSION 0.1.0 DESCRIPTION "Hierarchical coverage path planning for spray UAVs"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HCPP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HCPP_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)

find_package(GDAL CONFIG REQUIRED)
find_package(PROJ CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Torch REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(ZLIB REQUIRED)
if(HCPP_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()
if(HCPP_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
endif()

# Sanitized build (scripts/test.sh --sanitize, clang): AddressSanitizer + UndefinedBehaviorSanitizer
# on every target of ours; any UB report aborts (-fno-sanitize-recover) so a test cannot pass over
# it. Third-party libraries (libtorch, GDAL, OpenCV) stay uninstrumented Debian builds.
option(HCPP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets in fuzz/ (scripts/fuzz.sh, clang only). Implies the sanitizers; adds coverage
# instrumentation for the fuzzer to every target, so it belongs in its own build directory.
option(HCPP_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(HCPP_SANITIZE OR HCPP_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HCPP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HCPP_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Warnings apply to our own targets only, not to third-party headers pulled in as SYSTEM.
add_library(hcpp_warnings INTERFACE)
target_compile_options(hcpp_warnings INTERFACE -Wall -Wextra)

# Modules, in dependency order: grid <- geo, grid <- planner <- planner/rl <- solve <- experiment,
# all <- cli.
add_subdirectory(grid)
add_subdirectory(geo)
add_subdirectory(planner)
add_subdirectory(solve)
add_subdirectory(experiment)
add_subdirectory(cli)

if(HCPP_FUZZ)
  add_subdirectory(fuzz)
endif()

if(HCPP_BUILD_TESTS OR HCPP_BUILD_BENCHMARKS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
