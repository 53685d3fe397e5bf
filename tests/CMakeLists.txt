add_subdirectory(protocol)
if(NOT ARENA_PROTOCOL_ONLY)
  add_subdirectory(core)
  add_subdirectory(record)
  if(ARENA_WITH_RENDER)
    add_subdirectory(render)
  endif()
  add_subdirectory(controllers)
  add_subdirectory(net)
  add_subdirectory(integration)
endif()

# The Python suites run as ctest cases too, so one command (ctest) runs every test: the
# Python client package and conformance, the mixed-language trial, the Node.js controller,
# and the experiment scripts. They use the venv that scripts/setup makes.
# ARENA_BIN_DIR tells them where this build's programs are (tests/python/arena_run.py).
set(ARENA_PYTHON ${PROJECT_SOURCE_DIR}/.venv/bin/python)
function(arena_pytest name)
  add_test(NAME ${name} COMMAND ${ARENA_PYTHON} -m pytest -q -p no:cacheprovider ${ARGN}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES LABELS python RUN_SERIAL TRUE TIMEOUT 900
                       ENVIRONMENT ARENA_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
endfunction()
if(NOT ARENA_PROTOCOL_ONLY)
  # the C++ programs the Python suites compare the Python client with (tests/python/cpp_reference)
  add_executable(arena-test-reference python/cpp_reference/reference.cpp)
  target_link_libraries(arena-test-reference PRIVATE arena::protocol arena::rng)
  target_include_directories(arena-test-reference PRIVATE ${PROJECT_SOURCE_DIR}/protocol/src)
  add_executable(arena-test-replay python/cpp_reference/replay.cpp)
  target_link_libraries(arena-test-replay PRIVATE arena::controllers nlohmann_json::nlohmann_json)
  arena_pytest(python.client_package tests/python --ignore=tests/python/test_trial.py --ignore=tests/python/test_js.py
               --ignore=tests/python/test_viewer_server.py --ignore=tests/python/test_viewer_browser.py
               --ignore=tests/python/test_recording.py)
  arena_pytest(python.mixed_language_trial tests/python/test_trial.py)
  arena_pytest(js.controller tests/python/test_js.py)
  arena_pytest(experiments.scripts scripts/tests --ignore=scripts/tests/test_robustness.py)
  arena_pytest(experiments.robustness scripts/tests/test_robustness.py)
  arena_pytest(viewer.server tests/python/test_viewer_server.py)
  arena_pytest(viewer.browser tests/python/test_viewer_browser.py -rs)
  arena_pytest(viewer.recording tests/python/test_recording.py)
endif()
