#include "ui/viewer.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <vector>

#include "render/frame.h"
#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "render/render_target.h"
#include "ui/estimate/estimate_mode.h"
#include "ui/frame_timer.h"
#include "ui/main_menu.h"
#include "ui/mode.h"
#include "ui/modelling/modelling_mode.h"
#include "ui/project_panel.h"
#include "ui/project_session.h"
#include "ui/prompts.h"
#include "ui/screenshot.h"
#include "ui/status_bar.h"
#include "ui/undo_stack.h"
#include "ui/view/view_mode.h"
#include "ui/window_input.h"

namespace relume {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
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

// The loop's own message (projects, prompts, screenshots) for the status bar's message line.
class ShellMessages : public ModeController {
 public:
  const char* name() const override { return "window"; }
  void set(std::string text, bool is_error) { message_.set(std::move(text), is_error); }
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
  EventLog log(options.test_hooks);
  int gl_error_count = 0;
  auto checkGl = [&](const char* where) {
    const std::string errors = takeGlErrors(where);
    if (errors.empty()) return;
    ++gl_error_count;
    if (gl_error_count <= 20) log.error("GL error: " + errors);
  };
  checkGl("start-up");
  log.line("window " + std::to_string(options.width) + "x" + std::to_string(options.height) +
           " on " + window.description());

  // The document: the view settings and the model, one snapshot per undo step.
  DocumentState doc;
  UndoStack<DocumentState> undo(doc);
  ProjectSession session;
  PanelVisibility visible;
  ProjectDialogState project_dialog;
  ProbeDisplay display;
  FrameTimer timer;
  ShellMessages shell;
  ModeShared shared;
  std::string shown_title;
  const std::filesystem::path here = std::filesystem::current_path();

  // The modes, in the order they see input and draw (later overlays on top). Their GL
  // resources (the loupe's texture) go before the context does.
  const ModeServices services{display, *renderer, session, log, visible};
  auto view_mode = std::make_unique<ViewMode>(services, here);
  ViewMode& view = *view_mode;
  std::vector<std::unique_ptr<ModeController>> modes;
  modes.push_back(std::move(view_mode));
  modes.push_back(std::make_unique<EstimateMode>(services, here));
  modes.push_back(std::make_unique<ModellingMode>(services));
  auto forEachMode = [&](const auto& call) {
    for (const std::unique_ptr<ModeController>& mode : modes) call(*mode);
  };

  auto writeAutosaveNow = [&](const char* why) {
    const Status written = writeAutosave(session, doc, here);
    const std::string file = autosaveFileFor(session, here).string();
    if (written) {
      log.line(std::string("autosaved ") + file + why);
      shell.set("autosaved unsaved work to " + autosaveFileFor(session, here).filename().string(),
                false);
    } else {
      shell.set(written.message(), true);
      log.error(written.message());
    }
  };
  // A new document (a new or an opened project): a new undo history, nothing derived kept.
  auto replaceDocument = [&](const DocumentState& replacement) {
    doc = replacement;
    undo = UndoStack<DocumentState>(doc);
    forEachMode([&](ModeController& mode) { mode.documentReplaced(doc); });
  };
  // Opens a project: its probe (with the project's mapping), view and model.
  auto openProjectAt = [&](const std::string& path) -> bool {
    Expected<OpenedProject> opened = openProjectFile(path, doc.settings);
    if (!opened) {
      project_dialog.message = opened.error().message;
      project_dialog.message_is_error = true;
      shell.set(opened.error().message, true);
      log.error(opened.error().message);
      return false;
    }
    if (autosaveDue(session, doc, /*force=*/true)) writeAutosaveNow(" before opening a project");
    session = opened->session;
    replaceDocument(opened->doc);
    if (!doc.settings.probe.path.empty()) {
      display.requestLoad(doc.settings.probe, ProbeDisplay::Intent::kInitial);
    }
    std::string line = "opened project " + path + " (" + std::to_string(doc.model.lines.size()) +
                       " lines, " + std::to_string(doc.model.primitives.size()) + " primitives)";
    log.line(line);
    for (const std::string& note : opened->notes) {
      log.line("project: " + note);
      line += "; " + note;
    }
    project_dialog.message = line;
    project_dialog.message_is_error = false;
    shell.set(line, false);
    return true;
  };
  auto saveProjectAt = [&](const std::string& path) -> bool {
    const Status saved = saveProjectTo(session, doc, path);
    project_dialog.message = saved ? "saved " + path : saved.message();
    project_dialog.message_is_error = !saved;
    shell.set(project_dialog.message, !saved);
    if (saved) {
      log.line("saved project " + path + " (" + std::to_string(doc.model.lines.size()) +
               " lines, " + std::to_string(doc.model.primitives.size()) + " primitives)");
    } else {
      log.error(saved.message());
    }
    return saved.ok();
  };
  auto showProjectDialog = [&](ProjectDialogState::Mode mode) {
    project_dialog.mode = mode;
    visible.project_dialog = true;
    project_dialog.focus_path = true;
    project_dialog.message.clear();
    if (!session.path.empty()) project_dialog.path = session.path.string();
  };

