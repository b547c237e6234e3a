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

#include "reconstruct/hdr_io.h"
#include "render/frame.h"
#include "render/gl_context.h"
#include "render/panorama_renderer.h"
#include "render/render_target.h"
#include "ui/file_browser.h"
#include "ui/main_menu.h"
#include "ui/open_panel.h"
#include "ui/probe_display.h"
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

void setTitle(GLFWwindow* window, const LoadedProbe* probe) {
  std::string title = "Relume";
  if (probe) title += " - " + std::filesystem::path(probe->selection.path).filename().string();
  glfwSetWindowTitle(window, title.c_str());
}

// The panels' state, each kept apart (no god class); the loop below wires them.
struct Panels {
  PanelVisibility visible;
  OpenPanelState open;
  SaveViewState save;
};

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

  ViewerSettings settings;
  UndoStack<ViewerSettings> undo(settings);
  Panels panels;
  panels.open.browser.enter(std::filesystem::current_path());
  StatusMessage status;
  ProbeDisplay display;
  ViewDrag drag;
  FrameTimer timer;
  const LoadedProbe* titled_probe = nullptr;

  if (!options.probe_path.empty()) {
    panels.open.path = options.probe_path;
    panels.open.browser.enter(std::filesystem::path(options.probe_path).parent_path());
    display.requestLoad({options.probe_path, panels.open.mapping}, ProbeDisplay::Intent::kInitial);
  }

  Clock::time_point last_scroll = Clock::now() - std::chrono::seconds(10);
  Clock::time_point last_key_edit = last_scroll;
  int frames_since_input = 0;
  int frame_count = 0;
  bool quit = false;
  int exit_code = 0;
  while (true) {
    // Wait for input when nothing moves, so an idle viewer costs no CPU; keep drawing a few
    // frames after input so ImGui's hover and layout settle.
    if (options.continuous || display.busy() || drag.active || frames_since_input < 3) {
      glfwPollEvents();
    } else {
      glfwWaitEventsTimeout(0.5);
    }
    const Clock::time_point frame_start = Clock::now();
    const std::vector<InputEvent> events = input.takeFrameEvents();
    frames_since_input = (!events.empty() || input.pending()) ? 0 : frames_since_input + 1;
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
        const std::string name = std::filesystem::path(done->selection.path).filename().string();
        if (done->intent != ProbeDisplay::Intent::kRestore) {
          settings.probe = done->selection;
          if (done->intent == ProbeDisplay::Intent::kInitial) {
            undo = UndoStack<ViewerSettings>(settings);
          } else {
            undo.push(settings);
            undo.endMerge();
          }
          announce("loaded " + done->selection.path);
        }
        char line[256];
        std::snprintf(line, sizeof line, "loaded %s in %.2f s", name.c_str(), done->probe->seconds);
        panels.open.message =
            done->probe->notes.empty() ? line : line + std::string("; ") + done->probe->notes;
        panels.open.message_is_error = false;
        status.set(line, false);
      } else {
        panels.open.message = done->error;
        panels.open.message_is_error = true;
        status.set(done->error, true);
        std::cerr << "relume: " << done->error << std::endl;
      }
    }
    for (const std::string& dropped : input.takeDrops()) {
      panels.open.path = dropped;
      panels.visible.open_panel = true;
      display.requestLoad({dropped, panels.open.mapping}, ProbeDisplay::Intent::kOpen);
    }

    // The view's own input (outside ImGui's windows), then the panels, all on a copy of the
    // settings; a difference becomes an undo step.
    ViewerSettings edited = settings;
    const ImGuiIO& io = ImGui::GetIO();
    InputCapture capture;
    capture.mouse_over_ui = io.WantCaptureMouse;
    capture.keyboard_to_ui = io.WantCaptureKeyboard;
    capture.text_input = io.WantTextInput;
    const ViewCommands commands =
        handleViewInput(events, capture, win.x, win.y, drag, edited.camera);
    if (commands.scrolled) last_scroll = Clock::now();
    if (commands.key_edit) last_key_edit = Clock::now();

    const MenuActions menu = DrawMainMenu(panels.visible, undo.canUndo(), undo.canRedo());
    if (menu.reset_view) edited.camera = ViewCamera{};
    if (menu.open || commands.focus_open) {
      panels.visible.open_panel = true;
      panels.open.focus_path = true;
    }
    if (menu.save_view || commands.save_view) {
      panels.visible.save_view = true;
      panels.save.focus_path = true;
    }
    ViewPanelResult view_result;
    if (panels.visible.view_panel) {
      view_result =
          DrawViewPanel("View", &panels.visible.view_panel, edited, display.sharpenBusy());
    }
    if (panels.visible.open_panel) {
      const OpenPanelResult open = DrawOpenPanel("Open probe", &panels.visible.open_panel,
                                                 panels.open, display.loadProgress());
      if (open.cancel) display.cancelLoad();
      if (open.open && !panels.open.path.empty()) {
        panels.open.message.clear();
        display.requestLoad({panels.open.path, panels.open.mapping}, ProbeDisplay::Intent::kOpen);
      }
    }
    if (panels.visible.save_view &&
        DrawSaveViewPanel("Save as", &panels.visible.save_view, panels.save)) {
      const Status saved =
          saveRequested(panels.save, display.shown() ? &display.shown()->env : nullptr, *renderer,
                        edited.camera, edited.tone, fb.x, fb.y);
      panels.save.message = saved.ok() ? "saved " + panels.save.path : saved.message();
      panels.save.message_is_error = !saved.ok();
      status.set(panels.save.message, !saved.ok());
    }

    // One gesture (a drag, a held slider, a burst of scroll or key steps) is one undo step.
    std::string merge_key = view_result.merge_key;
    if (drag.active || commands.drag_ended) merge_key = "view-drag";
    if (commands.scrolled) merge_key = "zoom";
    if (commands.key_edit) merge_key = "keys";
    if (!(edited == settings)) {
      undo.push(edited, merge_key);
      settings = edited;
    }
    const bool gesture_open = drag.active || ImGui::IsAnyItemActive() ||
                              secondsSince(last_scroll) < 0.5 || secondsSince(last_key_edit) < 0.5;
    if (!gesture_open) undo.endMerge();
    if (commands.undo || menu.undo || commands.redo || menu.redo) {
      settings = (commands.undo || menu.undo) ? undo.undo() : undo.redo();
      drag.active = false;
      // The open panel shows the mapping of the probe that undo went back to.
      if (!settings.probe.path.empty()) {
        panels.open.path = settings.probe.path;
        panels.open.mapping = settings.probe.mapping;
      }
    }

    const std::string upload_error = display.sync(settings, *renderer);
    if (!upload_error.empty()) status.set(upload_error, true);
    if (display.shown() != titled_probe) {
      titled_probe = display.shown();
      setTitle(window.glfw(), titled_probe);
    }
    StatusBarInfo bar;
    bar.probe = display.shown();
    bar.message = status.text;
    bar.message_is_error = status.error;
    bar.frame_ms = timer.recentMs();
    DrawStatusBar(bar);
    ImGui::Render();

    // Draw: the panorama fills the window, the UI goes on top.
    beginWindowFrame(fb.x, fb.y, glm::vec3(0.08f, 0.08f, 0.09f));
    if (renderer->hasEnvironment()) {
      PanoramaView view;
      view.camera = settings.camera;
      view.tone = settings.tone;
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
    timer.add(1000.0 * secondsSince(frame_start));
    ++frame_count;
    if (last_frame) break;
    if (commands.quit || menu.quit) quit = true;
  }
  display.stop();
  announce("frame time: " + timer.summary() + " (" + std::to_string(options.width) + "x" +
           std::to_string(options.height) + ")");
  if (gl_error_count > 0) {
    std::cerr << "relume: " << gl_error_count << " frame(s) had GL errors" << std::endl;
    if (options.max_frames > 0) exit_code = 2;
  }
  return exit_code;
}

}  // namespace relume
