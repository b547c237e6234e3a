#include "reconstruct/base/file_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <system_error>

namespace relume {

Status writeFileAtomically(const std::filesystem::path& path, const std::string& bytes) {
  const std::string file = path.string();
  if (path.empty() || !path.has_filename())
    return Error{"cannot write '" + file + "': no file name"};
  const std::filesystem::path folder = path.parent_path();
  std::error_code ec;
  if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
    return Error{"cannot write '" + file + "': folder '" + folder.string() + "' does not exist"};
  }

  // A unique temporary name beside the target, so the rename stays within one file system.
  std::random_device random;
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, ".tmp-%d-%08x", static_cast<int>(::getpid()), random());
  const std::filesystem::path temp = path.string() + suffix;

  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    return Error{"cannot write '" + file + "': " + std::strerror(errno)};
  }
  auto fail = [&](const std::string& what) -> Status {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return Error{"cannot write '" + file + "': " + what};
  };
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string what = std::strerror(errno);
      ::close(fd);
      return fail(what);
    }
    written += static_cast<size_t>(n);
  }
  // fsync before the rename so a crash never leaves a renamed but empty file.
  if (::fsync(fd) != 0) {
    const std::string what = std::strerror(errno);
    ::close(fd);
    return fail(what);
  }
  if (::close(fd) != 0) return fail(std::strerror(errno));
  std::filesystem::rename(temp, path, ec);
  if (ec) return fail("cannot rename the temporary file into place: " + ec.message());
  return Status::success();
}

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace relume
