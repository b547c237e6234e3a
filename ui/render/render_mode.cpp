#include "ui/render/render_mode.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <cmath>
#include <cstdio>
#include <exception>

#include <glm/geometric.hpp>

#include "ui/estimate/estimate_state.h"
#include "ui/overlay_projection.h"
#include "ui/overlay_shape.h"
#include "ui/view/view_input.h"

namespace relume {

namespace {

constexpr double kTurnStepDeg = 15.0;
constexpr double kScaleStep = 1.1;
constexpr float kHandleRadiusPx = 9.0f;

std::string degrees(double deg) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f deg", deg);
  return text;
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", v);
  return text;
}

// The yaw normalised to (-180, 180].
double wrapDegrees(double deg) {
  deg = std::fmod(deg, 360.0);
  if (deg <= -180.0) deg += 360.0;
  if (deg > 180.0) deg -= 360.0;
  return deg;
}

}  // namespace

RenderMode::RenderMode(ModeServices services) : services_(services) {
  const std::filesystem::path samples = findSamplesFolder();
  panel_.furniture = bundledFurniture(samples);
  panel_.browser.enter(samples.empty() ? std::filesystem::current_path() : samples / "furniture");
}

RenderMode::~RenderMode() = default;

bool RenderMode::interactive() const {
  return scene_ && placement_ && services_.visible.render_panel;
}

void RenderMode::say(const std::string& line, bool is_error) {
  services_.log.line("render: " + line);
  if (is_error) services_.log.error("render: " + line);
  message_.set(line, is_error);
  panel_.message = line;
  panel_.message_is_error = is_error;
}

PickRay RenderMode::rayAt(const Frame& frame, glm::vec2 at) const {
  return pickRayAt(frame.edited.settings.camera, at, frame.window, scene_->pose());
}

std::optional<glm::dvec3> RenderMode::onPlane(const PickRay& ray, double z) const {
  if (std::abs(ray.direction.z) < 1e-9) return std::nullopt;
  const double t = (z - ray.origin.z) / ray.direction.z;
  if (t <= 0.0) return std::nullopt;
  return ray.origin + t * ray.direction;
}

int RenderMode::objectAt(const Frame& frame, glm::vec2 at) const {
  const PickRay ray = rayAt(frame, at);
  int best = -1;
  double best_t = 0.0;
  const std::vector<PlacedObject>& objects = frame.edited.augmentation.objects;
  for (size_t i = 0; i < objects.size(); ++i) {
    const ObjectMeshes::Entry* entry = meshes_.find(objects[i].source);
    if (!entry || !entry->ready) continue;
    const std::optional<double> t = hitObject(ray, objects[i], entry->bounds);
    if (t && (best < 0 || *t < best_t)) best = static_cast<int>(i), best_t = *t;
  }
  return best;
}

std::optional<RenderMode::Handles> RenderMode::handlesOf(const Frame& frame,
                                                         const PlacedObject& object) const {
  const ObjectMeshes::Entry* entry = meshes_.find(object.source);
  if (!entry || !entry->ready || !scene_) return std::nullopt;
  const ViewCamera& camera = frame.edited.settings.camera;
  const ProbePose& pose = scene_->pose();
  auto project = [&](const glm::dvec3& world, glm::vec2* pixel) {
    const glm::dvec3 d = probeFromWorldPoint(pose.world_from_probe, pose.centre_in_world, world);
    if (glm::length(d) < 1e-9) return false;
    return camera.project(glm::vec3(glm::normalize(d)), frame.window.x, frame.window.y, pixel);
  };
  const glm::dmat4 world_from_object = object.worldFromObject();
  auto world = [&](double x, double y) {
    return glm::dvec3(world_from_object * glm::dvec4(x, y, 0.0, 1.0));
  };
  const ObjectBounds& b = entry->bounds;
  const double ring = 0.6 * std::hypot(b.max.x - b.min.x, b.max.y - b.min.y) + 0.02;
  Handles h;
  if (!project(object.position_m, &h.centre)) return std::nullopt;
  // The knob on the ring, in the object's +X direction; the square on its (+x, +y) corner.
  h.knob_visible = project(world(ring, 0.0), &h.knob);
  h.corner_visible = project(world(b.max.x, b.max.y), &h.corner);
  return h;
}

