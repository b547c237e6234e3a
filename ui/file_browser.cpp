#include "ui/file_browser.h"

#include <algorithm>
#include <cctype>
#include <system_error>

namespace relume {

std::string lowercaseExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool isSupportedImage(const std::filesystem::path& path) {
  const std::string ext = lowercaseExtension(path);
  return ext == ".exr" || ext == ".hdr" || ext == ".pfm" || ext == ".png" || ext == ".jpg" ||
         ext == ".jpeg";
}

Expected<std::vector<FolderEntry>> listFolder(const std::filesystem::path& folder,
                                              bool (*accept)(const std::filesystem::path&)) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    return Error{folder.string() + ": not a folder" + (ec ? " (" + ec.message() + ")" : "")};
  }
  std::vector<FolderEntry> folders, files;
  std::filesystem::directory_iterator it(
      folder, std::filesystem::directory_options::skip_permission_denied, ec);
  if (ec) return Error{folder.string() + ": cannot list (" + ec.message() + ")"};
  for (; it != std::filesystem::directory_iterator(); it.increment(ec)) {
    if (ec) return Error{folder.string() + ": cannot list (" + ec.message() + ")"};
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code type_ec;
    if (it->is_directory(type_ec)) {
      folders.push_back({name, true});
    } else if (accept(it->path())) {
      files.push_back({name, false});
    }
  }
  auto by_name = [](const FolderEntry& a, const FolderEntry& b) { return a.name < b.name; };
  std::sort(folders.begin(), folders.end(), by_name);
  std::sort(files.begin(), files.end(), by_name);
  folders.insert(folders.end(), files.begin(), files.end());
  return folders;
}

std::filesystem::path normalisedFolder(const std::filesystem::path& folder) {
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(folder, ec);
  std::filesystem::path normal = (ec ? folder : absolute).lexically_normal();
  // "a/b/" normalises to "a/b/": drop the empty last element so parent_path() goes up.
  if (normal.has_relative_path() && !normal.has_filename()) normal = normal.parent_path();
  return normal;
}

bool isProjectFile(const std::filesystem::path& path) {
  return lowercaseExtension(path) == ".json";
}

void FileBrowserState::enter(const std::filesystem::path& new_folder) {
  folder = normalisedFolder(new_folder);
  stale = true;
}

void FileBrowserState::refresh() {
  if (!stale) return;
  stale = false;
  Expected<std::vector<FolderEntry>> listed = listFolder(folder, accept);
  if (listed) {
    entries = std::move(listed.value());
    error.clear();
  } else {
    entries.clear();
    error = listed.error().message;
  }
}

}  // namespace relume
