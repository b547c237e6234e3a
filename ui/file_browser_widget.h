#pragma once
// A file browser in a panel or dialog (the open panel, Import room mesh, Open/Save project): the
// folder, "[..] up", its sub-folders (double-click enters) and the files it takes (a click picks
// one into the path field, a double-click confirms it).
#include <string>

#include "ui/file_browser.h"

namespace relume {

/// Draws `browser` in a child region `height` pixels high; a picked file's full path goes into
/// `path`. True when a file was double-clicked (confirm `path`).
bool DrawFileBrowser(const char* id, FileBrowserState& browser, std::string& path, float height);

}  // namespace relume