bool RenderMode::claimsPress(const Frame& frame, glm::vec2 at) const {
  if (!interactive() || frame.capture.mouse_over_ui || frame.shared.left_drag_is_tool) return false;
  if (armed_ || objectAt(frame, at) >= 0) return true;
  const int selected = findObject(frame.edited.augmentation, panel_.selected);
  if (selected < 0) return false;
  const std::optional<Handles> h =
      handlesOf(frame, frame.edited.augmentation.objects[static_cast<size_t>(selected)]);
  return h && ((h->knob_visible && glm::distance(at, h->knob) <= kHandleRadiusPx) ||
               (h->corner_visible && glm::distance(at, h->corner) <= kHandleRadiusPx));
}

void RenderMode::pointerPressed(Frame& frame, glm::vec2 at) {
  Augmentation& edited = frame.edited.augmentation;
  if (armed_) {
    const ObjectMeshes::Entry* entry = meshes_.find(*armed_);
    if (!entry || !entry->ready) {
      say(entry ? entry->error : "still reading " + sourceLabel(*armed_) + ": click again",
          entry != nullptr);
      return;
    }
    const Expected<Placement> placed =
        placeObject(*placement_, rayAt(frame, at), entry->bounds, 0.0, 1.0);
    if (!placed) {
      say("cannot drop " + sourceLabel(*armed_) + " there: " + placed.error().message, true);
      return;
    }
    const int index = dropObject(edited, *armed_, *placed);
    const PlacedObject& o = edited.objects[static_cast<size_t>(index)];
    panel_.selected = o.name;
    std::string line = "dropped '" + o.name + "' at " + formatPoint(o.position_m);
    for (const std::string& w : placed->warnings) line += " (" + w + ")";
    say(line);
    armed_.reset();
    return;
  }
  // A handle of the selected object, else an object.
  const int selected = findObject(edited, panel_.selected);
  if (selected >= 0) {
    const PlacedObject& o = edited.objects[static_cast<size_t>(selected)];
    if (const std::optional<Handles> h = handlesOf(frame, o)) {
      const std::optional<glm::dvec3> hit = onPlane(rayAt(frame, at), o.position_m.z);
      const bool on_knob = h->knob_visible && glm::distance(at, h->knob) <= kHandleRadiusPx;
      const bool on_corner = h->corner_visible && glm::distance(at, h->corner) <= kHandleRadiusPx;
      if ((on_knob || on_corner) && hit) {
        drag_ = on_knob ? Drag::kTurn : Drag::kScale;
        drag_name_ = o.name;
        drag_start_scale_ = o.scale;
        drag_start_distance_ =
            std::max(1e-3, glm::length(glm::dvec2(*hit) - glm::dvec2(o.position_m)));
        return;
      }
    }
  }
  const int index = objectAt(frame, at);
  if (index < 0) return;
  const PlacedObject& o = edited.objects[static_cast<size_t>(index)];
  panel_.selected = o.name;
  const std::optional<glm::dvec3> hit = onPlane(rayAt(frame, at), o.position_m.z);
  if (!hit) return;
  drag_ = Drag::kMove;
  drag_name_ = o.name;
  drag_offset_ = glm::dvec3(o.position_m.x - hit->x, o.position_m.y - hit->y, 0.0);
}

void RenderMode::pointerMoved(Frame& frame, glm::vec2 at) {
  const int index = findObject(frame.edited.augmentation, drag_name_);
  if (index < 0) {
    drag_ = Drag::kNone;
    return;
  }
  PlacedObject& o = frame.edited.augmentation.objects[static_cast<size_t>(index)];
  const ObjectMeshes::Entry* entry = meshes_.find(o.source);
  if (!entry || !entry->ready) return;
  PickRay ray = rayAt(frame, at);
  if (drag_ == Drag::kMove) {
    // The grab point stays under the pointer: the ray shifted by the grab's offset meets the
    // (horizontal) support plane at the object's new origin.
    ray.origin += drag_offset_;
    const Expected<Placement> moved =
        moveOnSupport(*placement_, o.position_m.z, ray, entry->bounds, o.yaw_deg, o.scale);
    if (moved) o.position_m = moved->position_m;  // else it stays where it was last
  } else if (const std::optional<glm::dvec3> hit = onPlane(ray, o.position_m.z)) {
    const glm::dvec2 d = glm::dvec2(*hit) - glm::dvec2(o.position_m);
    if (drag_ == Drag::kTurn && glm::length(d) > 1e-6) {
      o.yaw_deg = wrapDegrees(std::atan2(d.y, d.x) * 180.0 / 3.14159265358979323846);
    } else if (drag_ == Drag::kScale) {
      o.scale = std::clamp(drag_start_scale_ * glm::length(d) / drag_start_distance_, 0.01, 100.0);
    }
  }
  frame.merge_key = "render drag " + drag_name_;
}

