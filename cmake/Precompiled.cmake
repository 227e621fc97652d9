# Precompiled headers, shared: one for the libraries and the command line (amcgen_pch; control/ has
# its own, amcgen_control_pch, as it links Eigen only), one for the
# test executables (amcgen_test_pch, with GoogleTest), and the same two compiled with the code
# generator's floating-point options for gen/codegen and its tests (a precompiled header is used
# only with the options it was compiled with).
#
# Where a fresh build spent its time (README, "Build time"): Eigen's decompositions, instantiated
# and optimised again in every file that uses them, then parsing Eigen, GoogleTest and fmt in every
# file. These headers force-include amcgen/numerics/eigen_instances.h, whose extern templates leave
# those decompositions to the one file eigen_instances.cc, and they are parsed once per build
# instead of once per file. No source includes them: a target built without them (or with
# CMAKE_DISABLE_PRECOMPILE_HEADERS) compiles the same code, only slower.
#
# Each header belongs to a small object library of its own that the real targets reuse
# (REUSE_FROM), so that they wait only for the header, not for one another.
set(AMCGEN_PCH_STD <algorithm> <array> <cmath> <complex> <limits> <optional> <stdexcept> <string> <vector>)
set(AMCGEN_PCH_HEADERS ${PROJECT_SOURCE_DIR}/design/amcgen/numerics/eigen_instances.h <fmt/format.h> ${AMCGEN_PCH_STD})

# amcgen_pch_target(<name> [FLIGHT] [HEADERS <header>...] [LIBRARIES <target>...] [OPTIONS <option>...]):
# the object library <name> that compiles the precompiled header of AMCGEN_PCH_HEADERS and these
# headers, with the include directories of these libraries and these compile options. FLIGHT: the
# header of control/, which links Eigen only: Eigen and the standard library, neither fmt nor
# eigen_instances.h (whose instances live in numerics/, a library control/ does not link).
function(amcgen_pch_target name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "FLIGHT" "" "HEADERS;LIBRARIES;OPTIONS")
  file(CONFIGURE OUTPUT ${name}.cc CONTENT "// The object file that carries ${name}'s precompiled header.\n")
  add_library(${name} OBJECT ${CMAKE_CURRENT_BINARY_DIR}/${name}.cc)
  if(arg_FLIGHT)
    target_link_libraries(${name} PRIVATE amcgen_warnings Eigen3::Eigen)
    target_precompile_headers(${name} PRIVATE <Eigen/Dense> ${AMCGEN_PCH_STD})
  else()
    target_link_libraries(${name} PRIVATE amcgen_warnings Eigen3::Eigen fmt::fmt ${arg_LIBRARIES})
    target_compile_options(${name} PRIVATE ${arg_OPTIONS})
    target_precompile_headers(${name} PRIVATE ${AMCGEN_PCH_HEADERS} ${arg_HEADERS})
  endif()
endfunction()

# amcgen_precompiled(<pch target> <target>...): these targets use that precompiled header.
function(amcgen_precompiled pch)
  foreach(target ${ARGN})
    target_precompile_headers(${target} REUSE_FROM ${pch})
  endforeach()
endfunction()
