#pragma once
// The file browsers' data side (the open panel's images, the room mesh dialog's meshes, the
// project dialog's projects): list a folder's sub-folders and the files a browser takes.
// file_browser_widget.h draws one.
#include <filesystem>
#include <string>
#include <vector>

#include "reconstruct/base/result.h"

namespace relume {

/// The path's extension in lower case, with its dot (".exr"); empty when it has none.
std::string lowercaseExtension(const std::filesystem::path& path);

/// True for the extensions the viewer opens: .exr .hdr .pfm .png .jpg .jpeg (any case).
bool isSupportedImage(const std::filesystem::path& path);

struct FolderEntry {
  std::string name;  // file name only
  bool is_folder = false;
  bool operator==(const FolderEntry&) const = default;
};

/// Sub-folders (hidden ones skipped) then the files `accept` takes, each sorted by name. Errors
/// name the folder (missing, not a folder, no permission).
Expected<std::vector<FolderEntry>> listFolder(const std::filesystem::path& folder,
                                              bool (*accept)(const std::filesystem::path&));

/// listFolder with the supported images.
inline Expected<std::vector<FolderEntry>> listFolder(const std::filesystem::path& folder) {
  return listFolder(folder, isSupportedImage);
}

/// `folder` made absolute (as given when that fails) and normalised, without a trailing
/// separator, so that parent_path() goes up one folder.
std::filesystem::path normalisedFolder(const std::filesystem::path& folder);

/// True for project files: .json (a ".relume.json" project, or its autosave), any case.
bool isProjectFile(const std::filesystem::path& path);

/// State of a browser widget: the folder shown and its (cached) listing.
struct FileBrowserState {
  /// The files it lists (besides sub-folders).
  bool (*accept)(const std::filesystem::path&) = isSupportedImage;
  std::filesystem::path folder;
  std::vector<FolderEntry> entries;
  std::string error;  // listing error, shown instead of the entries
  bool stale = true;  // re-list on the next draw

  /// Changes folder (normalised, absolute) and marks the listing stale.
  void enter(const std::filesystem::path& new_folder);
  void up() { enter(folder.parent_path()); }
  /// Re-lists when stale.
  void refresh();
};

}  // namespace relume
