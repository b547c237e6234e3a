#pragma once
// A window mode (view, estimate, modelling, render): a controller that owns its state, its
// background jobs and its messages, and draws its panels and overlays for one frame. The loop
// (ui/viewer.cpp) only orders the controllers, routes the frame's input to them, keeps the one
// undo document and the project session, and shows every mode's messages in one place.
//
// A frame, in the order the loop calls the phases on every mode (the modes in their order):
//   input    the view's and the tools' own input (outside ImGui windows), finished jobs;
//   panels   the mode's panels and dialogs, after the main menu (whose actions it sees);
//            both phases edit `Frame::edited`: the loop makes one undo step of the difference;
//   update   derived state from the committed document (a re-solve, what went stale);
//   overlay  shapes over the photograph, under the panels (in mode order: later on top);
//   finish   after the frame is on screen (its CPU time).
// Adding a mode is one folder (ui/<mode>/) with its controller, and one line in the loop.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "reconstruct/probe/probe_source.h"
#include "render/panorama_renderer.h"
#include "ui/dock_layout.h"
#include "ui/main_menu.h"
#include "ui/modelling_document.h"
#include "ui/project_session.h"
#include "ui/view/probe_display.h"
#include "ui/view/view_input.h"
#include "ui/window_input.h"

struct ImDrawList;

namespace relume {

class PanoramaRenderer;
struct EstimateResult;  // ui/estimate/estimate_state.h
struct Frame;

/// The session log on stdout ("relume: loaded interior.exr", "relume: estimate: done ..."), one
/// flushed line per event, which scripts and the window tests follow; errors also go to stderr.
/// With test hooks on (RELUME_TEST_HOOKS=1 in the environment), widgets' screen places are
/// logged too ("menu: Estimate button at X,Y"), each when it changes, so tests can click them.
class EventLog {
 public:
  explicit EventLog(bool test_hooks = false) : test_hooks_(test_hooks) {}
  void line(const std::string& text) const;
  void error(const std::string& text) const;  // to stderr only
  /// A test hook: "WHAT" (a widget's place, "NAME at X,Y") when it differs from the last one
  /// logged under `key`. Nothing without test hooks.
  void place(const std::string& key, const std::string& what);
  bool testHooks() const { return test_hooks_; }

 private:
  bool test_hooks_ = false;
  std::map<std::string, std::string> placed_;
};

/// A mode's message for the status bar's message line: the newest of all modes' is shown.
class MessageLine {
 public:
  void set(std::string text, bool is_error);
  void clear() { text_.clear(); }
  const std::string& text() const { return text_; }
  bool error() const { return error_; }
  /// When it was set (a count shared by every MessageLine), 0 for never.
  uint64_t stamp() const { return stamp_; }

 private:
  std::string text_;
  bool error_ = false;
  uint64_t stamp_ = 0;
  static std::atomic<uint64_t> next_stamp_;
};

/// What lives as long as the window, shared by every mode.
struct ModeServices {
  ProbeDisplay& display;             // the probe on screen and its jobs
  const PanoramaRenderer& renderer;  // for the loupe's and "Save view as"'s draws
  const ProjectSession& session;     // the project (the loop owns it)
  EventLog& log;
  PanelVisibility& visible;  // which panels are shown (the View menu edits it)
};

/// What the modes tell each other (the loop keeps it across frames): set by one, read by others.
struct ModeShared {
  bool left_drag_is_tool = false;  // a modelling tool is active: the left button is the tool's
  /// Render mode's: an object is armed, dragged or under the pointer (the left button is its).
  bool left_drag_is_render = false;
  /// Render mode's: whether a left press at this window pixel is its own (an object or a handle
  /// there, or a drop armed), asked by the view's input in the same frame, so that a slow frame
  /// does not give the view a press meant for an object. Null: none.
  std::function<bool(const Frame&, glm::vec2)> left_press_claimed;
  int tool = 0;           // the active tool (Tool as int) for the menu's check marks
  bool wireframe = true;  // draw the model and the imported mesh's edges
  /// The Render panel is shown: its plain keys (B before/after, Delete) are not the modelling
  /// tools', and the estimate's patches and the mesh's edges are not drawn over the objects.
  bool render_shown = false;
  /// The last estimate (set by estimate mode; null: none, or another project's): render mode
  /// builds its render scene from it.
  std::shared_ptr<const EstimateResult> estimate;
};

/// One frame as the modes see it.
struct Frame {
  Frame(const std::vector<InputEvent>& frame_events, const std::vector<std::string>& frame_drops,
        InputCapture frame_capture, glm::ivec2 window_size, glm::ivec2 framebuffer_size,
        const MenuActions& frame_menu, const DocumentState& committed, DocumentState& edits,
        ModeShared& modes_shared, DockLayout& docked)
      : events(frame_events),
        drops(frame_drops),
        capture(frame_capture),
        window(window_size),
        framebuffer(framebuffer_size),
        menu(frame_menu),
        doc(committed),
        edited(edits),
        shared(modes_shared),
        dock(docked) {}

  const std::vector<InputEvent>& events;
  const std::vector<std::string>& drops;  // files dropped on the window this frame
  InputCapture capture;
  glm::ivec2 window;         // window size (input and overlays are in window pixels)
  glm::ivec2 framebuffer;    // for "Save view as"
  const MenuActions& menu;   // this frame's main menu actions (in panels and later)
  const DocumentState& doc;  // the committed document
  DocumentState& edited;     // this frame's edits: the difference becomes one undo step
  ModeShared& shared;
  DockLayout& dock;  // where the panels go (PlaceDocked before a panel's Begin)

  // What the modes ask of the loop.
  std::string merge_key;        // the undo step's merge key (the last mode that sets one wins)
  bool gesture_active = false;  // an edit in progress (a drag): keep merging into one step
  std::optional<ProbeSource> open_probe;  // open this probe (asked first inside a project)
  bool undo = false, redo = false, quit = false, screenshot = false;
  bool save = false, save_as = false, save_view = false;  // the keyboard's save shortcuts
  /// Drawn over the photograph (render mode's objects and shadows, of the framebuffer's size;
  /// empty: the photograph alone). Valid until the next frame's update.
  ViewLayers layers;
};

class ModeController {
 public:
  virtual ~ModeController() = default;
  virtual const char* name() const = 0;

  virtual void input(Frame& /*frame*/) {}
  virtual void panels(Frame& /*frame*/) {}
  virtual void update(Frame& /*frame*/) {}
  virtual void overlay(Frame& /*frame*/, ImDrawList* /*background*/) {}
  virtual void finish(double /*frame_ms*/) {}

  /// A probe load finished (the loop has made it the document's when it succeeded).
  virtual void probeLoaded(const ProbeDisplay::Finished& /*done*/) {}
  /// Undo or redo replaced the document with `doc`: drop gestures, fix selections.
  virtual void undone(const DocumentState& /*doc*/) {}
  /// Another project (new or opened): what was derived from the old one is not this one's.
  virtual void documentReplaced(const DocumentState& /*doc*/) {}

  /// Work is running (keeps frames coming while nothing else moves).
  virtual bool busy() const { return false; }
  /// The status bar's mode field ("Line X"), "" for none.
  virtual std::string statusField() const { return {}; }
  const MessageLine& message() const { return message_; }

  /// Stops the mode's jobs (joins their threads) before the window goes.
  virtual void stop() {}
  /// What the mode logs when the window closes (its timings).
  virtual void report(EventLog& /*log*/) const {}

 protected:
  MessageLine message_;
};

}  // namespace relume
