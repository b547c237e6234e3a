#pragma once
// Runs `relume ARGS...` in-process through cli::runCommand, capturing what it prints (for the
// tests of app/; header-only, since only the tests that link app/ include it).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/cli.h"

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

}  // namespace relume::test
