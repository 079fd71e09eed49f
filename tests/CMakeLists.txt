include(GoogleTest)

# The suites' CLI tests run the mimi executable, so it is built first. The TSan build runs only
# in-process threaded tests and turns this off, sparing a sanitized build of the whole app.
option(MIMI_TESTS_NEED_CLI "Build the mimi executable before the test suites" ON)

# One test executable per library: tests/<lib>/*_test.cpp -> <lib>_tests.
function(mimi_add_test_suite lib)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${lib}_tests ${sources})
  target_link_libraries(${lib}_tests PRIVATE ${ARGN} GTest::gtest_main)
  target_include_directories(${lib}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${lib}_tests PRIVATE
    MIMI_BINARY="$<TARGET_FILE:mimi>"
    MIMI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MIMI_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/../shared/testdata")
  if(MIMI_TESTS_NEED_CLI)
    add_dependencies(${lib}_tests mimi)
  endif()
  gtest_discover_tests(${lib}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${lib})
endfunction()

mimi_add_test_suite(envs envs)
mimi_add_test_suite(estimator estimator)
mimi_add_test_suite(optimizer optimizer)
mimi_add_test_suite(engine engine)
mimi_add_test_suite(app mimi_cli)
mimi_add_test_suite(session_link session_link)
mimi_add_test_suite(gui mimi_cli)
# The GUI tests close windows as a window manager would (Xvfb has none).
find_package(X11 REQUIRED)
target_sources(gui_tests PRIVATE support/window_close.cpp)
target_link_libraries(gui_tests PRIVATE X11::X11)
mimi_add_test_suite(vision vision)

# The hand-model converter against its numpy reference (skips when models/hands is not built).
add_test(NAME HandModels.ConverterMatchesReference
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/hand_models/test_convert.py)
set_tests_properties(HandModels.ConverterMatchesReference PROPERTIES SKIP_RETURN_CODE 77 LABELS hand_models)

# The layout of every C++ file against the checked-in .clang-format (skips without clang-format).
add_test(NAME Layout.ClangFormat COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format)
set_tests_properties(Layout.ClangFormat PROPERTIES SKIP_RETURN_CODE 77 LABELS layout)
