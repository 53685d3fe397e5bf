cmake_minimum_required(VERSION 3.22)
project(arena VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(ARENA_WITH_RENDER "Build arena::render (needs OpenCV)" ON)
option(ARENA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ARENA_BUILD_BENCH "Build the benchmarks" ON)

option(ARENA_WERROR "Treat warnings in Arena's own code as errors" ON)
add_compile_options(-Wall -Wextra -Wpedantic)
if(ARENA_WERROR)
  add_compile_options(-Werror)
endif()

# ARENA_FUZZ builds the libFuzzer harnesses of fuzz/ (clang; scripts/fuzz uses build-fuzz):
# every library gets coverage instrumentation, ASan and UBSan, and UB aborts
option(ARENA_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
if(ARENA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  # lowers the map loader's cell limit (arena/core/map.h), as OSS-Fuzz builds define it
  add_compile_definitions(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
  add_link_options(-fsanitize=address,undefined)
endif()

# Debian 12 packages: see scripts/setup for the list
find_package(box2d 2.4 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_library(STB_LIBRARY stb REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image.h REQUIRED)
if(ARENA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
if(ARENA_WITH_RENDER)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
endif()

# ARENA_PROTOCOL_ONLY builds just arena::protocol and its tests (a quick loop for codec work)
option(ARENA_PROTOCOL_ONLY "Build only arena::protocol" OFF)
add_subdirectory(protocol)
if(NOT ARENA_PROTOCOL_ONLY)
  add_subdirectory(cli)
  add_subdirectory(server)
  add_subdirectory(clients/cpp)
endif()

if(ARENA_FUZZ)
  add_subdirectory(fuzz)
endif()

if(ARENA_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(cmake/ArenaTest.cmake)
  add_subdirectory(tests)
endif()
