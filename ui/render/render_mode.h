#pragma once
// Render mode (issue 11; paper section 4.1): virtual objects dropped into the photographed room,
// lit by the room and casting differential shadows onto it, after the Estimate step.
//
// The mode edits only the document's augmentation (DocumentState::augmentation: one undo step
// per drop, drag, turn or field edit, saved in the project). From the estimate that estimate
// mode publishes (ModeShared::estimate) it builds, on the UI thread through render/, the
// read-only render scene and, for picks, the placement scene; each frame's update renders the
// objects' layers for the current view and hands them to the loop (Frame::layers), which
// composites them over the photograph. Object files are read by a background job
// (object_meshes.h).
//
// Input over the photograph, while the Render panel is shown: with an object armed in the
// library, a left click drops it where the pick ray from the probe centre meets a support
// (placeObject); a left drag on an object moves it along its support (moveOnSupport); the ring's
// knob around the selected object's footprint turns it, the square on its corner scales it;
// Q/E turn by 15 degrees, [ and ] scale by 10 %, Delete removes it, B toggles before/after,
// Escape disarms.
#include <memory>
#include <optional>
#include <string>

#include "reconstruct/scene/object_placement.h"
#include "render/augment_renderer.h"
#include "render/render_scene.h"
#include "ui/mode.h"
#include "ui/render/object_meshes.h"
#include "ui/render/render_panel.h"

namespace relume {

class RenderMode final : public ModeController {
 public:
  explicit RenderMode(ModeServices services);
  ~RenderMode() override;
  const char* name() const override { return "render"; }

  void input(Frame& frame) override;
  void panels(Frame& frame) override;
  void update(Frame& frame) override;
  void overlay(Frame& frame, ImDrawList* background) override;
  void undone(const DocumentState& doc) override;
  void documentReplaced(const DocumentState& doc) override;
  bool busy() const override;
  std::string statusField() const override;
  void stop() override;
  void report(EventLog& log) const override;

 private:
  enum class Drag { kNone, kMove, kTurn, kScale };
  struct Handles {
    glm::vec2 centre{0.0f}, knob{0.0f}, corner{0.0f};
    bool knob_visible = false, corner_visible = false;
  };

  bool interactive() const;  // the scene is ready and the panel shown
  /// Whether a left press at `at` is render mode's (ModeShared::left_press_claimed).
  bool claimsPress(const Frame& frame, glm::vec2 at) const;
  void pointerPressed(Frame& frame, glm::vec2 at);
  void pointerMoved(Frame& frame, glm::vec2 at);
  void pointerReleased(Frame& frame);
  void keys(Frame& frame);
  void buildScene(const EstimateResult& estimate);
  PickRay rayAt(const Frame& frame, glm::vec2 at) const;
  std::optional<glm::dvec3> onPlane(const PickRay& ray, double z) const;
  /// The object under window pixel `at` (index into the edited augmentation), or -1.
  int objectAt(const Frame& frame, glm::vec2 at) const;
  std::optional<Handles> handlesOf(const Frame& frame, const PlacedObject& object) const;
  void say(const std::string& line, bool is_error = false);

  ModeServices services_;
  RenderPanelState panel_;
  ObjectMeshes meshes_;
  std::unique_ptr<AugmentRenderer> renderer_;
  std::unique_ptr<RenderScene> scene_;
  std::optional<PlacementScene> placement_;
  std::shared_ptr<const EstimateResult> built_for_;  // the estimate scene_ is of
  std::string scene_error_;
  std::optional<ObjectSource> armed_;  // the next click drops this
  glm::vec2 cursor_{-1.0f};
  bool hover_ = false;  // the pointer is over an object or a handle: the left button is ours
  Drag drag_ = Drag::kNone;
  std::string drag_name_;
  glm::dvec3 drag_offset_{0.0};  // object position - where the grab met the support plane
  double drag_start_scale_ = 1.0, drag_start_distance_ = 1.0;
  AugmentTimings timings_;
  bool drew_ = false;  // timings_ are of a drawn frame
  bool announced_before_ = false;
  std::optional<RenderSettings> announced_settings_;  // the shading last logged
};

}  // namespace relume
