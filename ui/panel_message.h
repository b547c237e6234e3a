#pragma once
// A panel's last message (an error in red, a note in green), wrapped to the panel's width.
#include <string>

namespace relume {

void DrawPanelMessage(const std::string& message, bool is_error);

/// SameLine() when an item `width` wide still fits on this line, so that a row of buttons
/// flows onto the next line in a narrow panel instead of running off it.
void SameLineIfFits(float width);

/// No text wrapping while it lives: around a table, so that a number too wide for its cell is
/// clipped there instead of broken into a column of digits (panels wrap their texts).
class NoTextWrap {
 public:
  NoTextWrap();
  ~NoTextWrap();
  NoTextWrap(const NoTextWrap&) = delete;
  NoTextWrap& operator=(const NoTextWrap&) = delete;
};

/// A tooltip (wrapped to a readable width) for the last item while it is hovered.
void ItemTooltip(const char* text);

}  // namespace relume