void RenderMode::pointerReleased(Frame& frame) {
  const int index = findObject(frame.edited.augmentation, drag_name_);
  if (index >= 0) {
    const PlacedObject& o = frame.edited.augmentation.objects[static_cast<size_t>(index)];
    if (drag_ == Drag::kMove) say("moved '" + o.name + "' to " + formatPoint(o.position_m));
    if (drag_ == Drag::kTurn) say("turned '" + o.name + "' to " + degrees(o.yaw_deg));
    if (drag_ == Drag::kScale) say("scaled '" + o.name + "' to " + number(o.scale));
  }
  drag_ = Drag::kNone;
  drag_name_.clear();
}

void RenderMode::keys(Frame& frame) {
  if (plainKeyToggled(frame.events, frame.capture, GLFW_KEY_B)) {
    panel_.before = !panel_.before;
  }
  if (plainKeyToggled(frame.events, frame.capture, GLFW_KEY_ESCAPE) && armed_) {
    armed_.reset();
    say("drop cancelled");
  }
  const int index = findObject(frame.edited.augmentation, panel_.selected);
  if (index < 0 || frame.capture.keyboard_to_ui || frame.capture.text_input) return;
  PlacedObject& o = frame.edited.augmentation.objects[static_cast<size_t>(index)];
  for (const InputEvent& e : frame.events) {
    if (e.kind != InputEvent::Kind::kKey || e.action == GLFW_RELEASE) continue;
    if ((e.mods & (GLFW_MOD_CONTROL | GLFW_MOD_ALT | GLFW_MOD_SUPER)) != 0) continue;
    if (e.key == GLFW_KEY_Q || e.key == GLFW_KEY_E) {
      o.yaw_deg = wrapDegrees(o.yaw_deg + (e.key == GLFW_KEY_Q ? kTurnStepDeg : -kTurnStepDeg));
      say("turned '" + o.name + "' to " + degrees(o.yaw_deg));
      frame.merge_key = "render turn " + o.name;
    } else if ((e.key == GLFW_KEY_DELETE || e.key == GLFW_KEY_BACKSPACE) &&
               e.action == GLFW_PRESS) {
      const std::string name = o.name;
      frame.edited.augmentation.objects.erase(frame.edited.augmentation.objects.begin() + index);
      panel_.selected.clear();
      say("deleted '" + name + "'");
      return;  // `o` is gone
    } else if (e.key == GLFW_KEY_LEFT_BRACKET || e.key == GLFW_KEY_RIGHT_BRACKET) {
      o.scale =
          std::clamp(e.key == GLFW_KEY_RIGHT_BRACKET ? o.scale * kScaleStep : o.scale / kScaleStep,
                     0.01, 100.0);
      say("scaled '" + o.name + "' to " + number(o.scale));
      frame.merge_key = "render scale " + o.name;
    }
  }
}

