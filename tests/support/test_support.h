#pragma once
// Shared test helpers: fixture paths, a per-test output folder, and image comparison that
// writes the actual, expected and difference images when it fails (STYLE.md "Tests").
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "reconstruct/base/image.h"

namespace relume::test {

std::filesystem::path fixturePath(const std::string& relative);  // tests/fixtures/...
std::filesystem::path samplePath(const std::string& relative);   // samples/...
/// A fresh, empty folder under the build's test-output/ for this test (named suite.test).
std::filesystem::path outputDir();

/// Prints a measured figure ("[ measured ] name = value") and records it in the test XML, so the
/// docs can quote what a test measured.
void reportMeasured(const std::string& name, double value);

/// Writes `bytes` to `path` as they are (for hand-made and damaged files).
void writeBytes(const std::filesystem::path& path, const std::string& bytes);
/// The whole file as bytes ("" when it cannot be read).
std::string readBytes(const std::filesystem::path& path);

struct ImageDifference {
  double rmse = 0.0;           // root mean square over all channels
  double max_abs = 0.0;        // largest per-channel absolute difference
  double mean_relative = 0.0;  // mean |a-b| / max(|b|, floor) per channel
};
ImageDifference compareImages(const Image& actual, const Image& expected,
                              float relative_floor = 1e-3f);

/// Passes when the mean relative difference is at most `mean_relative_tolerance` and no pixel
/// differs by more than `max_abs_tolerance`; on failure writes actual.exr, expected.exr and
/// difference.exr (and .png previews) under outputDir()/name and says where.
::testing::AssertionResult imagesNear(const Image& actual, const Image& expected,
                                      double mean_relative_tolerance, double max_abs_tolerance,
                                      const std::string& name);

}  // namespace relume::test
