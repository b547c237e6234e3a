# reconstruct/: images and HDR I/O, probe mappings, calibration, modelling, radiometry, projects.
# No GL, no windows, no ImGui (DESIGN.md section 3). One static library per domain, in its own
# folder, each linking only what it uses and the domains below it (docs/architecture.md):
#
#   base  <-  io  <-  probe  <-  model  <-  radiometry  <-  scene
#
# cmake/check_layers.cmake fails the build when a file includes a header of a domain above its
# own. relume_reconstruct is all of them, for the layers above (render/, ui/, app/).

# relume_reconstruct_domain(NAME [PUBLIC deps...] [PRIVATE deps...]): the library relume_NAME
# from NAME/*.cpp.
function(relume_reconstruct_domain name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(relume_${name} STATIC ${sources})
  target_include_directories(relume_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(relume_${name} ${ARGN})
  target_link_libraries(relume_${name} PUBLIC relume_policy)
  add_dependencies(relume_${name} relume_layer_check)
  if(RELUME_FUZZ)
    # Coverage for libFuzzer in the code it fuzzes (the readers live here); the sanitizer
    # runtime supplies the hooks, so tests and the app link as they are.
    target_compile_options(relume_${name} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# Results, progress, images, tone mapping, atomic file writes: GLM only.
relume_reconstruct_domain(base PUBLIC glm::glm)
# Image files (EXR, Radiance HDR, PFM, PNG/JPEG; libjpeg checks a JPEG without its end marker).
relume_reconstruct_domain(io PUBLIC relume_base PRIVATE ${OpenCV_LIBS} OpenEXR::OpenEXR JPEG::JPEG)
target_include_directories(relume_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Lat-long convention, probe mappings and conversion, ball detection, perspective views, the
# probe source (one probe description -> its lat-long map).
relume_reconstruct_domain(probe PUBLIC relume_io PRIVATE ${OpenCV_LIBS} TBB::tbb)
target_include_directories(relume_probe SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Calibration, primitives, the room solve, the room mesh and its import.
relume_reconstruct_domain(model PUBLIC relume_probe OpenMeshCore
  PRIVATE OpenMeshTools
  PRIVATE Eigen3::Eigen Ceres::ceres nlohmann_json::nlohmann_json
          tinyobjloader::tinyobjloader_double)
# Ray scene, patches, form factors, reflectance, lights, irradiance volume, the estimate and its
# cache.
relume_reconstruct_domain(radiometry PUBLIC relume_model
  PRIVATE embree TBB::tbb nlohmann_json::nlohmann_json Threads::Threads)
# The scene project: its file, the room and probe it describes, synthetic test rooms.
relume_reconstruct_domain(scene PUBLIC relume_radiometry PRIVATE nlohmann_json::nlohmann_json)

add_library(relume_reconstruct INTERFACE)
target_link_libraries(relume_reconstruct INTERFACE relume_scene)
