find_package(GTest REQUIRED)
include(GTestSuites)
find_package(orocos_kdl REQUIRED)  # test-only oracle for the arm dynamics
# The test sources compile at -O1 in Release: they set up, call the libraries (built -O2, where the time
# goes) and compare, and -O2 costs their Eigen and GoogleTest code 14 % more compile time for nothing the
# tests measure (numerics_tests: 72 against 62 CPU s). Both levels round the same (no -ffast-math, no FMA
# contraction on x86-64), so no test result depends on it. The precompiled headers must match.
set(AMCGEN_TEST_OPTIMISE $<$<CONFIG:Release>:-O1>)
amcgen_pch_target(amcgen_test_pch HEADERS <gtest/gtest.h> LIBRARIES GTest::gtest OPTIONS ${AMCGEN_TEST_OPTIMISE})

# One test executable per layer (tests/unit/<layer>/*_test.cc), linked against that layer only; one
# ctest test per GoogleTest suite, <layer>.<Suite> (cmake/GTestSuites.cmake).
function(amcgen_layer_tests layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${layer}/*_test.cc)
  add_executable(${layer}_tests ${sources})
  # One unity source per layer's tests (numerics' ten files: 73.6 CPU s as one, 82.3 s as 8 + 2).
  set_target_properties(${layer}_tests PROPERTIES UNITY_BUILD_BATCH_SIZE 0)
  target_link_libraries(${layer}_tests PRIVATE amcgen_${layer} amcgen_warnings GTest::gtest_main ${ARGN})
  target_include_directories(${layer}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
  target_compile_definitions(${layer}_tests PRIVATE AMCGEN_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  target_compile_options(${layer}_tests PRIVATE ${AMCGEN_TEST_OPTIMISE})
  amcgen_precompiled(amcgen_test_pch ${layer}_tests)
  amcgen_gtest_suites(${layer}_tests "${layer}." LABELS unit)
endfunction()

amcgen_layer_tests(numerics NLopt::nlopt)
# SLICOT (Fortran) is the independent oracle of unit/numerics/slicot_oracle_test.cc, linked into
# numerics_tests only, with the LAPACK, BLAS and gfortran runtime it calls.
function(amcgen_oracle_library var name package)
  find_library(${var} NAMES ${name} HINTS ${ARGN})
  if(NOT ${var})
    message(FATAL_ERROR "numerics_tests links ${name} for the SLICOT oracle test: install the Debian "
      "package ${package} (tools/deps.sh installs those of tools/debian-packages.txt)")
  endif()
  target_link_libraries(numerics_tests PRIVATE ${${var}})
endfunction()
amcgen_oracle_library(AMCGEN_SLICOT_LIBRARY libslicot.a libslicot-dev)
amcgen_oracle_library(AMCGEN_LAPACK_LIBRARY lapack liblapack-dev)
amcgen_oracle_library(AMCGEN_BLAS_LIBRARY blas libblas-dev)
# libgfortran.so is in the compiler's own directory, which the compiler names.
execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libgfortran.so
  OUTPUT_VARIABLE gfortran_so OUTPUT_STRIP_TRAILING_WHITESPACE)
get_filename_component(gfortran_dir "${gfortran_so}" DIRECTORY)
amcgen_oracle_library(AMCGEN_GFORTRAN_LIBRARY gfortran libgfortran-12-dev ${gfortran_dir})

amcgen_layer_tests(model ${orocos_kdl_LIBRARIES})
target_include_directories(model_tests SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
# control's tests use model/ as the oracle of its fixed-size kinematics and dynamics, and sim/ for the
# shipped scenarios and the controllers built from the spec (the allocation test flies all of them).
amcgen_layer_tests(control amcgen_sim)
amcgen_layer_tests(synthesis NLopt::nlopt)
amcgen_layer_tests(sim)
# ident's tests take the paper's hover model (unit/paper_hover_model.h) as their truth.
amcgen_layer_tests(ident)

# gen/: the code generator's units (tests/unit/gen/*_test.cc), against amcgen_codegen. The tests of
# the generated packages compile them with the host compiler (AMCGEN_TEST_CXX).
file(GLOB AMCGEN_GEN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/gen/*_test.cc)
# Like fixed_interpret_test.cc, it includes the generated code's primitives (no include guard): alone.
set_source_files_properties(unit/gen/fixed_primitives_test.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
add_executable(gen_tests ${AMCGEN_GEN_TESTS})
target_link_libraries(gen_tests PRIVATE amcgen_codegen amcgen_warnings GTest::gtest_main)
target_include_directories(gen_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit ${PROJECT_SOURCE_DIR}/templates)
target_compile_definitions(gen_tests PRIVATE AMCGEN_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  AMCGEN_TEST_CXX="${CMAKE_CXX_COMPILER}")
# The models' arithmetic exactly as written, like amcgen_codegen's (gen/CMakeLists.txt).
target_compile_options(gen_tests PRIVATE ${AMCGEN_CODEGEN_FP_OPTIONS} ${AMCGEN_TEST_OPTIMISE})
amcgen_pch_target(amcgen_gen_test_pch HEADERS <gtest/gtest.h> LIBRARIES GTest::gtest
  OPTIONS ${AMCGEN_CODEGEN_FP_OPTIONS} ${AMCGEN_TEST_OPTIMISE})
amcgen_precompiled(amcgen_gen_test_pch gen_tests)
# COST: gen's tests include the package compilations (up to 13 s each); started early on a fresh tree
# (no CTestCostData.txt), the last test of a `ctest -j2` run is not one of them alone on one core.
amcgen_gtest_suites(gen_tests "gen." LABELS unit COST 30)

# The flight application's hardware back-ends, mixer, watchdog and log (tests/unit/runtime/*_test.cc),
# against fakes: a recording sysfs tree, a servo emulator on a pseudo-terminal, a fake hardware layer.
# Built from the runtime of the committed golden package tests/data/golden/navio2-float32 (cli.generate
# keeps it byte-identical to what `amcgen generate` writes) with the package's own flags.
set(AMCGEN_GOLDEN_PKG ${CMAKE_CURRENT_SOURCE_DIR}/data/golden/navio2-float32)
file(GLOB AMCGEN_GOLDEN_RUNTIME CONFIGURE_DEPENDS ${AMCGEN_GOLDEN_PKG}/src/runtime/*.cpp)
list(FILTER AMCGEN_GOLDEN_RUNTIME EXCLUDE REGEX "/main\\.cpp$")
find_package(Threads REQUIRED)
add_library(golden_amc_runtime STATIC ${AMCGEN_GOLDEN_RUNTIME} ${AMCGEN_GOLDEN_PKG}/src/controller.cpp)
target_include_directories(golden_amc_runtime PUBLIC ${AMCGEN_GOLDEN_PKG}/include)
# templates/package_CMakeLists.txt.mustache's AMC_FLAGS (without -fstack-usage).
target_compile_options(golden_amc_runtime PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Wshadow
  -Werror -fno-exceptions -fno-rtti -ffp-contract=off -fno-tree-vectorize -fno-fast-math)
target_link_libraries(golden_amc_runtime PUBLIC Threads::Threads)
file(GLOB AMCGEN_RUNTIME_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/runtime/*.cc)
add_executable(runtime_tests ${AMCGEN_RUNTIME_TESTS})
# No RTTI, like the runtime whose interfaces (SysfsIo, Hal) the fakes derive from.
target_compile_options(runtime_tests PRIVATE -fno-rtti)
target_link_libraries(runtime_tests PRIVATE golden_amc_runtime amcgen_warnings GTest::gtest_main)
amcgen_gtest_suites(runtime_tests "runtime." LABELS unit)

# Python 3 of the tests (arch.layering, and the CLI tests' JSON checks, some 200 calls): Debian's, in
# /usr/bin, before any other, since a version manager's shim on the user's PATH (pyenv's) costs 0.4 s
# a call against 0.03 s.
find_program(AMCGEN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(AMCGEN_PYTHON3 python3 REQUIRED)
get_filename_component(AMCGEN_PYTHON3_DIR ${AMCGEN_PYTHON3} DIRECTORY)

# Architecture: every include in design/ points to its own layer or one below it.
add_test(NAME arch.layering COMMAND ${AMCGEN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/arch/check_layers.py ${PROJECT_SOURCE_DIR})
set_tests_properties(arch.layering PROPERTIES LABELS arch)

# Command-line tests: exit codes and JSON contracts of the amcgen tool itself, with that python3 first
# on their PATH.
# COST: the seconds each took on 2 cores, so that a fresh tree (no CTestCostData.txt yet) starts the
# longest first and `ctest -j` does not end on one of them alone.
set(AMCGEN_CLI_COST all=60 equiv=12 bad_specs=22 design=13 generate=25 fuzz=22 sitl=10 simulate=10 regenerate=10 identify=16
  campaign=32)
# cli.all leaves the packages of `amcgen all` (built for the host and armhf, checked) in cli_all/: the
# fixture cli.equiv, cli.fuzz and cli.sitl examine instead of generating and building them again, and
# cli.regenerate's and cli.identify's previous package.
set(AMCGEN_CLI_ALL_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli_all)
file(GLOB AMCGEN_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${AMCGEN_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  set(extra)
  if(name MATCHES "^(all|equiv|fuzz|regenerate|sitl|identify|campaign)$")
    set(extra ${AMCGEN_CLI_ALL_OUT})
  endif()
  add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:amcgen> ${PROJECT_SOURCE_DIR} ${extra})
  set(cost 5)
  foreach(entry ${AMCGEN_CLI_COST})
    if(entry MATCHES "^${name}=([0-9]+)$")
      set(cost ${CMAKE_MATCH_1})
    endif()
  endforeach()
  set_tests_properties(cli.${name} PROPERTIES LABELS cli COST ${cost}
    ENVIRONMENT_MODIFICATION "PATH=path_list_prepend:${AMCGEN_PYTHON3_DIR}")
endforeach()
set_tests_properties(cli.all PROPERTIES FIXTURES_SETUP cli_all_packages)
# cli.fuzz links the spec loader's fuzz target against the numerics library (tests/cli/fuzz.sh).
set_tests_properties(cli.fuzz PROPERTIES ENVIRONMENT AMCGEN_NUMERICS_LIB=$<TARGET_FILE:amcgen_numerics>)
set_tests_properties(cli.equiv cli.fuzz cli.regenerate cli.sitl cli.identify cli.campaign PROPERTIES FIXTURES_REQUIRED
  cli_all_packages)

# The reference stepped over a package's vector file, for tests/bench/step_instructions.sh (callgrind).
add_executable(reference_steps bench/reference_steps.cc)
target_link_libraries(reference_steps PRIVATE amcgen_codegen amcgen_warnings)
