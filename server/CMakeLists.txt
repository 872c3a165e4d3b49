# dilatancy-server: REST/JSON over cpp-httplib, the only process that opens SQLite (API.md).
file(GLOB migration_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schema/migrations/*.sql)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/migrations.cpp
  COMMAND ${CMAKE_COMMAND} -DMIGRATIONS_DIR=${CMAKE_SOURCE_DIR}/schema/migrations
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/migrations.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${migration_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding schema migrations")

# The analysis room (issue 31): pure functions of result tables — the paper's claims, the φ_ini
# dependence, the adaptive sweeps' planner, a study's accuracy — with no store, no HTTP and no
# clock; of the engine only its tables (result fields, parameters) and its cost model. The
# routes, the command-line tools on a results file and the tests run the same code. The job
# states, the grid's axes and the goal are vocabulary the server shares from here.
add_library(dilatancy_analysis STATIC
  analysis/paper_claims.cpp
  analysis/phi_ini_dependence.cpp
  analysis/refinement.cpp
  analysis/refinement_json.cpp
  analysis/results_file.cpp
  analysis/study_analysis.cpp
  analysis/study_knobs.cpp
)
target_include_directories(dilatancy_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/analysis)
target_link_libraries(dilatancy_analysis PUBLIC dilatancy_json nlohmann_json::nlohmann_json)

# The claims, and the adaptive planner, on a results file, from the command line.
add_executable(dilatancy-claims analysis/claims_cli.cpp)
target_link_libraries(dilatancy-claims PRIVATE dilatancy_analysis dilatancy_command_line)
add_executable(dilatancy-refine analysis/refine_cli.cpp)
target_link_libraries(dilatancy-refine PRIVATE dilatancy_analysis dilatancy_command_line)

# Everything but main(): the store, the service and the routes, for the server and its tests.
add_library(dilatancy_service STATIC
  sqlite.cpp
  store.cpp
  store_refinement.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/migrations.cpp
  spec_values.cpp
  sweep_spec.cpp
  study_spec.cpp
  campaign_spec.cpp
  goal_spec.cpp
  service.cpp
  campaigns.cpp
  refinements.cpp
  sweep_status.cpp
  sweep_events.cpp
  records_json.cpp
  result_row.cpp
  offline.cpp
  pilots.cpp
  events.cpp
  http_guard.cpp
  routes.cpp
  supervisor.cpp
  log_line.cpp
)
target_include_directories(dilatancy_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dilatancy_service PUBLIC dilatancy_analysis dilatancy_json dilatancy_slurm SQLite::SQLite3
                      PkgConfig::HTTPLIB Threads::Threads)

add_executable(dilatancy-server main.cpp)
target_link_libraries(dilatancy-server PRIVATE dilatancy_service dilatancy_command_line)
target_compile_definitions(dilatancy-server PRIVATE
  DILATANCY_WEB_DIR="${CMAKE_SOURCE_DIR}/web")

# The service's own costs (submit, claim/complete, queries, requests/s) against a real server.
add_executable(dilatancy-service-bench bench/service_bench.cpp)
target_link_libraries(dilatancy-service-bench PRIVATE dilatancy_engine dilatancy_command_line PkgConfig::HTTPLIB
                      nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(dilatancy-service-bench dilatancy-server)

# Crowds of event streams and slow clients (load_clients), for the load bench and the load test.
add_library(dilatancy_load_clients STATIC bench/load_clients.cpp)
target_include_directories(dilatancy_load_clients PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bench)
target_link_libraries(dilatancy_load_clients PUBLIC Threads::Threads)

# Worker routes' latency under event streams and slowloris connections, against a real server.
add_executable(dilatancy-load-bench bench/load_bench.cpp)
target_link_libraries(dilatancy-load-bench PRIVATE dilatancy_engine dilatancy_command_line dilatancy_load_clients PkgConfig::HTTPLIB
                      nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(dilatancy-load-bench dilatancy-server)

# One server for a whole cluster (issue 33): N stand-in workers, a sweep of J jobs, V viewers.
add_executable(dilatancy-cluster-bench bench/cluster_bench.cpp)
target_link_libraries(dilatancy-cluster-bench PRIVATE dilatancy_engine dilatancy_command_line dilatancy_load_clients
                      PkgConfig::HTTPLIB nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(dilatancy-cluster-bench dilatancy-server)
