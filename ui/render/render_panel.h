#pragma once
// The Render panel (issue 11, "Render mode in the window"): the object library (the bundled
// furniture, any OBJ/PLY file, a sphere and a box of chosen size and albedo), the placed objects
// (select, delete) and the selected one's placement, the render settings (important lights,
// fast/accurate), before/after and the GPU timings of the last frame. It edits the document's
// augmentation directly (one undo step per edit, Frame::edited) and says what to arm.
#include <optional>
#include <string>
#include <vector>

#include "reconstruct/scene/augmentation.h"
#include "render/augment_renderer.h"
#include "ui/file_browser.h"
#include "ui/render/render_edits.h"

namespace relume {

struct RenderPanelState {
  RenderPanelState();
  std::vector<LibraryItem> furniture;  // the bundled furniture (bundledFurniture)
  // The built-in shapes' size and albedo for the next drop.
  double sphere_radius_m = 0.25;
  glm::dvec3 box_size_m{0.5, 0.5, 0.5};
  glm::vec3 albedo{0.7f};
  // "Open file...": the path, the browser, the file's units and up axis.
  bool show_file = false;
  std::string path;
  FileBrowserState browser;
  double metres_per_unit = 1.0;
  int up_axis = 0;       // UpAxis as int
  std::string selected;  // the selected object's name ("" none)
  bool before = false;   // the photograph alone (B)
  std::string message;
  bool message_is_error = false;
};

struct RenderPanelInput {
  bool has_estimate = false;
  bool scene_ready = false;
  std::string scene_error;
  int light_count = 0;  // the scene's important lights
  std::optional<ObjectSource> armed;
  bool loading = false;  // a file is being read
  float progress = 0.0f;
  std::string loading_name;
  int selected_triangles = 0;
  const AugmentTimings* timings = nullptr;  // the last frame's, null: none drawn
};

struct RenderPanelResult {
  std::optional<ObjectSource> arm;  // the next click on the photograph drops this
  bool disarm = false;
  std::string deleted;    // the name of the object deleted
  std::string merge_key;  // for a held field
  std::string anchor;     // test hooks: "Sphere button at X,Y; ..."
  std::string message;    // for the status bar
};

RenderPanelResult DrawRenderPanel(const char* title, bool* open, Augmentation& edited,
                                  RenderPanelState& state, const RenderPanelInput& in);

}  // namespace relume
