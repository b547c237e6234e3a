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
#include "ui/help_window.h"
#include "ui/main_menu.h"
#include "ui/mode.h"
#include "ui/modelling/modelling_mode.h"
#include "ui/project_actions.h"
#include "ui/render/render_mode.h"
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
  PanelVisibility visible;
  ProbeDisplay display;
  FrameTimer timer;
  ModeShared shared;
  DockLayout dock;
  HelpState help;
  float status_height = 0.0f;  // the status bar's, last frame (the panels end above it)
  std::string shown_title;
  const std::filesystem::path here = std::filesystem::current_path();
  std::vector<std::unique_ptr<ModeController>> modes;
  auto forEachMode = [&](const auto& call) {
    for (const std::unique_ptr<ModeController>& mode : modes) call(*mode);
  };
  ProjectActions project(doc, undo, display, log, visible, here, [&] {
    forEachMode([&](ModeController& mode) { mode.documentReplaced(doc); });
  });

  // The modes, in the order they see input and draw (later overlays on top). Their GL
  // resources (the loupe's texture) go before the context does.
  const ModeServices services{display, *renderer, project.session(), log, visible};
  auto view_mode = std::make_unique<ViewMode>(services, here);
  ViewMode& view = *view_mode;
  modes.push_back(std::move(view_mode));
  modes.push_back(std::make_unique<EstimateMode>(services, here));
  modes.push_back(std::make_unique<ModellingMode>(services));
  modes.push_back(std::make_unique<RenderMode>(services));

  bool opened_project = false;
  if (!options.project_path.empty()) opened_project = project.open(options.project_path);
  if (!opened_project && !options.probe_path.empty()) {
    display.requestLoad(view.showStartProbe(options.probe_path), ProbeDisplay::Intent::kInitial);
  }

  int frames_since_input = 0;
  int frame_count = 0;
  int exit_code = 0;
  Clock::time_point previous_frame = Clock::now();
  while (true) {
    // Wait for input when nothing moves, so an idle viewer costs no CPU; keep drawing a few
    // frames after input so ImGui's hover and layout settle.
    // ...and while the docked layout settles (a panel's content changed its height).
    bool busy = options.continuous || display.busy() || frames_since_input < 3 || dock.changed();
    forEachMode([&](const ModeController& mode) { busy |= mode.busy(); });
    if (busy) {
      glfwPollEvents();
    } else {
      glfwWaitEventsTimeout(0.5);
    }
    const Clock::time_point frame_start = Clock::now();
    const double since_previous =
        std::chrono::duration<double>(frame_start - previous_frame).count();
    previous_frame = frame_start;
    const std::vector<InputEvent> events = input.takeFrameEvents();
    const std::vector<std::string> drops = input.takeDrops();
    frames_since_input = (!events.empty() || input.pending()) ? 0 : frames_since_input + 1;
    // Closing the window with unsaved work asks first (as Ctrl+Q does).
    if (window.shouldClose() && !project.closeRequested()) {
      glfwSetWindowShouldClose(window.glfw(), GLFW_FALSE);
    }
    const bool last_frame = project.quitting() || window.shouldClose() ||
                            (options.max_frames > 0 && frame_count + 1 >= options.max_frames);

    forwardToImGui(window.glfw(), events, pointer);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    applyImGuiPointer(pointer, events);
    ImGui::NewFrame();
    const glm::ivec2 fb = window.framebufferSize();
    const glm::ivec2 win = window.windowSize();

    if (std::optional<ProbeDisplay::Finished> done = display.poll()) {
      project.probeLoaded(*done);
      forEachMode([&](ModeController& mode) { mode.probeLoaded(*done); });
    }

    // The modes' own input (outside ImGui's windows), the menu, the project's actions, then the
    // modes' panels, all on a copy of the document: a difference becomes one undo step.
    DocumentState edited = doc;
    const ImGuiIO& io = ImGui::GetIO();
    InputCapture capture;
    capture.mouse_over_ui = io.WantCaptureMouse;
    capture.keyboard_to_ui = io.WantCaptureKeyboard;
    capture.text_input = io.WantTextInput;
    MenuActions menu;
    dock.begin(glm::vec2(win), ImGui::GetFrameHeight(), status_height);
    Frame frame(events, drops, capture, win, fb, menu, doc, edited, shared, dock);
    forEachMode([&](ModeController& mode) { mode.input(frame); });
    menu = DrawMainMenu(visible, undo.canUndo(), undo.canRedo(), shared.tool);
    log.place("menu", "menu: Estimate button at " + std::to_string(menu.estimate_button_x) + "," +
                          std::to_string(menu.estimate_button_y));
    project.actions(frame);
    forEachMode([&](ModeController& mode) { mode.panels(frame); });
    log.place("layout", dock.describe());
    const bool help_was_open = help.open;
    if (menu.help_page >= 0) help.show(static_cast<HelpPage>(menu.help_page));
    for (const InputEvent& e : events) {
      if (e.kind == InputEvent::Kind::kKey && e.action == GLFW_PRESS && e.key == GLFW_KEY_F1) {
        help.show(HelpPage::kGettingStarted);
      }
    }
    DrawHelpWindow(help);
    if (help.open && !help_was_open) log.line("help: " + std::string(helpPageTitle(help.page)));
    if (frame.open_probe) project.openProbe(*frame.open_probe);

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
    project.tick(since_previous);

    const std::string upload_error = display.sync(doc.settings, *renderer);
    if (!upload_error.empty()) project.say(upload_error, true);
    const std::string probe_name =
        display.shown() ? display.shown()->source.path.filename().string() : std::string();
    const std::string title = windowTitle(project.session(), doc, probe_name);
    if (title != shown_title) {
      shown_title = title;
      glfwSetWindowTitle(window.glfw(), title.c_str());
    }

    // The overlays go into the background list: over the photograph, under the panels.
    forEachMode([&](ModeController& mode) { mode.overlay(frame, ImGui::GetBackgroundDrawList()); });

    // The status bar: the newest message of any mode, the modes' fields and the project.
    StatusBarInfo bar;
    bar.probe = display.shown();
    const MessageLine* newest = &project.message();
    forEachMode([&](const ModeController& mode) {
      if (mode.message().stamp() > newest->stamp()) newest = &mode.message();
      const std::string field = mode.statusField();
      if (!field.empty()) bar.mode += field + " | ";
    });
    bar.mode += project.statusField();
    bar.message = newest->text();
    bar.message_is_error = newest->error();
    bar.frame_ms = timer.recentMs();
    status_height = StatusBarHeight(bar, static_cast<float>(win.x));
    DrawStatusBar(bar);
    ImGui::Render();

    // Draw: the panorama fills the window, the UI goes on top.
    beginWindowFrame(fb.x, fb.y, glm::vec3(0.08f, 0.08f, 0.09f));
    if (renderer->hasEnvironment()) {
      PanoramaView panorama;
      panorama.camera = doc.settings.camera;
      panorama.tone = doc.settings.tone;
      renderer->draw(panorama, fb.x, fb.y, frame.layers);
    }
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    checkGl("frame");

    if (frame.screenshot) {
      const std::filesystem::path path = nextScreenshotPath(here);
      const Status written = writeScreenshot(path, readWindowPixels(fb.x, fb.y), fb.x, fb.y);
      if (written.ok()) {
        log.line("saved screenshot " + path.string());
        project.say("saved " + path.filename().string(), false);
      } else {
        project.say(written.message(), true);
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
    if (frame.quit || menu.quit) project.quitRequested();
  }
  display.stop();
  forEachMode([&](ModeController& mode) { mode.stop(); });
  project.autosaveOnQuit();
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
