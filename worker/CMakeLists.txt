# dilatancy-worker: claims jobs from the server over HTTP and runs the engine (server/API.md).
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
target_link_libraries(dilatancy-worker PRIVATE
  dilatancy_json nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)
