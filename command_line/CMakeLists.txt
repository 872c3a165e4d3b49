# The one way the programs read their command lines (issue 17): CLI11 (Debian's libcli11-dev,
# found in the top-level CMakeLists.txt) with the house rules of command_line.hpp.
add_library(dilatancy_command_line STATIC command_line.cpp flag_values.cpp)
target_include_directories(dilatancy_command_line PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dilatancy_command_line PUBLIC CLI11::CLI11)
