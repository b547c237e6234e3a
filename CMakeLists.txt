cmake_minimum_required(VERSION 3.25)
project(Relume VERSION 0.1.0 LANGUAGES C CXX)

# Relume: one HDR light probe -> an editable, relightable room. Layers (DESIGN.md section 3):
#   relume_reconstruct  <-  relume_render  <-  relume_ui  <-  app (relume)
# Each layer links only the ones below it; reconstruct/ is six domain libraries of its own
# (reconstruct/CMakeLists.txt). The include direction is checked on every build.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(RELUME_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RELUME_BUILD_TESTS "Build the tests" ON)
option(RELUME_BUILD_BENCH "Build the benchmarks" ON)
option(RELUME_BUILD_TOOLS "Build the tools that make the samples (tools/sample_project)" ON)

include(cmake/relume_policy.cmake)
include(cmake/relume_deps.cmake)

# The layer check (cmake/check_layers.cmake): re-run whenever a source file changes; every
# library of reconstruct/ depends on it, so a wrong include fails the build before it compiles.
file(GLOB_RECURSE relume_layer_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/reconstruct/*.h ${PROJECT_SOURCE_DIR}/reconstruct/*.cpp
     ${PROJECT_SOURCE_DIR}/render/*.h ${PROJECT_SOURCE_DIR}/render/*.cpp
     ${PROJECT_SOURCE_DIR}/ui/*.h ${PROJECT_SOURCE_DIR}/ui/*.cpp
     ${PROJECT_SOURCE_DIR}/app/*.h ${PROJECT_SOURCE_DIR}/app/*.cpp)
add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/layer_check.stamp
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DSTAMP=${CMAKE_BINARY_DIR}/layer_check.stamp
          -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  DEPENDS ${relume_layer_sources} ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking the include direction of the layers"
  VERBATIM)
add_custom_target(relume_layer_check DEPENDS ${CMAKE_BINARY_DIR}/layer_check.stamp)

add_subdirectory(reconstruct)
add_subdirectory(render)
add_subdirectory(ui)
add_subdirectory(app)
if(RELUME_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(RELUME_BUILD_TOOLS)
  add_subdirectory(tools/sample_project)
endif()
if(RELUME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
