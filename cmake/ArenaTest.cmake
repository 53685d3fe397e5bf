# arena_test(NAME SOURCES... LIBS ... [SERIAL]): one GoogleTest executable per test file,
# registered with ctest; the source tree root is ARENA_SOURCE_DIR for inline fixtures.
# SERIAL keeps timing-sensitive integration tests from sharing the 2 cores with others.
include(GoogleTest)
function(arena_test name)
  cmake_parse_arguments(T "SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ARENA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ARENA_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set(serial FALSE)
  if(T_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES LABELS "${T_LABELS}" RUN_SERIAL ${serial})
endfunction()
