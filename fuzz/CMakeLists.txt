# libFuzzer targets for the parsers behind every door (issue 6): bytes → json::parse → the scene
# or sweep reader. Only parsing and validation run here, never the engine (a valid scene could
# run for hours). Configured by -DDILATANCY_FUZZ=ON with clang (the root CMakeLists.txt adds
# -fsanitize=address,undefined,fuzzer-no-link to everything); scripts/fuzz.sh builds and runs.

# The sweep parser alone: sweep_spec.cpp needs the engine and the JSON adapter, not SQLite or
# cpp-httplib (store.hpp only lends it the NewJob struct).
add_library(dilatancy_fuzz_sweep_spec STATIC ${CMAKE_SOURCE_DIR}/server/sweep_spec.cpp
            ${CMAKE_SOURCE_DIR}/server/spec_values.cpp ${CMAKE_SOURCE_DIR}/server/study_spec.cpp
            ${CMAKE_SOURCE_DIR}/server/goal_spec.cpp ${CMAKE_SOURCE_DIR}/server/analysis/study_knobs.cpp)
# The vocabulary the parsers share with the analysis room (job states, the goal, study knobs).
target_include_directories(dilatancy_fuzz_sweep_spec PUBLIC ${CMAKE_SOURCE_DIR}/server
                           ${CMAKE_SOURCE_DIR}/server/analysis)
target_link_libraries(dilatancy_fuzz_sweep_spec PUBLIC dilatancy_json)

foreach(t fuzz_scene fuzz_sweep)
  add_executable(${t} ${t}.cpp)
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
target_link_libraries(fuzz_scene PRIVATE dilatancy_json)
target_link_libraries(fuzz_sweep PRIVATE dilatancy_fuzz_sweep_spec)

add_custom_target(fuzz DEPENDS fuzz_scene fuzz_sweep)
