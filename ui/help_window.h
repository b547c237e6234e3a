#pragma once
// Help > Getting started, Keyboard and mouse, About: a window with the first steps (open a
// probe, model the room, estimate, save the project), every shortcut, and where the user guide
// is. F1 opens it.
namespace relume {

enum class HelpPage { kGettingStarted, kKeys, kAbout };
inline constexpr int kHelpPageCount = 3;

struct HelpState {
  bool open = false;
  HelpPage page = HelpPage::kGettingStarted;
  bool select = false;  // bring `page`'s tab forward on the next draw (a menu choice)

  /// Opens the window on `page`.
  void show(HelpPage shown) {
    open = true;
    page = shown;
    select = true;
  }
};

/// The title of `page`, as the Help menu lists it.
const char* helpPageTitle(HelpPage page);

void DrawHelpWindow(HelpState& state);

}  // namespace relume
