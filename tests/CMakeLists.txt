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
  test_checkpoint
  test_contact_laws
  test_threads
  test_pair_loop_avx2
  test_sweep
  test_test_hooks
  test_hertz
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

# Issue 17, without processes: job states, a sweep's state and ETA rules and its JSON
# (server/sweep_status.hpp); the strict JSON-object reader every door shares (object_reader.hpp).
if(TARGET dilatancy_service)
  add_executable(test_sweep_status test_sweep_status.cpp)
  target_link_libraries(test_sweep_status PRIVATE dilatancy_service GTest::gtest_main)
  set_target_properties(test_sweep_status PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(test_sweep_status DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
  # Adaptive sweeps' planner on synthetic δφ(γ) (server/analysis/refinement.hpp, issue 18).
  add_executable(test_refinement test_refinement.cpp)
  target_link_libraries(test_refinement PRIVATE dilatancy_service GTest::gtest_main)
  set_target_properties(test_refinement PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(test_refinement DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
  # A round lands once across restarts and concurrent planners (a real SQLite file).
  add_executable(test_result_fields test_result_fields.cpp)
  target_link_libraries(test_result_fields PRIVATE dilatancy_service GTest::gtest_main)
  target_include_directories(test_result_fields PRIVATE support)
  set_target_properties(test_result_fields PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(test_result_fields DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
  # Counts kept per sweep and state, and group commit (issue 33).
  add_executable(test_sweep_counts test_sweep_counts.cpp)
  target_link_libraries(test_sweep_counts PRIVATE dilatancy_service GTest::gtest_main)
  target_include_directories(test_sweep_counts PRIVATE support)
  set_target_properties(test_sweep_counts PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(test_sweep_counts DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
  add_executable(test_refinement_store test_refinement_store.cpp)
  target_link_libraries(test_refinement_store PRIVATE dilatancy_service GTest::gtest_main)
  target_include_directories(test_refinement_store PRIVATE support)
  set_target_properties(test_refinement_store PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(test_refinement_store DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
endif()
add_executable(test_object_reader test_object_reader.cpp)
target_link_libraries(test_object_reader PRIVATE dilatancy_json GTest::gtest_main)
set_target_properties(test_object_reader PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(test_object_reader DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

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

# Checkpoints and restart through dilatancy-run (issue 16).
foreach(c checkpoint_flags checkpoint_resume)
  add_test(NAME cli.${c}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_checkpoint_cli.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR} ${c})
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
  # An adaptive sweep (issue 18): the refinement card live, the phase diagram's boundary γ_c(μ).
  add_test(NAME web.refinement
           COMMAND ${NODE_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/web/test_refinement.mjs
                   --bin ${CMAKE_BINARY_DIR}/bin --web ${CMAKE_SOURCE_DIR}/web
                   --artifacts ${CMAKE_BINARY_DIR}/web-artifacts)
  set_tests_properties(web.logic web.page web.report web.events web.refinement PROPERTIES LABELS web TIMEOUT 600)
  # Their waits are on real jobs with one-second heartbeats: not beside the other suites' load.
  set_tests_properties(web.page web.report web.refinement PROPERTIES RUN_SERIAL TRUE)
else()
  message(WARNING "node not found: the web tests (ctest -L web) are not registered")
endif()

# The Python client (clients/python, issue 16) against a real server and workers: plain
# unittest, python3 from PATH; its pip-install check also needs pip, setuptools and wheel
# (Debian's python3-pip, python3-setuptools, python3-wheel: scripts/install-deps.sh test).
if(TARGET dilatancy-server AND TARGET dilatancy-worker)
  add_test(NAME python.client
           COMMAND python3 ${CMAKE_SOURCE_DIR}/tests/python/test_client.py
                   --server $<TARGET_FILE:dilatancy-server> --worker $<TARGET_FILE:dilatancy-worker>)
  # Its waits are bounded one by one (they add up to several minutes, plus the pip install):
  # ctest's limit comes after them, so a slow run still ends with unittest's report.
  set_tests_properties(python.client PROPERTIES LABELS service TIMEOUT 600)
endif()

# schema/openapi.yaml held to the server (issue 32: the API's one source of truth): the routes
# dilatancy-server installs against the documented paths both ways (api.routes), every
# documented example valid under its schema (api.examples), and live answers of a real server
# with a real worker valid under their documented schemas, the examples with their keys
# (api.live). Skip (77) without python3-yaml or python3-jsonschema.
find_program(DILATANCY_DUMP_PYTHON3 NAMES python3)
if(DILATANCY_DUMP_PYTHON3 AND TARGET dilatancy-server AND TARGET dilatancy-worker)
  foreach(what routes examples live)
    add_test(NAME api.${what}
             COMMAND ${DILATANCY_DUMP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/api/test_openapi.py
                     --bin ${CMAKE_BINARY_DIR}/bin --source ${CMAKE_SOURCE_DIR} ${what})
    set_tests_properties(api.${what} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS api)
  endforeach()
endif()

# Dumps that standard tools read (issue 16; engine/include/dilatancy/dump.hpp): the writers'
# formats on a known frame, the JSON round trip, stable ids, the trajectory observer (test_dump);
# dilatancy-run's --dump-format and --dump-every refused when bad (cli.dump_flags); the LAMMPS
# dump read back by Debian's LAMMPS (`lmp`, package lammps) and the VTU by VTK's Python reader
# (python3-vtk9), every number equal to the JSON dump (dump.lammps, dump.vtk); the server's
# GET /api/jobs/{id}/snapshot?format= against the stored JSON (dump.server). The reader tests
# skip (exit 77) where their reader is missing.
add_executable(test_dump test_dump.cpp)
target_link_libraries(test_dump PRIVATE dilatancy_test_support dilatancy_json GTest::gtest_main)
set_target_properties(test_dump PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(test_dump DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
add_test(NAME cli.dump_flags
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_dump_cli.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR} dump_flags)
add_test(NAME cli.dump_files
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_dump_cli.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR} dump_files)
set_tests_properties(cli.dump_flags cli.dump_files PROPERTIES TIMEOUT 120)
find_program(DILATANCY_DUMP_PYTHON3 NAMES python3)
if(DILATANCY_DUMP_PYTHON3)
  foreach(reader lammps vtk)
    add_test(NAME dump.${reader}
             COMMAND ${DILATANCY_DUMP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/dump/test_dump_readers.py
                     --bin ${CMAKE_BINARY_DIR}/bin --source ${CMAKE_SOURCE_DIR} ${reader})
    set_tests_properties(dump.${reader} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS dump)
  endforeach()
  if(TARGET dilatancy-server AND TARGET dilatancy-worker)
    add_test(NAME dump.server
             COMMAND ${DILATANCY_DUMP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/dump/test_dump_readers.py
                     --bin ${CMAKE_BINARY_DIR}/bin --source ${CMAKE_SOURCE_DIR} server)
    set_tests_properties(dump.server PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS "dump;service")
  endif()
else()
  message(WARNING "no python3: the dump reader tests (dump.lammps, dump.vtk, dump.server) are not registered")
endif()

# Hertz–Mindlin against Debian's LAMMPS running the same law (issue 30): head-on, oblique with
# spin and grazing two-disk collisions, to the tolerance stated in the script; skips (77)
# without lmp.
if(DILATANCY_DUMP_PYTHON3)
  add_test(NAME lammps.hertz
           COMMAND ${DILATANCY_DUMP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lammps/test_hertz_lammps.py
                   --bin ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(lammps.hertz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()

# The analysis room (issue 31): dilatancy-claims on a campaign's results file gives the
# report's verdicts, reasons and critical strains; bad input refused naming it.
if(DILATANCY_DUMP_PYTHON3 AND TARGET dilatancy-claims)
  add_test(NAME analysis.claims_cli
           COMMAND ${DILATANCY_DUMP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/analysis/test_claims_cli.py
                   --bin ${CMAKE_BINARY_DIR}/bin --source ${CMAKE_SOURCE_DIR})
  set_tests_properties(analysis.claims_cli PROPERTIES TIMEOUT 120)
  add_test(NAME analysis.refine_cli
           COMMAND ${DILATANCY_DUMP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/analysis/test_refine_cli.py
                   --bin ${CMAKE_BINARY_DIR}/bin --source ${CMAKE_SOURCE_DIR})
  set_tests_properties(analysis.refine_cli PROPERTIES TIMEOUT 120)
endif()

# The documentation (issue 32): the site builds with Debian's mkdocs under --strict (a broken
# page link or a nav entry without its page fails it), and every relative link and #anchor of
# README.md and docs/ resolves (scripts/check-links.py, which also wants every page in the nav).
add_test(NAME docs.build
         COMMAND sh -c "command -v mkdocs >/dev/null || { echo 'mkdocs is missing (Debian package mkdocs)'; exit 1; }; mkdocs build --strict --quiet -f \"$1\"/mkdocs.yml -d \"$2\"/site"
                 docs ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
add_test(NAME docs.links COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/check-links.py)
set_tests_properties(docs.build docs.links PROPERTIES TIMEOUT 120 LABELS docs)
