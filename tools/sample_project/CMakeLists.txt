# relume_sample_project: builds samples/projects/hotel-room.relume.json from the pixel picks in
# picks.txt, renders the views they were read in, and checks the fit with a wireframe overlay.
# See README.md. Links relume_reconstruct only (no GL).
add_executable(relume_sample_project sample_project.cpp picks_file.cpp)
target_link_libraries(relume_sample_project PRIVATE relume_reconstruct relume_policy
  ${OpenCV_LIBS})
target_include_directories(relume_sample_project PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(relume_sample_project SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(relume_sample_project PRIVATE RELUME_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
