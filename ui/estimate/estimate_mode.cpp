#include "ui/estimate/estimate_mode.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <chrono>

#include "ui/estimate/estimate_overlay.h"
#include "ui/overlay_projection.h"
#include "ui/overlay_shape.h"

namespace relume {

namespace {

// The imported mesh's edges over the photograph (its probe pose as the project sets it).
void drawMeshEdges(ImDrawList* list, const ViewCamera& camera, glm::ivec2 size,
                   const ProjectRoomMesh& room_mesh,
                   const std::vector<std::pair<glm::dvec3, glm::dvec3>>& edges) {
  const glm::dmat3 world_from_probe = room_mesh.worldFromProbe();
  for (const auto& [a, b] : edges) {
    const std::optional<ScreenSegment> s = projectEdge(
        camera, size.x, size.y, probeFromWorldPoint(world_from_probe, room_mesh.probe_centre_m, a),
        probeFromWorldPoint(world_from_probe, room_mesh.probe_centre_m, b), 0.01);
    if (s) list->AddLine(ImVec2(s->a.x, s->a.y), ImVec2(s->b.x, s->b.y), rgba(90, 230, 255, 210));
  }
}

}  // namespace

EstimateMode::EstimateMode(ModeServices services, const std::filesystem::path& folder)
    : services_(services) {
  dialog_.browser.enter(folder);
}

bool EstimateMode::busy() const {
  return estimator_.running() || import_job_.active() || previewer_.busy();
}

void EstimateMode::input(Frame& frame) {
  EventLog& log = services_.log;
  if (std::optional<Estimator::Finished> done = estimator_.poll()) {
    if (done->ok) {
      log.line("estimate: done: " + done->message);
      message_.set("estimated: " + done->message, false);
      panel_.message.clear();
      panel_.selected_light = -1;
      panel_.fold_settings = true;
      announced_stale_ = false;
    } else if (done->cancelled) {
      log.line("estimate: cancelled");
      panel_.message = "cancelled: the last estimate (if any) is kept";
      panel_.message_is_error = false;
      message_.set("estimate cancelled", false);
    } else {
      log.line("estimate failed: " + done->message);
      log.error("estimate failed: " + done->message);
      panel_.message = done->message;
      panel_.message_is_error = true;
      message_.set("estimate failed: " + done->message, true);
    }
  }
  if (std::optional<Expected<RoomMeshRead>> read = import_job_.take()) {
    importFinished(frame, std::move(*read));
  }
  frame.shared.estimate = estimator_.last();  // render mode's scene is built from it
  if (plainKeyToggled(frame.events, frame.capture, GLFW_KEY_O)) {
    EstimateOverlayOptions& o = panel_.overlay;
    o.mode = static_cast<EstimateOverlayMode>((static_cast<int>(o.mode) + 1) %
                                              kEstimateOverlayModeCount);
    const std::string line = std::string("estimate overlay: ") + estimateOverlayModeName(o.mode);
    log.line(line);
    message_.set(line, false);
  }
}

void EstimateMode::importFinished(Frame& frame, Expected<RoomMeshRead> read) {
  PanelVisibility& visible = services_.visible;
  if (!read) {
    dialog_.message = read.error().message;
    dialog_.message_is_error = true;
    message_.set(dialog_.message, true);
    services_.log.error(dialog_.message);
    visible.room_mesh_dialog = true;
    return;
  }
  ProjectRoomMesh room = read->room;
  if (const std::optional<ProjectRoomMesh>& old = frame.edited.model.room_mesh) {
    // Another file for the same room keeps the probe's placement.
    room.probe_centre_m = old->probe_centre_m;
    room.probe_yaw_deg = old->probe_yaw_deg;
    room.probe_pitch_deg = old->probe_pitch_deg;
    room.probe_roll_deg = old->probe_roll_deg;
  }
  frame.edited.model.room_mesh = room;  // one undo step
  previewer_.show(*read);
  const MeshImportReport& report = read->report;
  const std::string line =
      "imported room mesh " + room.path.string() + " (" + std::to_string(report.faces_read) +
      " faces, " + std::to_string(read->material_groups) + " material groups" +
      (report.warnings.empty() ? std::string()
                               : ", " + std::to_string(report.warnings.size()) +
                                     " warnings: " + report.warnings.front()) +
      ")";
  services_.log.line(line);
  message_.set(line, false);
  dialog_.message.clear();
  panel_.message.clear();  // what the panel said before (nothing to estimate) is past
  visible.room_mesh_dialog = false;
  visible.estimate_panel = true;
  visible.open_panel = false;
}

void EstimateMode::panels(Frame& frame) {
  PanelVisibility& visible = services_.visible;
  EventLog& log = services_.log;
  const DocumentState& doc = frame.doc;
  const LoadedProbe* shown = services_.display.shown();
  const std::string blocker = estimateBlocker(doc, shown);
  const std::shared_ptr<const EstimateResult>& last = estimator_.last();
  const bool stale = last && estimateIsStale(*last, doc);
  bool start = false;
  if (frame.menu.estimate) {
    visible.estimate_panel = true;
    visible.open_panel = false;  // the probe is open: the left side is the panel's
    start = !estimator_.running() && (!last || stale);
  }
  bool show_dialog = frame.menu.import_room_mesh;
  panel_result_ = EstimatePanelResult{};
  if (visible.estimate_panel) {
    // Its tables (materials, iterations, lights) want about 36 characters.
    PlaceDocked(frame.dock, DockSide::kLeft, "Estimate", /*fill=*/true,
                36.0f * ImGui::GetFontSize());
    EstimatePanelInput in;
    in.running = estimator_.running();
    in.progress = estimator_.progress();
    in.stage = estimator_.stage();
    in.result = last.get();
    in.stale = stale;
    in.blocker = blocker;
    in.mesh_error = doc.model.room_mesh ? previewer_.preview().error : std::string();
    in.overlay_ms = overlay_ms_;
    in.overlay_polygons = overlay_polygons_;
    panel_result_ =
        DrawEstimatePanel("Estimate", &visible.estimate_panel, frame.edited.model, panel_, in);
    if (!panel_result_.message.empty()) message_.set(panel_result_.message, false);
    if (!panel_result_.anchor.empty()) {
      log.place("estimate panel", "estimate panel: " + panel_result_.anchor);
    }
    if (!panel_result_.merge_key.empty()) frame.merge_key = panel_result_.merge_key;
  }
  show_dialog |= panel_result_.import_mesh;
  if (show_dialog) {
    visible.room_mesh_dialog = true;
    dialog_.focus_path = true;
    dialog_.browser.stale = true;
  }
  if (panel_result_.estimate) start = true;
  if (start) {
    if (!blocker.empty()) {
      panel_.message = blocker;
      panel_.message_is_error = true;
      message_.set(blocker, true);
      log.line("estimate failed: " + blocker);
    } else {
      estimator_.start(projectOf(services_.session, doc), doc, *shown, services_.session.path);
      panel_.message.clear();
      log.line("estimate: started");
    }
  }
  if (panel_result_.cancel) {
    estimator_.cancel();
    log.line("estimate: cancel requested");
  }
  if (visible.room_mesh_dialog && DrawRoomMeshDialog(&visible.room_mesh_dialog, dialog_)) {
    // Read off the UI thread; the result becomes the document's mesh when it arrives.
    std::error_code ec;
    const std::filesystem::path absolute = std::filesystem::absolute(dialog_.path, ec);
    const std::filesystem::path path = ec ? std::filesystem::path(dialog_.path) : absolute;
    const double metres_per_unit = dialog_.metres_per_unit;
    const bool flip_faces = dialog_.flip_faces;
    import_job_.start([path, metres_per_unit, flip_faces](JobControl& control) {
      control.setPhase("reading " + path.filename().string());
      return readRoomMeshFile(path, metres_per_unit, flip_faces);
    });
    dialog_.message = "reading " + path.filename().string() + " ...";
    dialog_.message_is_error = false;
    log.line("importing room mesh " + path.string());
  }
}

void EstimateMode::update(Frame& frame) {
  if (const std::shared_ptr<const EstimateResult>& last = estimator_.last()) {
    const bool stale = estimateIsStale(*last, frame.doc);
    if (!frame.gesture_active && announced_stale_ != stale) {
      services_.log.line(stale ? "estimate: stale" : "estimate: current");
      announced_stale_ = stale;
    }
  }
  previewer_.update(frame.doc.model.room_mesh ? &*frame.doc.model.room_mesh : nullptr);
}

void EstimateMode::overlay(Frame& frame, ImDrawList* background) {
  if (frame.shared.render_shown) return;  // the objects and their shadows are what to see
  const DocumentState& doc = frame.doc;
  // The estimate's patches under the wireframe, then the imported mesh's edges.
  if (const EstimateResult* estimate = estimator_.last().get()) {
    const auto start = std::chrono::steady_clock::now();
    EstimateOverlayInput in;
    in.camera = doc.settings.camera;
    in.width = frame.window.x;
    in.height = frame.window.y;
    in.tone = doc.settings.tone;
    in.pose = estimate->room.pose;
    in.patches = &estimate->radiometry.observed.patches;
    in.observation = &estimate->radiometry.observed.observation;
    in.reflectance = &estimate->radiometry.reflectance;
    in.lights = &estimate->radiometry.lights;
    in.options = panel_.overlay;
    in.options.highlighted_light =
        panel_result_.hovered_light >= 0 ? panel_result_.hovered_light : panel_.selected_light;
    overlay_polygons_ = DrawEstimateOverlay(background, buildEstimateOverlay(in));
    overlay_timer_.add(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    overlay_ms_ = overlay_timer_.recentMs();
  }
  if (doc.model.room_mesh && frame.shared.wireframe) {
    drawMeshEdges(background, doc.settings.camera, frame.window, *doc.model.room_mesh,
                  previewer_.preview().edges);
  }
}

void EstimateMode::finish(double frame_ms) {
  if (estimator_.last() && !estimator_.running()) {
    (overlay_polygons_ > 0 ? frames_with_overlay_ : frames_without_overlay_).add(frame_ms);
  }
}

void EstimateMode::documentReplaced(const DocumentState& /*doc*/) {
  estimator_.reset();  // another project: the last estimate is not its
  announced_stale_.reset();
}

void EstimateMode::stop() {
  estimator_.stop();
  import_job_.stop();
  previewer_.stop();
}

void EstimateMode::report(EventLog& log) const {
  if (!estimator_.last()) return;
  log.line("estimate overlay time: " + overlay_timer_.summary() + ", " +
           std::to_string(overlay_polygons_) + " polygons in the last frame");
  log.line("frame time with the estimate overlay: " + frames_with_overlay_.summary() +
           "; without: " + frames_without_overlay_.summary());
}

}  // namespace relume
