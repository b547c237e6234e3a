#pragma once
// View mode: looking at the probe. Owns the view's own mouse and keyboard input (turn, zoom,
// the window's shortcuts, dropped files), the View panel (exposure, tone curve, field of view,
// the sharpened copy), the Open probe panel and "Save view as".
#include <chrono>
#include <filesystem>

#include "ui/mode.h"
#include "ui/view/open_panel.h"
#include "ui/view/save_view_panel.h"
#include "ui/view/view_input.h"

namespace relume {

class ViewMode final : public ModeController {
 public:
  /// The browsers start in `folder`.
  ViewMode(ModeServices services, const std::filesystem::path& folder);
  const char* name() const override { return "view"; }

  /// The open panel shows `path` (and its folder) with the default options: the probe the
  /// window was started with.
  ProbeSource showStartProbe(const std::string& path);

  void input(Frame& frame) override;
  void panels(Frame& frame) override;
  void probeLoaded(const ProbeDisplay::Finished& done) override;
  void undone(const DocumentState& doc) override;
  void documentReplaced(const DocumentState& doc) override;
  bool busy() const override { return drag_.active; }

 private:
  using Clock = std::chrono::steady_clock;
  void showProbe(const DocumentState& doc);

  ModeServices services_;
  ViewDrag drag_;
  OpenPanelState open_;
  SaveViewState save_;
  Clock::time_point last_scroll_ = Clock::now() - std::chrono::seconds(10);
  Clock::time_point last_key_edit_ = last_scroll_;
};

}  // namespace relume
