#pragma once
// A panel's last message (an error in red, a note in green), wrapped to the panel's width.
#include <string>

namespace relume {

void DrawPanelMessage(const std::string& message, bool is_error);

/// SameLine() when an item `width` wide still fits on this line, so that a row of buttons
/// flows onto the next line in a narrow panel instead of running off it.
void SameLineIfFits(float width);

/// A tooltip (wrapped to a readable width) for the last item while it is hovered.
void ItemTooltip(const char* text);

}  // namespace relume
