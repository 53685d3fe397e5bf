# arena::constants: arena/protocol/constants.h, generated from constants.json at build time, for
# the protocol, the core and the controllers alike (Python and JavaScript are checked against the
# JSON by tests/python/test_constants.py)
set(ARENA_CONSTANTS_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(ARENA_CONSTANTS_H ${ARENA_CONSTANTS_DIR}/arena/protocol/constants.h)
file(MAKE_DIRECTORY ${ARENA_CONSTANTS_DIR}/arena/protocol)
add_custom_command(
  OUTPUT ${ARENA_CONSTANTS_H}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/constants.json -DOUT=${ARENA_CONSTANTS_H}
          -P ${PROJECT_SOURCE_DIR}/cmake/GenerateConstants.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/constants.json ${PROJECT_SOURCE_DIR}/cmake/GenerateConstants.cmake
  COMMENT "Generating arena/protocol/constants.h from constants.json")
add_library(arena_constants INTERFACE ${ARENA_CONSTANTS_H})
add_library(arena::constants ALIAS arena_constants)
target_include_directories(arena_constants INTERFACE ${ARENA_CONSTANTS_DIR})