void RenderMode::input(Frame& frame) {
  if (std::optional<ObjectMeshes::Loaded> loaded = meshes_.poll()) {
    say(loaded->message, !loaded->ok);
  }
  // A modelling tool owns the left button (set by modelling mode before this).
  const bool tool_owns_left = frame.shared.left_drag_is_tool;
  if (interactive()) {
    for (const InputEvent& e : frame.events) {
      if (e.kind == InputEvent::Kind::kCursor) {
        cursor_ = e.cursor;
        if (drag_ != Drag::kNone) pointerMoved(frame, e.cursor);
      } else if (e.kind == InputEvent::Kind::kMouseButton && e.button == GLFW_MOUSE_BUTTON_LEFT) {
        if (e.action == GLFW_PRESS && !frame.capture.mouse_over_ui && !tool_owns_left) {
          pointerPressed(frame, e.cursor);
        } else if (e.action == GLFW_RELEASE && drag_ != Drag::kNone) {
          pointerReleased(frame);
        }
      }
    }
    keys(frame);
    // Whether the left button is ours on the next frame (the view's input comes first).
    hover_ = false;
    if (!frame.capture.mouse_over_ui && cursor_.x >= 0.0f) {
      hover_ = objectAt(frame, cursor_) >= 0;
      const int selected = findObject(frame.edited.augmentation, panel_.selected);
      if (!hover_ && selected >= 0) {
        if (const std::optional<Handles> h = handlesOf(
                frame, frame.edited.augmentation.objects[static_cast<size_t>(selected)])) {
          hover_ = (h->knob_visible && glm::distance(cursor_, h->knob) <= kHandleRadiusPx) ||
                   (h->corner_visible && glm::distance(cursor_, h->corner) <= kHandleRadiusPx);
        }
      }
    }
  } else {
    drag_ = Drag::kNone;
    hover_ = false;
  }
  // For the window tests: a press waits until a frame has seen the pointer there (a slow frame
  // can hold the pointer's arrival and the press together).
  services_.log.place("render hover", hover_ ? "render: pointer on an object or a handle"
                                             : "render: pointer off the objects");
  if (drag_ != Drag::kNone) {
    frame.gesture_active = true;
    frame.merge_key = "render drag " + drag_name_;
  }
  frame.shared.left_press_claimed = [this](const Frame& f, glm::vec2 at) {
    return claimsPress(f, at);
  };
  frame.shared.left_drag_is_render = !tool_owns_left && (armed_ || drag_ != Drag::kNone || hover_);
  frame.shared.render_shown = services_.visible.render_panel;
}

void RenderMode::panels(Frame& frame) {
  PanelVisibility& visible = services_.visible;
  services_.log.place("render button", "menu: Render button at " +
                                           std::to_string(frame.menu.render_button_x) + "," +
                                           std::to_string(frame.menu.render_button_y));
  if (frame.menu.render) {
    visible.render_panel = true;
    visible.modelling_panel = false;  // the step after modelling takes its place
    if (!frame.shared.estimate) say("estimate the room first: objects are lit by its light");
  }
  if (!visible.render_panel) return;
  PlaceDocked(frame.dock, DockSide::kRight, "Render", /*fill=*/true, 30.0f * ImGui::GetFontSize());
  RenderPanelInput in;
  in.has_estimate = frame.shared.estimate != nullptr;
  in.scene_ready = scene_ && placement_;
  in.scene_error = scene_error_;
  in.light_count = scene_ ? scene_->lightCount() : 0;
  in.armed = armed_;
  in.loading = meshes_.busy();
  in.progress = meshes_.progress();
  in.loading_name = meshes_.loadingName();
  const int selected = findObject(frame.edited.augmentation, panel_.selected);
  if (selected >= 0) {
    const ObjectMeshes::Entry* entry =
        meshes_.find(frame.edited.augmentation.objects[static_cast<size_t>(selected)].source);
    in.selected_triangles = entry ? entry->triangles : 0;
  }
  in.timings = drew_ ? &timings_ : nullptr;
  const RenderPanelResult result =
      DrawRenderPanel("Render", &visible.render_panel, frame.edited.augmentation, panel_, in);
  if (!result.anchor.empty()) services_.log.place("render panel", "render panel: " + result.anchor);
  if (!result.merge_key.empty()) frame.merge_key = result.merge_key;
  if (result.arm) {
    armed_ = result.arm;
    meshes_.request(*armed_);  // a file starts reading now, so it is ready by the click
    say("armed " + sourceLabel(*armed_) + ": click the floor or a box top to drop it");
  }
  if (result.disarm) {
    armed_.reset();
    say("drop cancelled");
  }
  if (!result.deleted.empty()) say("deleted '" + result.deleted + "'");
}

