#include "ui/viewer.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/mesh_import.h"
#include "render/frame.h"
#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "render/render_target.h"
#include "ui/estimate_overlay.h"
#include "ui/estimate_panel.h"
#include "ui/estimate_state.h"
#include "ui/file_browser.h"
#include "ui/loupe.h"
#include "ui/main_menu.h"
#include "ui/modelling_document.h"
#include "ui/modelling_panel.h"
#include "ui/modelling_tools.h"
#include "ui/open_panel.h"
#include "ui/overlay_draw.h"
#include "ui/overlay_projection.h"
#include "ui/probe_display.h"
#include "ui/project_panel.h"
#include "ui/project_session.h"
#include "ui/prompts.h"
#include "ui/room_mesh_dialog.h"
#include "ui/save_view_panel.h"
#include "ui/screenshot.h"
#include "ui/status_bar.h"
#include "ui/undo_stack.h"
#include "ui/view_input.h"
#include "ui/view_panel.h"
#include "ui/viewer_settings.h"
#include "ui/window_input.h"

namespace relume {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The open panel's options for the file at `path`.
ProbeSource sourceAt(ProbeSource options, const std::string& path) {
  options.path = path;
  return options;
}

// Dear ImGui's context and back-ends for one window; shut down in reverse order.
class ImGuiSession {
 public:
  explicit ImGuiSession(GLFWwindow* window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // no imgui.ini in the user's folder; layouts start the same
    ImGui::StyleColorsDark();
    ImGui::GetStyle().WindowRounding = 4.0f;
    ImGui::GetStyle().Colors[ImGuiCol_WindowBg].w = 0.86f;
    // Input reaches ImGui through forwardToImGui (window_input.h), frame by frame.
    glfw_ok_ = ImGui_ImplGlfw_InitForOpenGL(window, /*install_callbacks=*/false);
    gl_ok_ = glfw_ok_ && ImGui_ImplOpenGL3_Init("#version 450");
  }
  ~ImGuiSession() {
    if (gl_ok_) ImGui_ImplOpenGL3_Shutdown();
    if (glfw_ok_) ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  ImGuiSession(const ImGuiSession&) = delete;
  ImGuiSession& operator=(const ImGuiSession&) = delete;
  bool ok() const { return gl_ok_; }

 private:
  bool glfw_ok_ = false, gl_ok_ = false;
};

// Frame times (CPU time from the end of the wait for input to the end of the swap).
class FrameTimer {
 public:
  void add(double ms) {
    all_.push_back(ms);
    recent_.push_back(ms);
    if (recent_.size() > 30) recent_.pop_front();
  }
  double recentMs() const {
    if (recent_.empty()) return 0.0;
    double sum = 0.0;
    for (double ms : recent_) sum += ms;
    return sum / static_cast<double>(recent_.size());
  }
  std::string summary() const {
    if (all_.empty()) return "no frames";
    std::vector<double> sorted = all_;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0.0;
    for (double ms : sorted) sum += ms;
    const double mean = sum / static_cast<double>(sorted.size());
    const double median = sorted[sorted.size() / 2];
    const double p95 = sorted[std::min(sorted.size() - 1, sorted.size() * 95 / 100)];
    char buf[160];
    std::snprintf(buf, sizeof buf, "%zu frames, mean %.2f ms, median %.2f ms, p95 %.2f ms",
                  sorted.size(), mean, median, p95);
    return buf;
  }

