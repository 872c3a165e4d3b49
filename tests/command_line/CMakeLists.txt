# The house rules of every command line (command_line/): unit tests of the rules and the value
# checks, and each program's flags driven as a user would (test_flags_cli.sh).
find_package(GTest 1.12 REQUIRED)
include(GoogleTest)

add_executable(test_command_line test_command_line.cpp)
target_link_libraries(test_command_line PRIVATE dilatancy_command_line GTest::gtest_main)
set_target_properties(test_command_line PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(test_command_line DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

foreach(program run worker server slurm bench)
  add_test(NAME flags.${program}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_flags_cli.sh ${CMAKE_BINARY_DIR}/bin ${program})
  set_tests_properties(flags.${program} PROPERTIES TIMEOUT 60)
endforeach()
