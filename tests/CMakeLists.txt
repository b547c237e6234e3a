# One GoogleTest executable per file. Tests of reconstruct/ link no GL; render/ tests run on a
# headless EGL context (Mesa llvmpipe); ui/ tests run the window under Xvfb.
find_package(GTest REQUIRED)
include(GoogleTest)

set(RELUME_FIXTURES ${CMAKE_CURRENT_SOURCE_DIR}/fixtures)
set(RELUME_SAMPLES ${PROJECT_SOURCE_DIR}/samples)

# The shared helpers, compiled once (not once per test executable): fixture paths, output
# folders, image comparison.
add_library(relume_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
target_link_libraries(relume_test_support PUBLIC relume_io GTest::gtest relume_policy)
target_include_directories(relume_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(relume_test_support PRIVATE
  RELUME_FIXTURES="${RELUME_FIXTURES}" RELUME_SAMPLES="${RELUME_SAMPLES}"
  RELUME_TEST_OUTPUT="${CMAKE_BINARY_DIR}/test-output")

# relume_add_tests(FOLDER LIBS...): one executable for all of FOLDER/*_test.cpp (named
# relume_tests_FOLDER, slashes as underscores), linking LIBS; each test is still its own ctest
# run, labelled with the layer (the first part of FOLDER). One executable a folder, not one a
# file: linking ~70 executables against the whole static libraries was a large part of CI's time
# (about 12 s a link in the sanitizer build).
function(relume_add_tests folder)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  string(REGEX REPLACE "/.*" "" layer ${folder})
  string(REPLACE "/" "_" name "relume_tests_${folder}")
  add_executable(${name} ${test_sources})
  target_link_libraries(${name} PRIVATE ${ARGN} relume_test_support GTest::gtest
                        GTest::gtest_main relume_policy)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # GoogleTest and the standard headers most tests include, parsed once for all the test
  # executables (they share their flags) instead of once a file: about 2 s of each of the ~70
  # files, in each of CI's two builds.
  get_property(pch_owner GLOBAL PROPERTY relume_tests_pch_owner)
  if(pch_owner)
    target_precompile_headers(${name} REUSE_FROM ${pch_owner})
  else()
    target_precompile_headers(${name} PRIVATE <gtest/gtest.h> <algorithm> <cmath> <filesystem>
                              <string> <vector> <glm/geometric.hpp>)
    set_property(GLOBAL PROPERTY relume_tests_pch_owner ${name})
  endif()
  # Through the precompiled header, gcc 12 reports its middle-end warnings inside the standard
  # library's inlined std::string code too (outside it they are silenced as system headers'):
  # a memcpy past a string's small buffer that never happens (GCC bug 105651 and its kin).
  # ASan checks the tests' accesses at run time in CI.
  target_compile_options(${name} PRIVATE
    $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds -Wno-stringop-overflow -Wno-stringop-overread>)
  target_compile_definitions(${name} PRIVATE
    RELUME_FIXTURES="${RELUME_FIXTURES}" RELUME_SAMPLES="${RELUME_SAMPLES}"
    RELUME_TEST_OUTPUT="${CMAKE_BINARY_DIR}/test-output"
    RELUME_BINARY="$<TARGET_FILE:relume>")
  if(layer STREQUAL "app" OR layer STREQUAL "ui")
    add_dependencies(${name} relume)  # these run the real executable
  endif()
  set(test_environment "RELUME_TEST_RUN=1")
  if(RELUME_SANITIZE AND NOT layer STREQUAL "reconstruct")
    # Mesa's driver, unloaded by eglTerminate, leaves allocations LeakSanitizer cannot attribute
    # (an "unknown module", so no suppression matches): leak checking covers reconstruct/,
    # which holds no GL; ASan and UBSan still check every test for memory errors.
    set(test_environment "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS ${layer} ENVIRONMENT "${test_environment}")
endfunction()

# Each domain's tests link that domain only (a lat-long test links no Ceres); the model and
# radiometry tests build their rooms with scene/synthetic_room.h.
relume_add_tests(reconstruct/base relume_base)
relume_add_tests(reconstruct/io relume_io)
relume_add_tests(reconstruct/probe relume_probe)
relume_add_tests(reconstruct/model relume_scene)
relume_add_tests(reconstruct/radiometry relume_scene)
relume_add_tests(reconstruct/scene relume_scene)
relume_add_tests(render relume_render)
relume_add_tests(app relume_cli)
relume_add_tests(ui relume_ui)

# The layer check itself: the source tree passes, and a tree with an upward include fails,
# naming the file and the layer it must not include.
add_test(NAME layer_check.source_tree
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
add_test(NAME layer_check.refuses_an_upward_include
         COMMAND ${CMAKE_COMMAND} -DROOT=${RELUME_FIXTURES}/layer_violation
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(layer_check.refuses_an_upward_include PROPERTIES
  PASS_REGULAR_EXPRESSION
  "reconstruct/probe/mapping_helper.h: #include \"reconstruct/model/room_solve.h\" \\(reconstruct/probe must not include reconstruct/model")
set_tests_properties(layer_check.source_tree layer_check.refuses_an_upward_include
  PROPERTIES LABELS layers)

# Fuzz targets: replay tests in every build, libFuzzer binaries with RELUME_FUZZ.
add_subdirectory(fuzz)
