# ui/: panels, tools, undo/redo, background jobs. No GL calls outside render/.
file(GLOB_RECURSE relume_ui_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(relume_ui STATIC ${relume_ui_sources})
target_link_libraries(relume_ui
  PUBLIC relume_render relume_reconstruct relume_policy
  PRIVATE PkgConfig::IMGUI PkgConfig::GLFW)
# Help > About says which version this is.
target_compile_definitions(relume_ui PRIVATE RELUME_VERSION_TEXT="${PROJECT_VERSION}")