void RenderMode::buildScene(const EstimateResult& estimate) {
  const LoadedProbe* shown = services_.display.shown();
  scene_error_.clear();
  try {
    if (!renderer_) renderer_ = std::make_unique<AugmentRenderer>();
  } catch (const std::exception& e) {
    scene_error_ = std::string("the augmentation renderer failed: ") + e.what();
    say(scene_error_, true);
    return;
  }
  Expected<std::unique_ptr<RenderScene>> scene = RenderScene::build(
      estimate.room.mesh, estimate.radiometry, shown->map.radiance, estimate.room.pose);
  if (!scene) {
    scene_error_ = "render scene: " + scene.error().message;
    say(scene_error_, true);
    return;
  }
  Expected<PlacementScene> placement = PlacementScene::build(estimate.room.mesh);
  if (!placement) {
    scene_error_ = "placement: " + placement.error().message;
    say(scene_error_, true);
    return;
  }
  scene_ = std::move(scene.value());
  placement_ = std::move(placement.value());
  char line[128];
  std::snprintf(line, sizeof line, "scene ready (%d lights, %d room triangles, %.0f ms)",
                scene_->lightCount(), scene_->roomTriangles(), scene_->buildMilliseconds());
  say(line);
}

void RenderMode::update(Frame& frame) {
  const DocumentState& doc = frame.doc;
  if (frame.shared.estimate != built_for_) {
    scene_.reset();
    placement_.reset();
    scene_error_.clear();
    drag_ = Drag::kNone;
    built_for_ = frame.shared.estimate;
  }
  // Built when first needed: the panel is shown or there are objects to draw.
  if (built_for_ && !scene_ && scene_error_.empty() && services_.display.shown() &&
      (services_.visible.render_panel || !doc.augmentation.objects.empty())) {
    buildScene(*built_for_);
  }
  for (const PlacedObject& o : doc.augmentation.objects) meshes_.request(o.source);
  if (panel_.before != announced_before_) {
    services_.log.line(panel_.before ? "render: before (the photograph alone)"
                                     : "render: after (with the objects)");
    announced_before_ = panel_.before;
  }
  const RenderSettings& shading = doc.augmentation.settings;
  if (announced_settings_ != shading) {
    services_.log.line(std::string("render: ") +
                       (shading.mode == ShadingMode::kFast ? "fast" : "accurate") + ", " +
                       (shading.lights < 0 ? std::string("every important light")
                                           : std::to_string(shading.lights) + " important lights") +
                       ", shadows at " + shadowScaleName(shading.shadow_scale));
    announced_settings_ = shading;
  }
  frame.layers = ViewLayers{};
  if (!scene_ || !renderer_ || doc.augmentation.objects.empty()) return;
  std::vector<AugmentObject> objects;
  for (const PlacedObject& o : doc.augmentation.objects) {
    const ObjectMeshes::Entry* entry = meshes_.find(o.source);
    if (!entry || !entry->ready) continue;
    objects.push_back({entry->gpu.get(), glm::mat4(o.worldFromObject())});
  }
  AugmentSettings settings;
  settings.lights = doc.augmentation.settings.lights;
  settings.mode = doc.augmentation.settings.mode;
  settings.shadow_scale = doc.augmentation.settings.shadow_scale;
  settings.before = panel_.before;
  frame.layers = renderer_->renderLayers(*scene_, objects, settings, doc.settings.camera,
                                         frame.framebuffer.x, frame.framebuffer.y);
  timings_ = renderer_->timings();
  drew_ = !frame.layers.empty();
}

