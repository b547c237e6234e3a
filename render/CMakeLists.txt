# render/: GL context creation (GLFW window, EGL headless), GPU resources, shaders, passes,
# read-back. Uses reconstruct/ (images, tone maps, view cameras, the room, its radiometry and the
# augmentation edits); no ImGui.
file(GLOB relume_render_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(relume_render STATIC ${relume_render_sources})
target_link_libraries(relume_render
  PUBLIC relume_reconstruct PkgConfig::EPOXY relume_policy
  PRIVATE PkgConfig::EGL PkgConfig::GLFW)
