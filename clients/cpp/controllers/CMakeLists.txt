# The paper's controllers: four basis behaviours, crumb lists, three compositions.
add_library(arena_controllers behaviours.cpp crumbs.cpp controller.cpp)
add_library(arena::controllers ALIAS arena_controllers)
target_include_directories(arena_controllers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arena_controllers PUBLIC arena::protocol arena::rng)

add_executable(arena-controller arena_controller.cpp)
target_link_libraries(arena-controller PRIVATE arena::controllers arena::client arena::cli)
