# Pilots under a real Slurm (ctest -L slurm): slurm_cluster.sh starts slurmctld and slurmd on
# localhost (a ctest fixture, stopped by its cleanup test even when a test fails), then the
# tests run a real server and real pilots via sbatch. Needs Debian's slurmctld, slurmd and
# slurm-client (scripts/install-deps.sh test).
find_program(SLURMCTLD_EXECUTABLE slurmctld PATHS /usr/sbin /sbin)
find_program(SBATCH_EXECUTABLE sbatch)
find_program(SCANCEL_EXECUTABLE scancel)
find_program(SQUEUE_EXECUTABLE squeue)
if(NOT SLURMCTLD_EXECUTABLE OR NOT SBATCH_EXECUTABLE OR NOT SCANCEL_EXECUTABLE OR NOT SQUEUE_EXECUTABLE)
  message(WARNING "slurmctld or sbatch not found: the slurm tests (ctest -L slurm) are not registered")
  return()
endif()

# A short path under /tmp, one per build tree: slurmd keeps sockets in its spool folder.
string(MD5 build_hash "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${build_hash}" 0 8 build_hash)
set(SLURM_TEST_DIR /tmp/dilatancy-slurm-${build_hash})

add_executable(test_slurm test_slurm.cpp)
target_link_libraries(test_slurm PRIVATE dilatancy_service_harness GTest::gtest_main)
add_dependencies(test_slurm dilatancy-server dilatancy-worker dilatancy-slurm)
set_target_properties(test_slurm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_compile_definitions(test_slurm PRIVATE
  DILATANCY_SLURM_BIN="$<TARGET_FILE:dilatancy-slurm>"
  DILATANCY_WORKER_BIN="$<TARGET_FILE:dilatancy-worker>"
  SCANCEL_BIN="${SCANCEL_EXECUTABLE}" SQUEUE_BIN="${SQUEUE_EXECUTABLE}")

add_test(NAME slurm.cluster_start COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh start ${SLURM_TEST_DIR})
add_test(NAME slurm.cluster_stop COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster.sh stop ${SLURM_TEST_DIR})
set_tests_properties(slurm.cluster_start PROPERTIES FIXTURES_SETUP slurm_cluster LABELS slurm TIMEOUT 60 RUN_SERIAL TRUE)
set_tests_properties(slurm.cluster_stop PROPERTIES FIXTURES_CLEANUP slurm_cluster LABELS slurm TIMEOUT 60 RUN_SERIAL TRUE)
# The node has 2 CPUs, as this machine: the pilots' tests run alone.
gtest_discover_tests(test_slurm DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS slurm RUN_SERIAL TRUE
                     FIXTURES_REQUIRED slurm_cluster ENVIRONMENT SLURM_CONF=${SLURM_TEST_DIR}/slurm.conf)
