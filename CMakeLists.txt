cmake_minimum_required(VERSION 3.22)
project(amcgen VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(AMCGEN_WERROR "Treat warnings as errors" OFF)
option(AMCGEN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AMCGEN_BUILD_TESTS "Build the unit, property and golden tests" ON)
option(AMCGEN_BUILD_BENCH "Build the benchmarks in tests/bench" OFF)

# Every dependency is a Debian package; nothing is downloaded at build time.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(UMFPACK REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_path(KAINJOW_MUSTACHE_INCLUDE_DIR kainjow/mustache.hpp REQUIRED)

add_library(amcgen_warnings INTERFACE)
target_compile_options(amcgen_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  $<$<BOOL:${AMCGEN_WERROR}>:-Werror>)
if(AMCGEN_SANITIZE)
  target_compile_options(amcgen_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(amcgen_warnings INTERFACE -fsanitize=address,undefined)
endif()

# Unity sources: every target compiles its files in batches of eight, so that the templates they share
# (Eigen's expressions, GoogleTest, nlohmann::json, CLI11) are instantiated and optimised once per
# batch rather than once per file (README, "Build time"). A file that must stay alone says so with
# SKIP_UNITY_BUILD_INCLUSION; names private to a file live in its anonymous namespace and must not
# clash with those of the other files of its target.
set(CMAKE_UNITY_BUILD ON)
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)

# Precompiled headers and Eigen's decompositions compiled once (cmake/Precompiled.cmake).
include(Precompiled)
amcgen_pch_target(amcgen_pch)

# design/: the library, one CMake library per layer with dependencies only downward
# (numerics <- model <- control <- synthesis <- sim; gen/ on top). tests/arch checks the includes.
add_subdirectory(design)

# gen/: the code generator and the amcgen command line.
add_subdirectory(gen)

if(AMCGEN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AMCGEN_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