  bool opened_project = false;
  if (!options.project_path.empty()) opened_project = openProjectAt(options.project_path);
  if (!opened_project && !options.probe_path.empty()) {
    display.requestLoad(view.showStartProbe(options.probe_path), ProbeDisplay::Intent::kInitial);
  }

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
      log.line("asking before replacing the project's probe");
      return;
    }
    display.requestLoad(source, ProbeDisplay::Intent::kOpen);
  };
  auto askBeforeQuitting = [&] {
    quit_prompt = true;
    log.line("unsaved changes: asking before quitting");
  };
  while (true) {
    // Wait for input when nothing moves, so an idle viewer costs no CPU; keep drawing a few
    // frames after input so ImGui's hover and layout settle.
    bool busy = options.continuous || display.busy() || frames_since_input < 3;
    forEachMode([&](const ModeController& mode) { busy |= mode.busy(); });
    if (busy) {
      glfwPollEvents();
    } else {
      glfwWaitEventsTimeout(0.5);
    }
    const Clock::time_point frame_start = Clock::now();
    session.seconds_since_autosave +=
        std::chrono::duration<double>(frame_start - previous_frame).count();
    previous_frame = frame_start;
    const std::vector<InputEvent> events = input.takeFrameEvents();
    const std::vector<std::string> drops = input.takeDrops();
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

    // A finished probe load: the document's probe, opening it one undo step.
    if (std::optional<ProbeDisplay::Finished> done = display.poll()) {
      if (done->probe) {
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
          log.line("loaded " + done->source.path.string());
        }
        char line[256];
        std::snprintf(line, sizeof line, "loaded %s in %.2f s",
                      done->source.path.filename().string().c_str(), done->probe->seconds);
        const MessageLine& said = shell.message();
        if (done->intent == ProbeDisplay::Intent::kInitial && !session.path.empty() &&
            !said.text().empty()) {
          // A project's own probe: keep what opening the project said (a restored autosave).
          shell.set(said.text() + "; " + line, said.error());
        } else {
          shell.set(line, false);
        }
      } else {
        shell.set(done->error, true);
        log.error(done->error);
      }
      forEachMode([&](ModeController& mode) { mode.probeLoaded(*done); });
    }

    // The modes' own input (outside ImGui's windows), then the menu and the panels, all on a
    // copy of the document; a difference becomes one undo step.
    DocumentState edited = doc;
    const ImGuiIO& io = ImGui::GetIO();
    InputCapture capture;
    capture.mouse_over_ui = io.WantCaptureMouse;
    capture.keyboard_to_ui = io.WantCaptureKeyboard;
    capture.text_input = io.WantTextInput;
    MenuActions menu;
    Frame frame(events, drops, capture, win, fb, menu, doc, edited, shared);
    forEachMode([&](ModeController& mode) { mode.input(frame); });

    menu = DrawMainMenu(visible, undo.canUndo(), undo.canRedo(), shared.tool);
    log.place("menu", "menu: Estimate button at " + std::to_string(menu.estimate_button_x) + "," +
                          std::to_string(menu.estimate_button_y));
    // Ctrl+S saves the project once there is one (a file, or modelling work); before that it
    // keeps its viewer meaning, "Save view as".
    const SaveKeys save_keys = saveKeys(events);
    const bool project_in_use = !session.path.empty() || hasUnsavedChanges(session, doc);
    const bool key_save_project = save_keys.save && project_in_use && !capture.text_input;
    if (key_save_project || save_keys.save_as) frame.save_view = false;
    if (menu.new_project) {
      if (autosaveDue(session, doc, /*force=*/true)) writeAutosaveNow(" before a new project");
      session = newProjectSession(doc.settings.probe, display.shown());
      DocumentState fresh = doc;
      fresh.model = ModelState{};
      replaceDocument(fresh);
      edited = doc;
      shell.set("new project for " + doc.settings.probe.path.filename().string(), false);
      log.line("new project");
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
        log.line("replacing the project's probe with " + pending_probe.path.string());
        display.requestLoad(pending_probe, ProbeDisplay::Intent::kOpen);
        break;
      case ReplaceProbeChoice::kCancel:
        log.line("kept the project's probe");
        shell.set("kept the project's probe " + session.base.probe.path.filename().string(), false);
        break;
      case ReplaceProbeChoice::kNone:
        break;
    }
    switch (DrawQuitPrompt(&quit_prompt, projectName(session), enter_pressed, escape_pressed)) {
      case QuitChoice::kSave:
        if (session.path.empty()) {
          showProjectDialog(ProjectDialogState::Mode::kSaveAs);
          shell.set("save the project, then quit", false);
        } else if (saveProjectAt(session.path.string())) {
          quit = true;
        }
        break;
      case QuitChoice::kQuitWithoutSaving:
        quit = true;
        break;
      case QuitChoice::kCancel:
        log.line("quit cancelled");
        break;
      case QuitChoice::kNone:
        break;
    }
    forEachMode([&](ModeController& mode) { mode.panels(frame); });
    if (frame.open_probe) openProbe(*frame.open_probe);
    if (visible.project_dialog && DrawProjectDialog(&visible.project_dialog, project_dialog)) {
      const std::string path = project_dialog.path;
      const bool done = project_dialog.mode == ProjectDialogState::Mode::kOpen
                            ? openProjectAt(path)
                            : saveProjectAt(path);
      if (done) visible.project_dialog = false;
      edited = doc;  // an opened project replaced the document
    }

    // Every action (a tool's click or drag, a panel edit, a view change) is one undo step; one
    // gesture (a drag, a held slider, a burst of scroll or key steps) is one.
    if (!(edited == doc)) {
      undo.push(edited, frame.merge_key);
      doc = edited;
    }
    frame.gesture_active |= ImGui::IsAnyItemActive();
    if (!frame.gesture_active) undo.endMerge();
    if (frame.undo || menu.undo || frame.redo || menu.redo) {
      const bool undoing = frame.undo || menu.undo;
      doc = undoing ? undo.undo() : undo.redo();
      log.line(std::string(undoing ? "undo" : "redo") + " (" + std::to_string(undo.undoCount()) +
               " steps to undo, " + std::to_string(undo.redoCount()) + " to redo)");
      forEachMode([&](ModeController& mode) { mode.undone(doc); });
    }
    forEachMode([&](ModeController& mode) { mode.update(frame); });
    if (autosaveDue(session, doc)) writeAutosaveNow("");

    const std::string upload_error = display.sync(doc.settings, *renderer);
    if (!upload_error.empty()) shell.set(upload_error, true);
    const std::string probe_name =
        display.shown() ? display.shown()->source.path.filename().string() : std::string();
    const std::string title = windowTitle(session, doc, probe_name);
    if (title != shown_title) {
      shown_title = title;
      glfwSetWindowTitle(window.glfw(), title.c_str());
    }

    // The overlays go into the background list: over the photograph, under the panels.
    forEachMode([&](ModeController& mode) { mode.overlay(frame, ImGui::GetBackgroundDrawList()); });

    // The status bar: the newest message of any mode, the modes' fields and the project.
    StatusBarInfo bar;
    bar.probe = display.shown();
    const MessageLine* newest = &shell.message();
    forEachMode([&](const ModeController& mode) {
      if (mode.message().stamp() > newest->stamp()) newest = &mode.message();
      const std::string field = mode.statusField();
      if (!field.empty()) bar.mode += (bar.mode.empty() ? "" : " | ") + field;
    });
    bar.message = newest->text();
    bar.message_is_error = newest->error();
    bar.frame_ms = timer.recentMs();
    bar.mode += (bar.mode.empty() ? "" : " | ") + projectName(session) +
                (hasUnsavedChanges(session, doc) ? "*" : "");
    DrawStatusBar(bar);
    ImGui::Render();

    // Draw: the panorama fills the window, the UI goes on top.
    beginWindowFrame(fb.x, fb.y, glm::vec3(0.08f, 0.08f, 0.09f));
    if (renderer->hasEnvironment()) {
      PanoramaView panorama;
      panorama.camera = doc.settings.camera;
      panorama.tone = doc.settings.tone;
      renderer->draw(panorama, fb.x, fb.y);
    }
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    checkGl("frame");

    if (frame.screenshot) {
      const std::filesystem::path path = nextScreenshotPath(here);
      const Status written = writeScreenshot(path, readWindowPixels(fb.x, fb.y), fb.x, fb.y);
      if (written.ok()) {
        log.line("saved screenshot " + path.string());
        shell.set("saved " + path.filename().string(), false);
      } else {
        shell.set(written.message(), true);
        log.error(written.message());
      }
    }
    if (last_frame && !options.screenshot_path.empty()) {
      const Status written =
          writeScreenshot(options.screenshot_path, readWindowPixels(fb.x, fb.y), fb.x, fb.y);
      if (written.ok()) {
        log.line("saved screenshot " + options.screenshot_path);
      } else {
        log.error(written.message());
        exit_code = 3;
      }
    }
    checkGl("read-back");
    window.swapBuffers();
    const double frame_ms = 1000.0 * secondsSince(frame_start);
    timer.add(frame_ms);
    forEachMode([&](ModeController& mode) { mode.finish(frame_ms); });
    ++frame_count;
    if (last_frame) break;
    if (frame.quit || menu.quit) {
      // Ctrl+Q again while asking: quit without saving (the autosave keeps the work).
      if (quit_prompt || !hasUnsavedChanges(session, doc)) {
        quit = true;
      } else {
        askBeforeQuitting();
      }
    }
  }
  display.stop();
  forEachMode([&](ModeController& mode) { mode.stop(); });
  // Unsaved work survives the quit in the autosave (reopening the project offers it).
  if (autosaveDue(session, doc, /*force=*/true)) writeAutosaveNow(" on quit");
  log.line("frame time: " + timer.summary() + " (" + std::to_string(options.width) + "x" +
           std::to_string(options.height) + ")");
  forEachMode([&](const ModeController& mode) { mode.report(log); });
  if (gl_error_count > 0) {
    log.error(std::to_string(gl_error_count) + " frame(s) had GL errors");
    if (options.max_frames > 0) exit_code = 2;
  }
  return exit_code;
}

}  // namespace relume
