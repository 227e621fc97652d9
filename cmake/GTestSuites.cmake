# amcgen_gtest_suites(<target> <prefix> [COST <n>] [LABELS <label>...]): one ctest test per GoogleTest
# suite of <target>, named <prefix><Suite> (numerics.Lyapunov, synthesis.ImpedanceTune, ...), each running
# `<target> --gtest_filter=<Suite>.*`; a failure's output names the failing TEST.
#
# Why not gtest_discover_tests (one ctest test, hence one process, per TEST): a process starts in about
# 30 ms and the suites' shared fixtures (a designed controller, a tuned impedance law: up to 2.5 s) are
# built once per process, so one process per TEST ran the 613 unit tests in 128 s of processes against
# 42 s as one process per executable (README, "Build time"). A suite is the unit that shares a fixture.
#
# Like gtest_discover_tests' PRE_TEST mode, the suites are listed when ctest starts (the executable's
# --gtest_list_tests), so a fresh tree needs no build before it is configured.
function(amcgen_gtest_suites target prefix)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "COST" "LABELS")
  set(script ${CMAKE_CURRENT_BINARY_DIR}/${target}_suites.cmake)
  set(cost ${arg_COST})
  if(NOT cost)
    set(cost 0)
  endif()
  file(GENERATE OUTPUT ${script} CONTENT "\
set(exe [==[$<TARGET_FILE:${target}>]==])
set(prefix [==[${prefix}]==])
if(NOT EXISTS \"\${exe}\")
  add_test([==[${prefix}NOT_BUILT]==] [==[${prefix}NOT_BUILT]==])
  return()
endif()
execute_process(COMMAND \"\${exe}\" --gtest_list_tests OUTPUT_VARIABLE listing RESULT_VARIABLE rc
  WORKING_DIRECTORY [==[${CMAKE_CURRENT_BINARY_DIR}]==])
if(NOT rc EQUAL 0)
  add_test([==[${prefix}LIST_FAILED]==] \"\${exe}\" --gtest_list_tests)
  return()
endif()
string(REPLACE \"\\n\" \";\" lines \"\${listing}\")
foreach(line IN LISTS lines)
  # A suite line: \"Suite.\" or \"Prefix/Suite.  # TypeParam = ...\"; the tests below it are indented.
  if(line MATCHES \"^([A-Za-z0-9_/]+)\\\\.\")
    set(suite \"\${CMAKE_MATCH_1}\")
    add_test(\"\${prefix}\${suite}\" \"\${exe}\" \"--gtest_filter=\${suite}.*\")
    set_tests_properties(\"\${prefix}\${suite}\" PROPERTIES LABELS [==[${arg_LABELS}]==] COST ${cost}
      WORKING_DIRECTORY [==[${CMAKE_CURRENT_BINARY_DIR}]==])
  endif()
endforeach()
")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${script})
endfunction()
