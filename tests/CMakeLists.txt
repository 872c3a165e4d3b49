find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

add_library(dilatancy_test_support STATIC support/scenes.cpp)
target_include_directories(dilatancy_test_support PUBLIC support)
target_link_libraries(dilatancy_test_support PUBLIC dilatancy_engine GTest::gtest)

set(ENGINE_TESTS
  test_collision
  test_friction
  test_conservation
  test_protocol
  test_params
  test_moduli
  test_neighbor_list
  test_hard_cases
)
foreach(t ${ENGINE_TESTS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE dilatancy_test_support GTest::gtest_main)
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The accuracy–cost study's expansion, error computation and preset table (server/study_*.cpp).
if(TARGET dilatancy_service)
  add_executable(test_study test_study.cpp)
  target_link_libraries(test_study PRIVATE dilatancy_service GTest::gtest_main)
  set_target_properties(test_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(test_study DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()

# The worker's retry backoff with jitter (worker/backoff.hpp, issue 15).
if(TARGET dilatancy_worker_backoff)
  add_executable(test_backoff test_backoff.cpp)
  target_link_libraries(test_backoff PRIVATE dilatancy_worker_backoff GTest::gtest_main)
  set_target_properties(test_backoff PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(test_backoff DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
endif()

# The command line, driven as a user would.
foreach(c two_disks protocol_scene flags_run bad_flags bad_scenes presets unstable batch)
  add_test(NAME cli.${c}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR} ${c})
  set_tests_properties(cli.${c} PROPERTIES TIMEOUT 300)
endforeach()

# dilatancy-slurm's command line, refused before anything reaches Slurm (no cluster needed).
add_test(NAME cli.slurm_flags COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_cli.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cli.slurm_flags PROPERTIES TIMEOUT 60)

# End-to-end tests of the sweep service (dilatancy-server + dilatancy-worker): ctest -L service.
add_subdirectory(service)

# scripts/campaign.sh on a tiny campaign: report, result rows, archive, and the archive brought
# back into a fresh database (issue 14).
add_test(NAME campaign.script
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/campaign/test_campaign_script.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(campaign.script PROPERTIES TIMEOUT 300 LABELS service)

# Pilots under a real Slurm: ctest -L slurm.
add_subdirectory(slurm)

# The web page (web/): its pure functions in node, and the page in Debian's chromium driven by
# npm playwright-core against a real server and workers (ctest -L web). Needs `npm ci` and, for
# web.page and web.report, /usr/bin/chromium (scripts/install-deps.sh test). Screenshots:
# build/web-artifacts/ (web.report's, with its PDF and downloads, in build/web-artifacts/report/).
find_program(NODE_EXECUTABLE NAMES node nodejs)
if(NODE_EXECUTABLE)
  add_test(NAME web.logic COMMAND ${NODE_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/web/test_logic.mjs)
  add_test(NAME web.page
           COMMAND ${NODE_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/web/test_page.mjs
                   --bin ${CMAKE_BINARY_DIR}/bin --web ${CMAKE_SOURCE_DIR}/web
                   --artifacts ${CMAKE_BINARY_DIR}/web-artifacts)
  # "Reproduce the paper": a tiny campaign through the form, its report, prints and downloads.
  add_test(NAME web.report
           COMMAND ${NODE_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/web/test_report.mjs
                   --bin ${CMAKE_BINARY_DIR}/bin --web ${CMAKE_SOURCE_DIR}/web
                   --artifacts ${CMAKE_BINARY_DIR}/web-artifacts)
  # Live updates across a dropped network (Last-Event-ID replay) and a server restart (resync).
  add_test(NAME web.events
           COMMAND ${NODE_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/web/test_events.mjs
                   --bin ${CMAKE_BINARY_DIR}/bin --web ${CMAKE_SOURCE_DIR}/web
                   --artifacts ${CMAKE_BINARY_DIR}/web-artifacts)
  set_tests_properties(web.logic web.page web.report web.events PROPERTIES LABELS web TIMEOUT 300)
  # Their waits are on real jobs with one-second heartbeats: not beside the other suites' load.
  set_tests_properties(web.page web.report PROPERTIES RUN_SERIAL TRUE)
else()
  message(WARNING "node not found: the web tests (ctest -L web) are not registered")
endif()
