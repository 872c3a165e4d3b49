# End-to-end tests of the sweep service (server/API.md): the real dilatancy-server and
# dilatancy-worker binaries, SQLite in a temporary folder, HTTP over loopback.
# ctest -L service runs them; each test starts its own server on a free port.
if(NOT TARGET dilatancy-server OR NOT TARGET dilatancy-worker)
  message(WARNING "tests/service: dilatancy-server or dilatancy-worker is not a target; the service tests are skipped")
  return()
endif()

add_library(dilatancy_service_harness STATIC harness.cpp)
target_include_directories(dilatancy_service_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dilatancy_service_harness PUBLIC
  PkgConfig::HTTPLIB nlohmann_json::nlohmann_json GTest::gtest Threads::Threads)
target_compile_definitions(dilatancy_service_harness PRIVATE
  DILATANCY_SERVER_BIN="$<TARGET_FILE:dilatancy-server>"
  DILATANCY_WORKER_BIN="$<TARGET_FILE:dilatancy-worker>")

set(SERVICE_TESTS
  test_sweep_e2e
  test_fault_tolerance
  test_bad_requests
  test_worker_routes
  test_cancel
  test_figures_data
  test_offline
  test_study_e2e
  test_campaign_e2e
  test_storage_faults
  test_load
  test_checkpoint_e2e
  test_adaptive_e2e
)
foreach(t ${SERVICE_TESTS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE dilatancy_service_harness GTest::gtest_main)
  add_dependencies(${t} dilatancy-server dilatancy-worker)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # The load test bounds latencies in wall time (a reader under 500 streams and 200 slow
  # clients): it runs alone, not beside other tests that take the cores.
  set(serial)
  if(t STREQUAL "test_load")
    set(serial RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS service ${serial})
endforeach()

# The migration tests build old databases with the sqlite3 C API from schema/migrations/.
target_link_libraries(test_figures_data PRIVATE SQLite::SQLite3)
target_compile_definitions(test_figures_data PRIVATE DILATANCY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Checkpoints (issue 16): the uninterrupted run by dilatancy-run, a stored checkpoint damaged
# in the database behind the server's back.
add_dependencies(test_checkpoint_e2e dilatancy-run)
target_compile_definitions(test_checkpoint_e2e PRIVATE DILATANCY_RUN_BIN="$<TARGET_FILE:dilatancy-run>")
target_link_libraries(test_checkpoint_e2e PRIVATE SQLite::SQLite3)

# The storage tests check the database file directly after the server stopped.
target_link_libraries(test_storage_faults PRIVATE SQLite::SQLite3)

# The offline round trip runs the real dilatancy-run --batch.
add_dependencies(test_offline dilatancy-run)
target_compile_definitions(test_offline PRIVATE DILATANCY_RUN_BIN="$<TARGET_FILE:dilatancy-run>")

# The claims checker (server/analysis/paper_claims.cpp) on synthetic result tables: pure, no server.
add_executable(test_claims test_claims.cpp)
target_link_libraries(test_claims PRIVATE dilatancy_analysis GTest::gtest_main)
set_target_properties(test_claims PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(test_claims DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# The crowds of event streams and slow clients the load test sends (server/bench/load_clients).
target_link_libraries(test_load PRIVATE dilatancy_load_clients)

# The event ring (server/events.cpp): replay and resync, pure, no server.
add_executable(test_events test_events.cpp)
target_link_libraries(test_events PRIVATE dilatancy_service GTest::gtest_main)
set_target_properties(test_events PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(test_events DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# The chaos run in its short form (issue 15): 40 jobs while workers are SIGKILLed every 1-5 s,
# the server twice and one worker SIGSTOPped past its lease; results checked against a clean run
# (scripts/chaos.py, python3 standard library; its own deadline, 150 s, comes before ctest's).
find_program(DILATANCY_PYTHON3 NAMES python3)
if(DILATANCY_PYTHON3)
  add_test(NAME chaos.short
           COMMAND ${DILATANCY_PYTHON3} ${CMAKE_SOURCE_DIR}/scripts/chaos.py --short
                   --server-bin $<TARGET_FILE:dilatancy-server> --worker-bin $<TARGET_FILE:dilatancy-worker>)
  set_tests_properties(chaos.short PROPERTIES TIMEOUT 240 LABELS service)
else()
  message(WARNING "tests/service: no python3; chaos.short is skipped")
endif()
