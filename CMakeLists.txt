cmake_minimum_required(VERSION 3.25)
project(Relume VERSION 0.1.0 LANGUAGES C CXX)

# Relume: one HDR light probe -> an editable, relightable room. Layers (DESIGN.md section 3):
#   relume_reconstruct  <-  relume_render  <-  relume_ui  <-  app (relume)
# Each layer is one target that links only the ones below it.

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
