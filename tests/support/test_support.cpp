#include "support/test_support.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include <glm/common.hpp>

#include "reconstruct/io/hdr_io.h"

namespace relume::test {

std::filesystem::path fixturePath(const std::string& relative) {
  return std::filesystem::path(RELUME_FIXTURES) / relative;
}

std::filesystem::path samplePath(const std::string& relative) {
  return std::filesystem::path(RELUME_SAMPLES) / relative;
}

std::filesystem::path outputDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
  std::replace(name.begin(), name.end(), '/', '_');
  const std::filesystem::path dir = std::filesystem::path(RELUME_TEST_OUTPUT) / name;
  // Emptied once per test, so that several failing comparisons in one test all keep their images.
  static std::string emptied_for;
  if (emptied_for != name) {
    std::filesystem::remove_all(dir);
    emptied_for = name;
  }
  std::filesystem::create_directories(dir);
  return dir;
}

void reportMeasured(const std::string& name, double value) {
  ::testing::Test::RecordProperty(name, std::to_string(value));
  std::printf("[ measured ] %s = %.4g\n", name.c_str(), value);
}

void writeBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string readBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

ImageDifference compareImages(const Image& actual, const Image& expected, float relative_floor) {
  ImageDifference d;
  if (actual.width != expected.width || actual.height != expected.height) {
    d.rmse = d.max_abs = d.mean_relative = INFINITY;
    return d;
  }
  double sq = 0.0, rel = 0.0;
  const size_t n = actual.pixels.size();
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      const double a = actual.pixels[i][c], b = expected.pixels[i][c];
      const double diff = std::abs(a - b);
      sq += diff * diff;
      d.max_abs = std::max(d.max_abs, diff);
      rel += diff / std::max(std::abs(b), static_cast<double>(relative_floor));
    }
  }
  const double count = std::max<double>(1.0, 3.0 * static_cast<double>(n));
  d.rmse = std::sqrt(sq / count);
  d.mean_relative = rel / count;
  return d;
}

::testing::AssertionResult imagesNear(const Image& actual, const Image& expected,
                                      double mean_relative_tolerance, double max_abs_tolerance,
                                      const std::string& name) {
  const ImageDifference d = compareImages(actual, expected);
  if (d.mean_relative <= mean_relative_tolerance && d.max_abs <= max_abs_tolerance) {
    return ::testing::AssertionSuccess()
           << name << ": mean relative " << d.mean_relative << ", max abs " << d.max_abs;
  }
  std::ostringstream out;
  out << name << ": mean relative difference " << d.mean_relative << " (tolerance "
      << mean_relative_tolerance << "), max abs " << d.max_abs << " (tolerance "
      << max_abs_tolerance << "), rmse " << d.rmse;
  if (actual.width == expected.width && actual.height == expected.height) {
    const std::filesystem::path dir = outputDir() / name;
    std::filesystem::create_directories(dir);
    Image diff(actual.width, actual.height);
    for (size_t i = 0; i < diff.pixels.size(); ++i) {
      diff.pixels[i] = glm::abs(actual.pixels[i] - expected.pixels[i]);
    }
    (void)writeExr(dir / "actual.exr", actual);
    (void)writeExr(dir / "expected.exr", expected);
    (void)writeExr(dir / "difference.exr", diff);
    (void)writePng(dir / "actual.png", actual);
    (void)writePng(dir / "expected.png", expected);
    (void)writePng(dir / "difference.png", diff);
    out << "; wrote actual, expected and difference images to " << dir.string();
  } else {
    out << "; sizes differ: " << actual.width << "x" << actual.height << " vs " << expected.width
        << "x" << expected.height;
  }
  return ::testing::AssertionFailure() << out.str();
}

}  // namespace relume::test