void RenderMode::overlay(Frame& frame, ImDrawList* background) {
  if (!interactive()) return;
  const ViewCamera& camera = frame.doc.settings.camera;
  const ProbePose& pose = scene_->pose();
  auto line = [&](const glm::dvec3& a, const glm::dvec3& b, uint32_t colour, float width) {
    const std::optional<ScreenSegment> s =
        projectEdge(camera, frame.window.x, frame.window.y,
                    probeFromWorldPoint(pose.world_from_probe, pose.centre_in_world, a),
                    probeFromWorldPoint(pose.world_from_probe, pose.centre_in_world, b), 0.01);
    if (s) background->AddLine(ImVec2(s->a.x, s->a.y), ImVec2(s->b.x, s->b.y), colour, width);
  };
  for (const PlacedObject& o : frame.doc.augmentation.objects) {
    const ObjectMeshes::Entry* entry = meshes_.find(o.source);
    if (!entry || !entry->ready) continue;
    const bool selected = o.name == panel_.selected;
    const glm::dmat4 world_from_object = o.worldFromObject();
    const ObjectBounds& b = entry->bounds;
    auto at = [&](double x, double y) {
      return glm::dvec3(world_from_object * glm::dvec4(x, y, 0.0, 1.0));
    };
    // The footprint on its support.
    const glm::dvec3 c[4] = {at(b.min.x, b.min.y), at(b.max.x, b.min.y), at(b.max.x, b.max.y),
                             at(b.min.x, b.max.y)};
    const uint32_t colour = selected ? rgba(255, 210, 80, 230) : rgba(200, 200, 200, 120);
    for (int i = 0; i < 4; ++i) line(c[i], c[(i + 1) % 4], colour, selected ? 2.0f : 1.0f);
    if (!selected) continue;
    // The turning ring and its knob, the scaling square.
    const double ring = 0.6 * std::hypot(b.max.x - b.min.x, b.max.y - b.min.y) + 0.02;
    constexpr int kSegments = 48;
    for (int i = 0; i < kSegments; ++i) {
      const double a0 = 2.0 * 3.14159265358979323846 * i / kSegments;
      const double a1 = 2.0 * 3.14159265358979323846 * (i + 1) / kSegments;
      line(at(ring * std::cos(a0), ring * std::sin(a0)),
           at(ring * std::cos(a1), ring * std::sin(a1)), rgba(120, 200, 255, 200), 1.5f);
    }
    if (const std::optional<Handles> h = handlesOf(frame, o)) {
      if (h->knob_visible) {
        background->AddCircleFilled(ImVec2(h->knob.x, h->knob.y), kHandleRadiusPx - 2.0f,
                                    rgba(120, 200, 255, 230));
        services_.log.place("render turn handle", "render: turn handle at " +
                                                      std::to_string(int(h->knob.x)) + "," +
                                                      std::to_string(int(h->knob.y)));
      }
      if (h->corner_visible) {
        const float r = kHandleRadiusPx - 3.0f;
        background->AddRectFilled(ImVec2(h->corner.x - r, h->corner.y - r),
                                  ImVec2(h->corner.x + r, h->corner.y + r),
                                  rgba(255, 210, 80, 230));
        services_.log.place("render scale handle", "render: scale handle at " +
                                                       std::to_string(int(h->corner.x)) + "," +
                                                       std::to_string(int(h->corner.y)));
      }
      services_.log.place("render object", "render: selected object at " +
                                               std::to_string(int(h->centre.x)) + "," +
                                               std::to_string(int(h->centre.y)));
    }
  }
}

void RenderMode::undone(const DocumentState& doc) {
  drag_ = Drag::kNone;
  if (findObject(doc.augmentation, panel_.selected) < 0) panel_.selected.clear();
}

void RenderMode::documentReplaced(const DocumentState& doc) {
  undone(doc);
  armed_.reset();
}

bool RenderMode::busy() const { return meshes_.busy() || drag_ != Drag::kNone; }

std::string RenderMode::statusField() const {
  if (armed_) return "Drop " + sourceLabel(*armed_);
  if (drag_ == Drag::kMove) return "Move " + drag_name_;
  if (drag_ == Drag::kTurn) return "Turn " + drag_name_;
  if (drag_ == Drag::kScale) return "Scale " + drag_name_;
  return {};
}

void RenderMode::stop() { meshes_.stop(); }

void RenderMode::report(EventLog& log) const {
  if (!drew_) return;
  char text[192];
  std::snprintf(text, sizeof text,
                "render: last frame GPU %.2f ms (shadow maps %.2f, objects %.2f, shadows %.2f, "
                "composite %.2f; %d lights)",
                timings_.total_ms, timings_.shadow_maps_ms, timings_.objects_ms,
                timings_.shadows_ms, timings_.composite_ms, timings_.lights);
  log.line(text);
}

}  // namespace relume