 private:
  std::vector<double> all_;
  std::deque<double> recent_;
};

// A line on stdout that tests and scripts wait for; flushed at once.
void announce(const std::string& line) { std::cout << "relume: " << line << std::endl; }

// The panels' state, each kept apart (no god class); the loop below wires them.
struct Panels {
  PanelVisibility visible;
  OpenPanelState open;
  SaveViewState save;
  ProjectDialogState project;
  EstimatePanelState estimate;
  RoomMeshDialogState room_mesh;
};

// The Estimate step's state outside the undoable document: the job and its last result, the
// imported mesh's edges while it is aligned, what was last announced, and the overlay's cost.
struct Estimating {
  Estimator estimator;
  ImportedMeshPreview mesh_preview;
  std::optional<bool> announced_stale;  // for "estimate: stale" / "estimate: current"
  FrameTimer overlay_timer;             // CPU time to build and record the overlay
  FrameTimer frames_with_overlay;       // whole frames once there is a result, with patches drawn
  FrameTimer frames_without_overlay;    // and without (mode off)
  double overlay_ms = 0.0;
  int overlay_polygons = 0;
  std::string announced_anchor;       // the panel's controls' places, for tests
  std::string announced_menu_anchor;  // the toolbar's Estimate button's
};

// O (no modifier, outside text fields) steps the estimate overlay's mode.
bool overlayKey(const std::vector<InputEvent>& events, const InputCapture& capture) {
  if (capture.text_input || capture.keyboard_to_ui) return false;
  bool pressed = false;
  for (const InputEvent& e : events) {
    if (e.kind == InputEvent::Kind::kKey && e.action == GLFW_PRESS && e.key == GLFW_KEY_O &&
        (e.mods & (GLFW_MOD_CONTROL | GLFW_MOD_ALT | GLFW_MOD_SUPER)) == 0) {
      pressed = !pressed;
    }
  }
  return pressed;
}

// The imported mesh's edges over the photograph (its probe pose as the project sets it).
void drawMeshEdges(ImDrawList* list, const ViewCamera& camera, int width, int height,
                   const ProjectRoomMesh& room_mesh,
                   const std::vector<std::pair<glm::dvec3, glm::dvec3>>& edges) {
  const glm::dmat3 world_from_probe = room_mesh.worldFromProbe();
  for (const auto& [a, b] : edges) {
    const std::optional<ScreenSegment> s = projectEdge(
        camera, width, height, probeFromWorldPoint(world_from_probe, room_mesh.probe_centre_m, a),
        probeFromWorldPoint(world_from_probe, room_mesh.probe_centre_m, b), 0.01);
    if (s) list->AddLine(ImVec2(s->a.x, s->a.y), ImVec2(s->b.x, s->b.y), rgba(90, 230, 255, 210));
  }
}

// The modelling tools' state outside the undoable document.
struct Modelling {
  ToolOptions options;
  ToolState state;
  Selection selection;
  ModelSolver solver;
  std::string announced_solve;  // the last solve result announced on stdout
  LoupeSettings loupe;          // the magnifier (G toggles it)
};

// G (no modifier, outside text fields) toggles the loupe.
bool loupeKey(const std::vector<InputEvent>& events, const InputCapture& capture) {
  if (capture.text_input || capture.keyboard_to_ui) return false;
  bool toggled = false;
  for (const InputEvent& e : events) {
    if (e.kind == InputEvent::Kind::kKey && e.action == GLFW_PRESS && e.key == GLFW_KEY_G &&
        (e.mods & (GLFW_MOD_CONTROL | GLFW_MOD_ALT | GLFW_MOD_SUPER)) == 0) {
      toggled = !toggled;
    }
  }
  return toggled;
}

// Ctrl+S / Ctrl+Shift+S pressed this frame (outside text fields' own shortcuts).
struct SaveKeys {
  bool save = false, save_as = false;
};
SaveKeys saveKeys(const std::vector<InputEvent>& events) {
  SaveKeys keys;
  for (const InputEvent& e : events) {
    if (e.kind != InputEvent::Kind::kKey || e.action != GLFW_PRESS || e.key != GLFW_KEY_S) continue;
    if ((e.mods & GLFW_MOD_CONTROL) == 0) continue;
    if ((e.mods & GLFW_MOD_SHIFT) != 0) {
      keys.save_as = true;
    } else {
      keys.save = true;
    }
  }
  return keys;
}

std::string oneLineSolve(const ModelSolver& solver) {
  const RoomSolution* s = solver.solution();
  if (!s) return "solve failed: " + solver.error();
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "solved: %zu primitives, tilt %.2f deg, probe %.3f m, room %.2f x %.2f x %.2f m, "
                "RMS lines %.3f deg, picks %.3f deg, %zu warnings (%.2f ms)",
                s->primitives.size(), s->calibration.tilt_deg, s->probe_height.metres,
                s->room.width.metres, s->room.length.metres, s->room.height.metres,
                s->rms_line_residual_deg, s->rms_pick_residual_deg, s->warnings.size(),
                solver.lastMs());
  return buf;
}

// The message in the status bar.
struct StatusMessage {
  std::string text;
  bool error = false;
  void set(std::string t, bool is_error) {
    text = std::move(t);
    error = is_error;
  }
};

}  // namespace

