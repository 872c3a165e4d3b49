# dilatancy-worker: claims jobs from the server over HTTP and runs the engine (server/API.md).
# The retry backoff (backoff.hpp) is a library of its own for its unit test (tests/test_backoff.cpp).
add_library(dilatancy_worker_backoff STATIC backoff.cpp)
target_include_directories(dilatancy_worker_backoff PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(dilatancy-worker
  main.cpp
  options.cpp
  stop_signal.cpp
  log.cpp
  host_name.cpp
  server_client.cpp
  delivery.cpp
  job_runner.cpp
)
target_link_libraries(dilatancy-worker PRIVATE dilatancy_worker_backoff
  dilatancy_json dilatancy_command_line nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)
