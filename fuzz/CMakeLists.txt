# libFuzzer harnesses (clang only): ARENA_FUZZ=ON instruments every Arena library for coverage
# and ASan + UBSan (see the top-level CMakeLists.txt); scripts/fuzz builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ARENA_FUZZ needs clang (CC=clang CXX=clang++)")
endif()

add_custom_target(fuzz_all)
function(arena_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzz_all ${name})
endfunction()

arena_fuzzer(fuzz_client_decode LIBS arena::protocol)
arena_fuzzer(fuzz_server_decode LIBS arena::protocol)
target_include_directories(fuzz_server_decode PRIVATE ${PROJECT_SOURCE_DIR}/protocol/src)  # the fast path's test hooks
arena_fuzzer(fuzz_datagram_decode LIBS arena::protocol)
arena_fuzzer(fuzz_line_framer LIBS arena::protocol)
arena_fuzzer(fuzz_world_yaml LIBS arena::core)
arena_fuzzer(fuzz_map_image LIBS arena::core)
target_compile_definitions(fuzz_world_yaml PRIVATE ARENA_FUZZ_MAP_DIR="${PROJECT_SOURCE_DIR}/fuzz/maps")