Expected<int> runViewer(const ViewerOptions& options) {
  RELUME_REQUIRE(options.width > 0 && options.height > 0, "bad window size");
  WindowOptions window_options;
  window_options.title = "Relume";
  window_options.width = options.width;
  window_options.height = options.height;
  Expected<std::unique_ptr<Window>> created = Window::create(window_options);
  if (!created) return created.error();
  Window& window = *created.value();
  window.makeCurrent();

  WindowInput input(window.glfw());
  ImGuiPointer pointer;
  ImGuiSession imgui(window.glfw());
  if (!imgui.ok()) return Error{"Dear ImGui's GLFW/OpenGL3 back-end failed to initialise"};

  std::unique_ptr<PanoramaRenderer> renderer;
  try {
    renderer = std::make_unique<PanoramaRenderer>();
  } catch (const std::exception& e) {
    return Error{std::string("panorama renderer: ") + e.what()};
  }
  int gl_error_count = 0;
  auto checkGl = [&gl_error_count](const char* where) {
    const std::string errors = takeGlErrors(where);
    if (errors.empty()) return;
    ++gl_error_count;
    if (gl_error_count <= 20) std::cerr << "relume: GL error: " << errors << std::endl;
  };
  checkGl("start-up");
  announce("window " + std::to_string(options.width) + "x" + std::to_string(options.height) +
           " on " + window.description());

  // The document: the view settings and the model, one snapshot per undo step.
  DocumentState doc;
  UndoStack<DocumentState> undo(doc);
  ProjectSession session;
  Modelling modelling;
  Panels panels;
  panels.open.browser.enter(std::filesystem::current_path());
  panels.room_mesh.enter(std::filesystem::current_path());
  Estimating estimating;
  StatusMessage status;
  ProbeDisplay display;
  ViewDrag drag;
  FrameTimer timer;
  LoupeState loupe;  // owns a texture: lives inside the GL context's lifetime
  std::string shown_title;
  const std::filesystem::path autosave_folder = std::filesystem::current_path();

  auto writeAutosaveNow = [&](const char* why) {
    const Status written = writeAutosave(session, doc, autosave_folder);
    const std::string file = autosaveFileFor(session, autosave_folder).string();
    if (written) {
      announce(std::string("autosaved ") + file + why);
      status.set("autosaved unsaved work to " +
                     autosaveFileFor(session, autosave_folder).filename().string(),
                 false);
    } else {
      status.set(written.message(), true);
      std::cerr << "relume: " << written.message() << std::endl;
    }
  };
  // Opens a project: its probe (with the project's mapping), view and model; a new document.
  auto openProjectAt = [&](const std::string& path) -> bool {
    Expected<OpenedProject> opened = openProjectFile(path, doc.settings);
    if (!opened) {
      panels.project.message = opened.error().message;
      panels.project.message_is_error = true;
      status.set(opened.error().message, true);
      std::cerr << "relume: " << opened.error().message << std::endl;
      return false;
    }
    if (autosaveDue(session, doc, /*force=*/true)) writeAutosaveNow(" before opening a project");
    session = opened->session;
    doc = opened->doc;
    undo = UndoStack<DocumentState>(doc);
    estimating.estimator.reset();  // another project: the last estimate is not its
    estimating.announced_stale.reset();
    modelling.selection = {};
    modelling.state = ToolState{};
    panels.open.path = doc.settings.probe.path.string();
    panels.open.mapping = doc.settings.probe;
    if (!doc.settings.probe.path.empty()) {
      display.requestLoad(doc.settings.probe, ProbeDisplay::Intent::kInitial);
    }
    std::string line = "opened project " + path + " (" + std::to_string(doc.model.lines.size()) +
                       " lines, " + std::to_string(doc.model.primitives.size()) + " primitives)";
    announce(line);
    for (const std::string& note : opened->notes) {
      announce("project: " + note);
      line += "; " + note;
    }
    panels.project.message = line;
    panels.project.message_is_error = false;
    status.set(line, false);
    return true;
  };
  auto saveProjectAt = [&](const std::string& path) -> bool {
    const Status saved = saveProjectTo(session, doc, path);
    panels.project.message = saved ? "saved " + path : saved.message();
    panels.project.message_is_error = !saved;
    status.set(panels.project.message, !saved);
    if (saved) {
      announce("saved project " + path + " (" + std::to_string(doc.model.lines.size()) +
               " lines, " + std::to_string(doc.model.primitives.size()) + " primitives)");
    } else {
      std::cerr << "relume: " << saved.message() << std::endl;
    }
    return saved.ok();
  };
  auto showProjectDialog = [&](ProjectDialogState::Mode mode) {
    panels.project.mode = mode;
    panels.visible.project_dialog = true;
    panels.project.focus_path = true;
    panels.project.message.clear();
    if (!session.path.empty()) panels.project.path = session.path.string();
  };

  bool opened_project = false;
  if (!options.project_path.empty()) opened_project = openProjectAt(options.project_path);
  if (!opened_project && !options.probe_path.empty()) {
    panels.open.path = options.probe_path;
    panels.open.browser.enter(std::filesystem::path(options.probe_path).parent_path());
    display.requestLoad(sourceAt(panels.open.mapping, options.probe_path),
                        ProbeDisplay::Intent::kInitial);
  }

  Clock::time_point last_scroll = Clock::now() - std::chrono::seconds(10);
  Clock::time_point last_key_edit = last_scroll;
  int frames_since_input = 0;
  int frame_count = 0;
  Clock::time_point previous_frame = Clock::now();
  bool quit = false;
  bool quit_prompt = false;  // asking before quitting with unsaved work
  int exit_code = 0;
  // Opening another image inside a saved project replaces its probe: asked first.
  bool replace_prompt = false;
  ProbeSource pending_probe;
  auto openProbe = [&](const ProbeSource& source) {
    std::error_code ec;
    const bool replaces = !session.path.empty() && !session.base.probe.path.empty() &&
                          std::filesystem::absolute(source.path, ec) != session.base.probe.path;
    if (replaces) {
      pending_probe = source;
      replace_prompt = true;
      announce("asking before replacing the project's probe");
      return;
    }
    display.requestLoad(source, ProbeDisplay::Intent::kOpen);
  };
  auto askBeforeQuitting = [&] {
    quit_prompt = true;
    announce("unsaved changes: asking before quitting");
  };
  while (true) {
    // Wait for input when nothing moves, so an idle viewer costs no CPU; keep drawing a few
    // frames after input so ImGui's hover and layout settle.
    if (options.continuous || display.busy() || estimating.estimator.running() || drag.active ||
        frames_since_input < 3) {
      glfwPollEvents();
    } else {
      glfwWaitEventsTimeout(0.5);
    }
    const Clock::time_point frame_start = Clock::now();
    session.seconds_since_autosave +=
        std::chrono::duration<double>(frame_start - previous_frame).count();
    previous_frame = frame_start;
    const std::vector<InputEvent> events = input.takeFrameEvents();
    frames_since_input = (!events.empty() || input.pending()) ? 0 : frames_since_input + 1;
    // Closing the window with unsaved work asks first (as Ctrl+Q does).
    if (window.shouldClose() && !quit && hasUnsavedChanges(session, doc)) {
      glfwSetWindowShouldClose(window.glfw(), GLFW_FALSE);
      if (!quit_prompt) askBeforeQuitting();
    }
    const bool last_frame = quit || window.shouldClose() ||
                            (options.max_frames > 0 && frame_count + 1 >= options.max_frames);

    forwardToImGui(window.glfw(), events, pointer);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    applyImGuiPointer(pointer, events);
    ImGui::NewFrame();
    const glm::ivec2 fb = window.framebufferSize();
    const glm::ivec2 win = window.windowSize();

    // Background work that finished: keep the probe, make opening it one undo step.
    if (std::optional<ProbeDisplay::Finished> done = display.poll()) {
      if (done->probe) {
        const std::string name = done->source.path.filename().string();
        if (done->intent != ProbeDisplay::Intent::kRestore) {
          doc.settings.probe = done->source;
          // The project keeps the mapping as resolved, so reopening it detects nothing again.
          // A new probe starts at its automatic exposure; a project's keeps the saved one.
          if (session.path.empty() || done->intent == ProbeDisplay::Intent::kOpen) {
            session.base.probe = projectProbeOf(done->source, done->probe.get());
            doc.settings.tone.exposure_stops = done->probe->auto_exposure.exposure_stops;
          }
          if (done->intent == ProbeDisplay::Intent::kInitial) {
            undo = UndoStack<DocumentState>(doc);
          } else {
            undo.push(doc);
            undo.endMerge();
          }
          announce("loaded " + done->source.path.string());
        }
        char line[256];
        std::snprintf(line, sizeof line, "loaded %s in %.2f s", name.c_str(), done->probe->seconds);
        panels.open.message = line;
        for (const std::string& note : done->probe->notes) panels.open.message += "; " + note;
        panels.open.message_is_error = false;
        if (done->intent == ProbeDisplay::Intent::kInitial && !session.path.empty() &&
            !status.text.empty()) {
          // A project's own probe: keep what opening the project said (a restored autosave).
          status.set(status.text + "; " + line, status.error);
        } else {
          status.set(line, false);
        }
      } else {
        panels.open.message = done->error;
        panels.open.message_is_error = true;
        status.set(done->error, true);
        std::cerr << "relume: " << done->error << std::endl;
      }
    }
    if (std::optional<Estimator::Finished> done = estimating.estimator.poll()) {
      EstimatePanelState& panel = panels.estimate;
      if (done->ok) {
        announce("estimate: done: " + done->message);
        status.set("estimated: " + done->message, false);
        panel.message.clear();
        panel.selected_light = -1;
        panel.fold_settings = true;
        estimating.announced_stale = false;
      } else if (done->cancelled) {
        announce("estimate: cancelled");
        panel.message = "cancelled: the last estimate (if any) is kept";
        panel.message_is_error = false;
        status.set("estimate cancelled", false);
      } else {
        announce("estimate failed: " + done->message);
        std::cerr << "relume: estimate failed: " << done->message << std::endl;
        panel.message = done->message;
        panel.message_is_error = true;
        status.set("estimate failed: " + done->message, true);
      }
    }
    for (const std::string& dropped : input.takeDrops()) {
      panels.open.path = dropped;
      panels.visible.open_panel = true;
      openProbe(sourceAt(panels.open.mapping, dropped));
    }

    // The view's own input (outside ImGui's windows), then the panels, all on a copy of the
    // settings; a difference becomes an undo step.
    DocumentState edited_doc = doc;
    ViewerSettings& edited = edited_doc.settings;
    const ImGuiIO& io = ImGui::GetIO();
    InputCapture capture;
    capture.mouse_over_ui = io.WantCaptureMouse;
    capture.keyboard_to_ui = io.WantCaptureKeyboard;
    capture.text_input = io.WantTextInput;
    // The view turns with the left button in Navigate, the right or middle one in every tool.
    const ViewCommands commands = handleViewInput(viewEvents(events, modelling.options.tool),
                                                  capture, win.x, win.y, drag, edited.camera);
    if (commands.scrolled) last_scroll = Clock::now();
    if (commands.key_edit) last_key_edit = Clock::now();
    const ToolFrame tool_frame =
        handleToolInput(events, capture, win.x, win.y, edited.camera, modelling.solver.solution(),
                        modelling.options, modelling.state, modelling.selection, edited_doc.model);
    if (loupeKey(events, capture)) toggleLoupe(modelling.loupe);
    if (overlayKey(events, capture)) {
      EstimateOverlayOptions& o = panels.estimate.overlay;
      o.mode = static_cast<EstimateOverlayMode>((static_cast<int>(o.mode) + 1) %
                                                kEstimateOverlayModeCount);
      announce(std::string("estimate overlay: ") + estimateOverlayModeName(o.mode));
      status.set(std::string("estimate overlay: ") + estimateOverlayModeName(o.mode), false);
    }
    if (!tool_frame.message.empty()) {
      status.set(tool_frame.message, tool_frame.message_is_error);
      announce(std::string(tool_frame.message_is_error ? "tool error: " : "tool: ") +
               tool_frame.message);
    }

    const MenuActions menu = DrawMainMenu(panels.visible, undo.canUndo(), undo.canRedo(),
                                          static_cast<int>(modelling.options.tool));
    if (menu.tool >= 0) modelling.options.tool = static_cast<Tool>(menu.tool);
    {
      const std::string anchor = "menu: Estimate button at " +
                                 std::to_string(menu.estimate_button_x) + "," +
                                 std::to_string(menu.estimate_button_y);
      if (anchor != estimating.announced_menu_anchor) {
        estimating.announced_menu_anchor = anchor;
        announce(anchor);
      }
    }
    if (menu.reset_view) edited.camera = ViewCamera{};
    if (menu.open || commands.focus_open) {
      panels.visible.open_panel = true;
      panels.open.focus_path = true;
    }
    // Ctrl+S saves the project once there is one (a file, or modelling work); before that it
    // keeps its viewer meaning, "Save view as".
    const SaveKeys save_keys = saveKeys(events);
    const bool project_in_use = !session.path.empty() || hasUnsavedChanges(session, doc);
    const bool key_save_project = save_keys.save && project_in_use && !capture.text_input;
    if (menu.save_view || (commands.save_view && !key_save_project && !save_keys.save_as)) {
      panels.visible.save_view = true;
      panels.save.focus_path = true;
    }
    if (menu.new_project) {
      if (autosaveDue(session, doc, /*force=*/true)) writeAutosaveNow(" before a new project");
      session = newProjectSession(doc.settings.probe, display.shown());
      doc.model = ModelState{};
      edited_doc = doc;
      undo = UndoStack<DocumentState>(doc);
      estimating.estimator.reset();
      estimating.announced_stale.reset();
      modelling.selection = {};
      modelling.state = ToolState{};
      status.set("new project for " + doc.settings.probe.path.filename().string(), false);
      announce("new project");
    }
    if (menu.open_project) showProjectDialog(ProjectDialogState::Mode::kOpen);
    if (menu.save_project_as || (save_keys.save_as && !capture.text_input)) {
      showProjectDialog(ProjectDialogState::Mode::kSaveAs);
    } else if (menu.save_project || key_save_project) {
      if (session.path.empty()) {
        showProjectDialog(ProjectDialogState::Mode::kSaveAs);
      } else {
        saveProjectAt(session.path.string());
      }
    }
    bool enter_pressed = false, escape_pressed = false;
    for (const InputEvent& e : events) {
      if (e.kind != InputEvent::Kind::kKey || e.action != GLFW_PRESS) continue;
      enter_pressed |= e.key == GLFW_KEY_ENTER || e.key == GLFW_KEY_KP_ENTER;
      escape_pressed |= e.key == GLFW_KEY_ESCAPE;
    }
    switch (DrawReplaceProbePrompt(
        &replace_prompt, projectName(session), session.base.probe.path.filename().string(),
        pending_probe.path.filename().string(), enter_pressed, escape_pressed)) {
      case ReplaceProbeChoice::kReplace:
        announce("replacing the project's probe with " + pending_probe.path.string());
        display.requestLoad(pending_probe, ProbeDisplay::Intent::kOpen);
        break;
      case ReplaceProbeChoice::kCancel:
        announce("kept the project's probe");
        status.set("kept the project's probe " + session.base.probe.path.filename().string(),
                   false);
        break;
      case ReplaceProbeChoice::kNone:
        break;
    }
    switch (DrawQuitPrompt(&quit_prompt, projectName(session), enter_pressed, escape_pressed)) {
      case QuitChoice::kSave:
        if (session.path.empty()) {
          showProjectDialog(ProjectDialogState::Mode::kSaveAs);
          status.set("save the project, then quit", false);
        } else if (saveProjectAt(session.path.string())) {
          quit = true;
        }
        break;
      case QuitChoice::kQuitWithoutSaving:
        quit = true;
        break;
      case QuitChoice::kCancel:
        announce("quit cancelled");
        break;
      case QuitChoice::kNone:
        break;
    }
    ViewPanelResult view_result;
    if (panels.visible.view_panel) {
      view_result = DrawViewPanel("View", &panels.visible.view_panel, edited, display.sharpenBusy(),
                                  display.shown() ? &display.shown()->auto_exposure : nullptr);
    }
    ModellingPanelResult modelling_result;
    if (panels.visible.modelling_panel) {
      modelling_result =
          DrawModellingPanel("Modelling", &panels.visible.modelling_panel, edited_doc.model,
                             modelling.options, modelling.selection, modelling.solver.solution(),
                             modelling.solver.error(), modelling.solver.lastMs(), &modelling.loupe);
      if (!modelling_result.message.empty()) status.set(modelling_result.message, false);
    }
    // The Estimate step: its panel edits the model's radiometry settings and imported mesh.
    const std::string estimate_blocker = estimateBlocker(doc, display.shown());
    const std::shared_ptr<const EstimateResult>& last_estimate = estimating.estimator.last();
    const bool estimate_stale = last_estimate && estimateIsStale(*last_estimate, doc);
    bool start_estimate = false;
    if (menu.estimate) {
      panels.visible.estimate_panel = true;
      panels.visible.open_panel = false;  // the probe is open: the left side is the panel's
      start_estimate = !estimating.estimator.running() && (!last_estimate || estimate_stale);
    }
    if (menu.import_room_mesh) {
      panels.visible.room_mesh_dialog = true;
      panels.room_mesh.focus_path = true;
      panels.room_mesh.stale = true;
    }
    EstimatePanelResult estimate_result;
    if (panels.visible.estimate_panel) {
      EstimatePanelInput in;
      in.running = estimating.estimator.running();
      in.progress = estimating.estimator.progress();
      in.stage = estimating.estimator.stage();
      in.result = last_estimate.get();
      in.stale = estimate_stale;
      in.blocker = estimate_blocker;
      in.mesh_error = doc.model.room_mesh ? estimating.mesh_preview.error : std::string();
      in.overlay_ms = estimating.overlay_ms;
      in.overlay_polygons = estimating.overlay_polygons;
      estimate_result = DrawEstimatePanel("Estimate", &panels.visible.estimate_panel,
                                          edited_doc.model, panels.estimate, in);
      if (!estimate_result.message.empty()) status.set(estimate_result.message, false);
      if (!estimate_result.anchor.empty() &&
          estimate_result.anchor != estimating.announced_anchor) {
        estimating.announced_anchor = estimate_result.anchor;
        announce("estimate panel: " + estimate_result.anchor);
      }
    }
    if (estimate_result.import_mesh) {
      panels.visible.room_mesh_dialog = true;
      panels.room_mesh.focus_path = true;
      panels.room_mesh.stale = true;
    }
    if (estimate_result.estimate) start_estimate = true;
    if (start_estimate) {
      if (!estimate_blocker.empty()) {
        panels.estimate.message = estimate_blocker;
        panels.estimate.message_is_error = true;
        status.set(estimate_blocker, true);
        announce("estimate failed: " + estimate_blocker);
      } else {
        estimating.estimator.start(projectOf(session, doc), doc, *display.shown(), session.path);
        panels.estimate.message.clear();
        announce("estimate: started");
      }
    }
    if (estimate_result.cancel) {
      estimating.estimator.cancel();
      announce("estimate: cancel requested");
    }
    if (panels.visible.room_mesh_dialog &&
        DrawRoomMeshDialog(&panels.visible.room_mesh_dialog, panels.room_mesh)) {
      RoomMeshDialogState& dialog = panels.room_mesh;
      std::error_code ec;
      const std::filesystem::path absolute = std::filesystem::absolute(dialog.path, ec);
      const std::filesystem::path path = ec ? std::filesystem::path(dialog.path) : absolute;
      MeshImportOptions import_options;
      import_options.metres_per_unit = dialog.metres_per_unit;
      import_options.flip_faces = dialog.flip_faces;
      MeshImportReport report;
      Expected<RoomMesh> mesh = importRoomMesh(path, import_options, &report);
      if (!mesh) {
        dialog.message = mesh.error().message;
        dialog.message_is_error = true;
        status.set(dialog.message, true);
        std::cerr << "relume: " << dialog.message << std::endl;
      } else {
        ProjectRoomMesh room = roomMeshFor(path, *mesh, dialog.metres_per_unit, dialog.flip_faces);
        if (edited_doc.model.room_mesh) {
          // Another file for the same room keeps the probe's placement.
          room.probe_centre_m = edited_doc.model.room_mesh->probe_centre_m;
          room.probe_yaw_deg = edited_doc.model.room_mesh->probe_yaw_deg;
          room.probe_pitch_deg = edited_doc.model.room_mesh->probe_pitch_deg;
          room.probe_roll_deg = edited_doc.model.room_mesh->probe_roll_deg;
        }
        edited_doc.model.room_mesh = room;
        const std::string line =
            "imported room mesh " + room.path.string() + " (" + std::to_string(report.faces_read) +
            " faces, " + std::to_string(mesh->materials.size()) + " material groups" +
            (report.warnings.empty() ? std::string()
                                     : ", " + std::to_string(report.warnings.size()) +
                                           " warnings: " + report.warnings.front()) +
            ")";
        announce(line);
        status.set(line, false);
        dialog.message.clear();
        panels.visible.room_mesh_dialog = false;
        panels.visible.estimate_panel = true;
        panels.visible.open_panel = false;
      }
    }
    if (panels.visible.project_dialog &&
        DrawProjectDialog(&panels.visible.project_dialog, panels.project)) {
      const std::string path = panels.project.path;
      const bool done = panels.project.mode == ProjectDialogState::Mode::kOpen
                            ? openProjectAt(path)
                            : saveProjectAt(path);
      if (done) panels.visible.project_dialog = false;
      edited_doc = doc;  // an opened project replaced the document
    }
    if (panels.visible.open_panel) {
      const OpenPanelResult open = DrawOpenPanel("Open probe", &panels.visible.open_panel,
                                                 panels.open, display.loadProgress());
      if (open.cancel) display.cancelLoad();
      if (open.open && !panels.open.path.empty()) {
        panels.open.message.clear();
        openProbe(sourceAt(panels.open.mapping, panels.open.path));
      }
    }
    if (panels.visible.save_view &&
        DrawSaveViewPanel("Save as", &panels.visible.save_view, panels.save)) {
      const Status saved =
          saveRequested(panels.save, display.shown() ? &display.shown()->map : nullptr, *renderer,
                        edited.camera, edited.tone, fb.x, fb.y);
      panels.save.message = saved.ok() ? "saved " + panels.save.path : saved.message();
      panels.save.message_is_error = !saved.ok();
      status.set(panels.save.message, !saved.ok());
    }

    // One gesture (a drag, a held slider, a burst of scroll or key steps) is one undo step.
    // Every action (a tool's click or drag, a panel edit, a view change) is one undo step.
    std::string merge_key = view_result.merge_key;
    if (!modelling_result.merge_key.empty()) merge_key = modelling_result.merge_key;
    if (!estimate_result.merge_key.empty()) merge_key = estimate_result.merge_key;
    if (!tool_frame.merge_key.empty()) merge_key = tool_frame.merge_key;
    if (drag.active || commands.drag_ended) merge_key = "view-drag";
    if (commands.scrolled) merge_key = "zoom";
    if (commands.key_edit) merge_key = "keys";
    if (!(edited_doc == doc)) {
      undo.push(edited_doc, merge_key);
      doc = edited_doc;
    }
    const bool gesture_open = drag.active || tool_frame.gesture_active ||
                              ImGui::IsAnyItemActive() || secondsSince(last_scroll) < 0.5 ||
                              secondsSince(last_key_edit) < 0.5;
    if (!gesture_open) undo.endMerge();
    if (commands.undo || menu.undo || commands.redo || menu.redo) {
      const bool undoing = commands.undo || menu.undo;
      doc = undoing ? undo.undo() : undo.redo();
      announce(std::string(undoing ? "undo" : "redo") + " (" + std::to_string(undo.undoCount()) +
               " steps to undo, " + std::to_string(undo.redoCount()) + " to redo)");
      drag.active = false;
      modelling.state.drag = ToolState::Drag::kNone;
      modelling.state.drawing_line = false;
      modelling.selection = validSelection(modelling.selection, doc.model);
      // The open panel shows the mapping of the probe that undo went back to.
      if (!doc.settings.probe.path.empty()) {
        panels.open.path = doc.settings.probe.path.string();
        panels.open.mapping = doc.settings.probe;
      }
    }

    // Re-solve when the model changed (well under a frame for a small room).
    modelling.solver.update(doc.model);
    if (!gesture_open) {
      const std::string solve_line = oneLineSolve(modelling.solver);
      if (solve_line != modelling.announced_solve && !doc.model.lines.empty()) {
        announce(solve_line);
        modelling.announced_solve = solve_line;
      }
    }
    if (autosaveDue(session, doc)) writeAutosaveNow("");
    if (estimating.estimator.last()) {
      const bool stale = estimateIsStale(*estimating.estimator.last(), doc);
      if (!gesture_open && estimating.announced_stale != stale) {
        announce(stale ? "estimate: stale" : "estimate: current");
        estimating.announced_stale = stale;
      }
    }
    if (doc.model.room_mesh) {
      updateImportedMeshPreview(estimating.mesh_preview, *doc.model.room_mesh);
    }

    const std::string upload_error = display.sync(doc.settings, *renderer);
    if (!upload_error.empty()) status.set(upload_error, true);
    const std::string probe_name =
        display.shown() ? display.shown()->source.path.filename().string() : std::string();
    const std::string title = windowTitle(session, doc, probe_name);
    if (title != shown_title) {
      shown_title = title;
      glfwSetWindowTitle(window.glfw(), title.c_str());
    }

    // The overlays go into the background list: over the photograph, under the panels.
    OverlayInput overlay;
    overlay.camera = doc.settings.camera;
    overlay.width = win.x;
    overlay.height = win.y;
    overlay.model = &doc.model;
    overlay.solution = modelling.solver.solution();
    overlay.selection = modelling.selection;
    overlay.preview = &tool_frame.preview;
    overlay.options = &modelling.options;
    overlay.cursor = modelling.state.cursor;
    overlay.cursor_known = modelling.state.cursor_known && !io.WantCaptureMouse;
    // The estimate's patches under the wireframe, and the imported mesh's edges.
    if (const EstimateResult* estimate = estimating.estimator.last().get()) {
      const Clock::time_point overlay_start = Clock::now();
      EstimateOverlayInput in;
      in.camera = doc.settings.camera;
      in.width = win.x;
      in.height = win.y;
      in.tone = doc.settings.tone;
      in.pose = estimate->room.pose;
      in.patches = &estimate->radiometry.observed.patches;
      in.observation = &estimate->radiometry.observed.observation;
      in.reflectance = &estimate->radiometry.reflectance;
      in.lights = &estimate->radiometry.lights;
      in.options = panels.estimate.overlay;
      in.options.highlighted_light = estimate_result.hovered_light >= 0
                                         ? estimate_result.hovered_light
                                         : panels.estimate.selected_light;
      estimating.overlay_polygons =
          DrawEstimateOverlay(ImGui::GetBackgroundDrawList(), buildEstimateOverlay(in));
      const double ms = 1000.0 * secondsSince(overlay_start);
      estimating.overlay_timer.add(ms);
      estimating.overlay_ms = estimating.overlay_timer.recentMs();
    }
    if (doc.model.room_mesh && modelling.options.show_wireframe) {
      drawMeshEdges(ImGui::GetBackgroundDrawList(), doc.settings.camera, win.x, win.y,
                    *doc.model.room_mesh, estimating.mesh_preview.edges);
    }
    DrawModellingOverlay(ImGui::GetBackgroundDrawList(), overlay);
    // The magnifier beside the cursor while a modelling tool is active, with the same overlays.
    loupe.shown = false;
    if (modelling.options.tool != Tool::kNavigate && overlay.cursor_known) {
      PanoramaView loupe_view;
      loupe_view.camera = doc.settings.camera;
      loupe_view.tone = doc.settings.tone;
      DrawLoupe(*renderer, loupe_view, modelling.state.cursor, {win.x, win.y}, modelling.loupe,
                loupe, [&](ImDrawList* list, const ViewCamera& camera, glm::ivec2 size) {
                  OverlayInput in = overlay;
                  in.camera = camera;
                  in.width = size.x;
                  in.height = size.y;
                  in.cursor_known = false;
                  DrawModellingOverlay(list, in);
                });
    }

    StatusBarInfo bar;
    bar.probe = display.shown();
    bar.message = status.text;
    bar.message_is_error = status.error;
    bar.frame_ms = timer.recentMs();
    bar.mode = std::string(toolName(modelling.options.tool));
    if (modelling.options.tool == Tool::kLine) {
      bar.mode += std::string(" ") + axisName(modelling.options.line_axis);
    }
    bar.mode += " | " + projectName(session) + (hasUnsavedChanges(session, doc) ? "*" : "");
    DrawStatusBar(bar);
    ImGui::Render();

    // Draw: the panorama fills the window, the UI goes on top.
    beginWindowFrame(fb.x, fb.y, glm::vec3(0.08f, 0.08f, 0.09f));
    if (renderer->hasEnvironment()) {
      PanoramaView view;
      view.camera = doc.settings.camera;
      view.tone = doc.settings.tone;
      renderer->draw(view, fb.x, fb.y);
    }
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    checkGl("frame");

    if (commands.screenshot) {
      const std::filesystem::path path = nextScreenshotPath(std::filesystem::current_path());
      const Status written = writeScreenshot(path, readWindowPixels(fb.x, fb.y), fb.x, fb.y);
      if (written.ok()) {
        announce("saved screenshot " + path.string());
        status.set("saved " + path.filename().string(), false);
      } else {
        status.set(written.message(), true);
        std::cerr << "relume: " << written.message() << std::endl;
      }
    }
    if (last_frame && !options.screenshot_path.empty()) {
      const Status written =
          writeScreenshot(options.screenshot_path, readWindowPixels(fb.x, fb.y), fb.x, fb.y);
      if (written.ok()) {
        announce("saved screenshot " + options.screenshot_path);
      } else {
        std::cerr << "relume: " << written.message() << std::endl;
        exit_code = 3;
      }
    }
    checkGl("read-back");
    window.swapBuffers();
    const double frame_ms = 1000.0 * secondsSince(frame_start);
    timer.add(frame_ms);
    if (estimating.estimator.last() && !estimating.estimator.running()) {
      (estimating.overlay_polygons > 0 ? estimating.frames_with_overlay
                                       : estimating.frames_without_overlay)
          .add(frame_ms);
    }
    ++frame_count;
    if (last_frame) break;
    if (commands.quit || menu.quit) {
      // Ctrl+Q again while asking: quit without saving (the autosave keeps the work).
      if (quit_prompt || !hasUnsavedChanges(session, doc)) {
        quit = true;
      } else {
        askBeforeQuitting();
      }
    }
  }
  display.stop();
  estimating.estimator.stop();
  // Unsaved work survives the quit in the autosave (reopening the project offers it).
  if (autosaveDue(session, doc, /*force=*/true)) writeAutosaveNow(" on quit");
  announce("frame time: " + timer.summary() + " (" + std::to_string(options.width) + "x" +
           std::to_string(options.height) + ")");
  if (estimating.estimator.last()) {
    announce("estimate overlay time: " + estimating.overlay_timer.summary() + ", " +
             std::to_string(estimating.overlay_polygons) + " polygons in the last frame");
    announce("frame time with the estimate overlay: " + estimating.frames_with_overlay.summary() +
             "; without: " + estimating.frames_without_overlay.summary());
  }
  if (gl_error_count > 0) {
    std::cerr << "relume: " << gl_error_count << " frame(s) had GL errors" << std::endl;
    if (options.max_frames > 0) exit_code = 2;
  }
  return exit_code;
}

}  // namespace relume
