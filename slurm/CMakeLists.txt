# Pilot workers under Slurm: the launcher module (shared with the server's /api/slurm routes)
# and the dilatancy-slurm program. No SQL and no HTTP here.
add_library(dilatancy_slurm STATIC launcher.cpp process.cpp)
target_include_directories(dilatancy_slurm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dilatancy_slurm PUBLIC dilatancy_engine)

add_executable(dilatancy-slurm main.cpp)
target_link_libraries(dilatancy-slurm PRIVATE dilatancy_slurm dilatancy_command_line nlohmann_json::nlohmann_json)
