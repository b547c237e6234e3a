# reconstruct/: images and HDR I/O, probe mappings, calibration, modelling, radiometry, projects.
# No GL, no windows, no ImGui (DESIGN.md section 3).
file(GLOB relume_reconstruct_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(relume_reconstruct STATIC ${relume_reconstruct_sources})
target_include_directories(relume_reconstruct PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relume_reconstruct
  PUBLIC glm::glm relume_policy OpenMeshCore
  PRIVATE ${OpenCV_LIBS} OpenEXR::OpenEXR TBB::tbb nlohmann_json::nlohmann_json Threads::Threads
          Eigen3::Eigen Ceres::ceres embree tinyobjloader::tinyobjloader_double)
target_include_directories(relume_reconstruct SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(RELUME_FUZZ)
  # Coverage for libFuzzer in the code it fuzzes (the readers live here); the sanitizer runtime
  # supplies the hooks, so tests and the app link as they are.
  target_compile_options(relume_reconstruct PRIVATE -fsanitize=fuzzer-no-link)
endif()
