#pragma once
// File > Import room mesh...: a path field, a small browser of folders and OBJ/PLY files, the
// file's units and a face flip. The viewer reads the file (reconstruct/model/mesh_import.h) when
// the user confirms and makes it the document's room mesh (one undo step); errors come back here.
#include <filesystem>
#include <string>
#include <vector>

#include "reconstruct/base/result.h"
#include "ui/file_browser.h"

namespace relume {

/// True for the room mesh files Relume imports: .obj and .ply (any case).
bool isSupportedMesh(const std::filesystem::path& path);

struct RoomMeshDialogState {
  RoomMeshDialogState() { browser.accept = isSupportedMesh; }
  std::string path;  // the file to import
  FileBrowserState browser;
  double metres_per_unit = 1.0;
  bool flip_faces = false;
  bool focus_path = false;
  std::string message;  // the last import's error (or note)
  bool message_is_error = false;
};

/// Returns true when the user confirmed (Enter, a double-click or the button) with state.path.
bool DrawRoomMeshDialog(bool* open, RoomMeshDialogState& state);

}  // namespace relume
