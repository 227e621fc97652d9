# Benchmarks, built only with -DAMCGEN_BUILD_BENCH=ON (the `bench` preset).
# Google Benchmark from Debian's libbenchmark-dev. The side-by-side comparison
# with SLICOT (GNU Octave's control package) and SciPy is run_numerics_bench.sh.
find_package(benchmark REQUIRED)

add_executable(numerics_bench numerics_bench.cc)
target_link_libraries(numerics_bench PRIVATE amcgen_sim amcgen_warnings benchmark::benchmark)

# Simulation speed of the coupled vehicle-arm model (issue: dynamics and simulator).
add_executable(simulator_bench simulator_bench.cc)
target_link_libraries(simulator_bench PRIVATE amcgen_sim amcgen_warnings benchmark::benchmark)

# Period time of the flight code's reference (issue 9: control/ as flight code).
add_executable(control_bench control_bench.cc)
target_link_libraries(control_bench PRIVATE amcgen_sim amcgen_warnings benchmark::benchmark)
amcgen_precompiled(amcgen_pch numerics_bench simulator_bench control_bench)
