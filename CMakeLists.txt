cmake_minimum_required(VERSION 3.25)
project(waggle VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the simulator is only useful fast.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(WAGGLE_WERROR "Treat compiler warnings as errors" OFF)
option(WAGGLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WAGGLE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(WAGGLE_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(WAGGLE_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)

add_library(waggle_options INTERFACE)
target_compile_options(waggle_options INTERFACE -Wall -Wextra -Wpedantic
  # Results must be bit-identical across builds: no fused multiply-add contraction.
  -ffp-contract=off)
if(WAGGLE_WERROR)
  target_compile_options(waggle_options INTERFACE -Werror)
endif()
if(WAGGLE_SANITIZE)
  target_compile_options(waggle_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(waggle_options INTERFACE -fsanitize=address,undefined)
endif()
if(WAGGLE_FUZZ)
  # Coverage instrumentation in every library, so the fuzzer sees the code it drives.
  target_compile_options(waggle_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(waggle_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
# Chipmunk 7 (Debian: libchipmunk-dev) for the foot-bot dynamics (src/world/footbot_physics.h).
find_path(CHIPMUNK_INCLUDE_DIR chipmunk/chipmunk.h REQUIRED)
find_library(CHIPMUNK_LIBRARY NAMES chipmunk REQUIRED)
find_path(PCG_INCLUDE_DIR pcg_random.hpp REQUIRED)

# Version and git commit, baked into the binary for `waggle --version` and run
# summaries. The commit is read at every build, not only at configure time;
# the header changes (and two files recompile) only when the commit does.
set(WAGGLE_VERSION_ARGS -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DIN=${CMAKE_SOURCE_DIR}/src/core/version.h.in
  -DOUT=${CMAKE_BINARY_DIR}/generated/waggle/version.h -DPROJECT_VERSION=${PROJECT_VERSION}
  -P ${CMAKE_SOURCE_DIR}/src/core/version.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${WAGGLE_VERSION_ARGS})
add_custom_target(waggle_version
  COMMAND ${CMAKE_COMMAND} ${WAGGLE_VERSION_ARGS}
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/waggle/version.h
  VERBATIM)

add_subdirectory(src/core)
add_subdirectory(net)
add_subdirectory(src/world)
add_subdirectory(robots)
add_subdirectory(src/scenario)
add_subdirectory(src/experiment)
add_subdirectory(src/analysis)
add_subdirectory(src/view)
add_subdirectory(src/cli)

if(WAGGLE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(WAGGLE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/bench)
endif()
if(WAGGLE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
