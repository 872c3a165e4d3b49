# The physics: Eigen and the standard library only.
add_library(dilatancy_engine
  src/neighbor_list.cpp
  src/placement.cpp
  src/simulation.cpp
  src/params.cpp
  src/protocol.cpp
  src/protocol_geometry.cpp
  src/protocol_run.cpp
  src/stroboscopic.cpp
  src/scene.cpp
  src/moduli.cpp
  src/stability.cpp
  src/version.cpp
  src/effects.cpp
  src/observables.cpp
  src/contacts.cpp
  src/presets.cpp
  src/cost_model.cpp
  src/checkpoint.cpp
  src/pair_loop_avx512.cpp
  src/pair_loop_avx2.cpp
  src/step_team.cpp
  src/sweep.cpp
  src/test_hooks.cpp
)
target_include_directories(dilatancy_engine PUBLIC include)
# The AVX2 pair loop's `omp simd` loops vectorise only if gcc may evaluate both arms of their
# selects: without AVX-512's masked arithmetic it will not speculate an FP operation that might
# trap. No value changes (no reassociation, no contraction beyond the default).
set_source_files_properties(src/pair_loop_avx2.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
# Dumps that standard tools read (dump.hpp): the frame, LAMMPS and VTK XML writers.
target_sources(dilatancy_engine PRIVATE src/dump_frame.cpp src/dump_lammps.cpp src/dump_vtu.cpp)
# Threads: one run's steps on a team of threads (step/team.hpp).
find_package(Threads REQUIRED)
target_link_libraries(dilatancy_engine PUBLIC Eigen3::Eigen Threads::Threads)
# Provenance in a generated header that only version.cpp includes: configure_file rewrites it
# only when its text changes, so a new commit recompiles one file (as a compile definition on
# the target it recompiled the whole engine).
set(DILATANCY_BUILD_TYPE_NAME "${CMAKE_BUILD_TYPE}")
if(DILATANCY_NATIVE)
  string(APPEND DILATANCY_BUILD_TYPE_NAME "-native")
endif()
configure_file(src/build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/dilatancy_build_info.hpp @ONLY)
set_source_files_properties(src/version.cpp PROPERTIES INCLUDE_DIRECTORIES ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The one adapter between engine types and JSON.
add_library(dilatancy_json json/engine_json.cpp json/batch_json.cpp)
target_include_directories(dilatancy_json PUBLIC json)
target_link_libraries(dilatancy_json PUBLIC dilatancy_engine nlohmann_json::nlohmann_json)
# The strict JSON-object reader every door shares (the scene files here, the server's requests).
target_sources(dilatancy_json PRIVATE json/object_reader.cpp)

add_executable(dilatancy-run cli/dilatancy_run.cpp cli/progress.cpp cli/flags.cpp)
target_sources(dilatancy-run PRIVATE cli/dump_files.cpp)  # --dump-format, --dump-every
target_link_libraries(dilatancy-run PRIVATE dilatancy_json dilatancy_command_line)

add_executable(dilatancy-bench bench/dilatancy_bench.cpp)
target_link_libraries(dilatancy-bench PRIVATE dilatancy_json dilatancy_command_line)

# Microbenchmarks of the step's parts (Google Benchmark), where the library is installed.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(dilatancy-microbench bench/micro_bench.cpp)
  target_link_libraries(dilatancy-microbench PRIVATE dilatancy_engine benchmark::benchmark)
  # The pair loop's forms side by side (issue 19: the AVX2 loop against the portable one).
  add_executable(dilatancy-pair-loop-bench bench/pair_loop_bench.cpp)
  target_link_libraries(dilatancy-pair-loop-bench PRIVATE dilatancy_engine benchmark::benchmark)
endif()
