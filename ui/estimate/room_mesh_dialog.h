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

/// Sub-folders (hidden ones skipped) then mesh files, each sorted by name. Errors name the
/// folder.
Expected<std::vector<FolderEntry>> listMeshFolder(const std::filesystem::path& folder);

struct RoomMeshDialogState {
  std::string path;  // the file to import
  std::filesystem::path folder;
  std::vector<FolderEntry> entries;
  std::string listing_error;
  bool stale = true;  // re-list on the next draw
  double metres_per_unit = 1.0;
  bool flip_faces = false;
  bool focus_path = false;
  std::string message;  // the last import's error (or note)
  bool message_is_error = false;

  /// Shows `new_folder` (normalised, absolute) on the next draw.
  void enter(const std::filesystem::path& new_folder);
};

/// Returns true when the user confirmed (Enter, a double-click or the button) with state.path.
bool DrawRoomMeshDialog(bool* open, RoomMeshDialogState& state);

}  // namespace relume
