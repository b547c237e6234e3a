#include "ui/view/view_mode.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <cstdio>

#include "render/panorama_renderer.h"
#include "ui/view/view_panel.h"

namespace relume {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The open panel's options for the file at `path`.
ProbeSource sourceAt(ProbeSource options, const std::string& path) {
  options.path = path;
  return options;
}

}  // namespace

ViewMode::ViewMode(ModeServices services, const std::filesystem::path& folder)
    : services_(services) {
  open_.browser.enter(folder);
}

ProbeSource ViewMode::showStartProbe(const std::string& path) {
  open_.path = path;
  open_.browser.enter(std::filesystem::path(path).parent_path());
  return sourceAt(open_.mapping, path);
}

void ViewMode::input(Frame& frame) {
  // A left press render mode claims (on an object) does not turn the view.
  std::vector<InputEvent> events = frame.events;
  if (frame.shared.left_press_claimed) {
    std::erase_if(events, [&](const InputEvent& e) {
      return e.kind == InputEvent::Kind::kMouseButton && e.button == GLFW_MOUSE_BUTTON_LEFT &&
             e.action == GLFW_PRESS && frame.shared.left_press_claimed(frame, e.cursor);
    });
  }
  const ViewCommands commands = handleViewInput(
      viewEvents(events, frame.shared.left_drag_is_tool || frame.shared.left_drag_is_render),
      frame.capture, frame.window.x, frame.window.y, drag_, frame.edited.settings.camera);
  if (commands.scrolled) last_scroll_ = Clock::now();
  if (commands.key_edit) last_key_edit_ = Clock::now();
  if (drag_.active || commands.drag_ended) frame.merge_key = "view-drag";
  if (commands.scrolled) frame.merge_key = "zoom";
  if (commands.key_edit) frame.merge_key = "keys";
  frame.gesture_active |=
      drag_.active || secondsSince(last_scroll_) < 0.5 || secondsSince(last_key_edit_) < 0.5;
  frame.undo |= commands.undo;
  frame.redo |= commands.redo;
  frame.quit |= commands.quit;
  frame.screenshot |= commands.screenshot;
  frame.save_view |= commands.save_view;
  if (commands.focus_open) {
    services_.visible.open_panel = true;
    open_.focus_path = true;
  }
  for (const std::string& dropped : frame.drops) {
    open_.path = dropped;
    services_.visible.open_panel = true;
    frame.open_probe = sourceAt(open_.mapping, dropped);
  }
}

void ViewMode::panels(Frame& frame) {
  PanelVisibility& visible = services_.visible;
  ViewerSettings& edited = frame.edited.settings;
  if (frame.menu.reset_view) edited.camera = ViewCamera{};
  if (frame.menu.open) {
    visible.open_panel = true;
    open_.focus_path = true;
  }
  if (frame.menu.save_view || frame.save_view) {
    visible.save_view = true;
    save_.focus_path = true;
  }
  ProbeDisplay& display = services_.display;
  if (visible.view_panel) {
    PlaceDocked(frame.dock, DockSide::kRight, "View", /*fill=*/false);
    const ViewPanelResult result =
        DrawViewPanel("View", &visible.view_panel, edited, display.sharpenBusy(),
                      display.shown() ? &display.shown()->auto_exposure : nullptr);
    if (!result.merge_key.empty()) frame.merge_key = result.merge_key;
  }
  if (visible.open_panel) {
    PlaceDocked(frame.dock, DockSide::kLeft, "Open probe", /*fill=*/false);
    const OpenPanelResult open =
        DrawOpenPanel("Open probe", &visible.open_panel, open_, display.loadProgress());
    if (open.cancel) display.cancelLoad();
    if (open.open && !open_.path.empty()) {
      open_.message.clear();
      frame.open_probe = sourceAt(open_.mapping, open_.path);
    }
  }
  if (visible.save_view && DrawSaveViewPanel("Save as", &visible.save_view, save_)) {
    const Status saved =
        saveRequested(save_, display.shown() ? &display.shown()->map : nullptr, services_.renderer,
                      edited.camera, edited.tone, frame.framebuffer.x, frame.framebuffer.y);
    save_.message = saved.ok() ? "saved " + save_.path : saved.message();
    save_.message_is_error = !saved.ok();
    message_.set(save_.message, !saved.ok());
  }
}

void ViewMode::probeLoaded(const ProbeDisplay::Finished& done) {
  if (!done.probe) {
    open_.message = done.error;
    open_.message_is_error = true;
    return;
  }
  char line[256];
  std::snprintf(line, sizeof line, "loaded %s in %.2f s",
                done.source.path.filename().string().c_str(), done.probe->seconds);
  open_.message = line;
  for (const std::string& note : done.probe->notes) open_.message += "; " + note;
  open_.message_is_error = false;
}

void ViewMode::showProbe(const DocumentState& doc) {
  if (doc.settings.probe.path.empty()) return;
  open_.path = doc.settings.probe.path.string();
  open_.mapping = doc.settings.probe;
}

void ViewMode::undone(const DocumentState& doc) {
  drag_.active = false;
  showProbe(doc);  // the open panel shows the mapping of the probe undo went back to
}

void ViewMode::documentReplaced(const DocumentState& doc) { showProbe(doc); }

}  // namespace relume
