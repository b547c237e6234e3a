#pragma once
// Runs `relume ARGS...` in-process through cli::runCommand, or as the real executable,
// capturing what it prints (for the tests of app/; header-only, since only the tests that link
// app/ include it).
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/cli.h"
#include "support/test_support.h"

namespace relume::test {

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline RunResult runCli(const std::vector<std::string>& args) {
  RunResult r;
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  r.code = cli::runCommand(args);
  r.out = ::testing::internal::GetCapturedStdout();
  r.err = ::testing::internal::GetCapturedStderr();
  return r;
}

/// Runs the real executable (RELUME_BINARY, defined for every test), its output into
/// stdout.txt and stderr.txt under `dir`.
inline RunResult runBinary(const std::vector<std::string>& args, const std::filesystem::path& dir) {
  std::string command = std::string("'") + RELUME_BINARY + "'";
  for (const std::string& a : args) command += " '" + a + "'";
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  command += " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = readBytes(out);
  r.err = readBytes(err);
  return r;
}

}  // namespace relume::test
