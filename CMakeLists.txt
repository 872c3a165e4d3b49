cmake_minimum_required(VERSION 3.25)
project(dilatancy VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_compile_options(-Wall -Wextra)
# sqrt and friends set errno only with math-errno; without it gcc may vectorise the pair loop.
# No -ffast-math: NaN checks and bit-for-bit reproducibility depend on IEEE semantics.
add_compile_options(-fno-math-errno)
# `#pragma omp simd` on the pair loop, without OpenMP's runtime.
add_compile_options(-fopenmp-simd)

option(DILATANCY_NATIVE "Tune for the build machine (-march=native); the default build runs on any x86-64" OFF)
if(DILATANCY_NATIVE)
  add_compile_options(-march=native)
  # gcc 12 warns inside its own AVX-512 headers (false positives).
  add_compile_options(-Wno-maybe-uninitialized)
endif()

# The whole build under AddressSanitizer and UndefinedBehaviorSanitizer (scripts/sanitize.sh).
option(DILATANCY_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
if(DILATANCY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
endif()

# libFuzzer targets for the scene and sweep parsers (fuzz/, scripts/fuzz.sh); clang only.
option(DILATANCY_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments everything)" OFF)
if(DILATANCY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DILATANCY_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  # -Wno-pass-failed: instrumented loops do not vectorise, and clang notes it at every
  # `#pragma omp simd` (60 notes); the fuzz build is not the fast one.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -Wno-pass-failed)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
# Every program's command line (command_line/): Debian's libcli11-dev, header only.
find_package(CLI11 2.1 CONFIG REQUIRED)

# Provenance baked into the binaries (issue 4 stores it with every result).
find_package(Git QUIET)
set(DILATANCY_GIT_COMMIT "unknown")
if(GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE DILATANCY_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET RESULT_VARIABLE git_rc)
  if(NOT git_rc EQUAL 0)
    set(DILATANCY_GIT_COMMIT "unknown")
  endif()
endif()

add_subdirectory(command_line)
add_subdirectory(engine)

# The sweep service: a server that owns SQLite, and workers that talk to it over HTTP.
find_package(SQLite3 3.40 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib>=0.11)
find_package(Threads REQUIRED)
add_subdirectory(slurm)
add_subdirectory(server)
add_subdirectory(worker)

if(DILATANCY_FUZZ)
  add_subdirectory(fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
  add_subdirectory(tests/command_line)  # the house rules of every command line (command_line/)
endif()
