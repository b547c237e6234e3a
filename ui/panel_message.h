#pragma once
// A panel's last message (an error in red, a note in green), wrapped to the panel's width.
#include <string>

namespace relume {

void DrawPanelMessage(const std::string& message, bool is_error);

}  // namespace relume
