#pragma once
// Probe photographs made from the bundled sample, for the tests of the probe source and of the
// paths that open it (header-only: the tests that include it link reconstruct/probe).
#include <filesystem>

#include <gtest/gtest.h>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/probe_mapping.h"
#include "support/test_support.h"

namespace relume::test {

/// The circle of writeBallPhoto's ball.
inline const BallCircle kBallPhotoCircle{{128.0f, 128.0f}, 110.0f};

/// A mirror-ball photograph of the sample (orthographic, 256 x 256, the ball kBallPhotoCircle)
/// written as dir/ball.exr.
inline std::filesystem::path writeBallPhoto(const std::filesystem::path& dir) {
  Expected<LoadedImage> sample = readImage(samplePath("probes/interior.exr"));
  EXPECT_TRUE(sample.ok()) << sample.error().message;
  ProbeGeometry ball;
  ball.mapping = ProbeMapping::kMirrorBallOrthographic;
  ball.width = ball.height = 256;
  ball.circle = kBallPhotoCircle;
  const std::filesystem::path path = dir / "ball.exr";
  EXPECT_TRUE(writeExr(path, latLongToProbe(sample->image, ball)).ok());
  return path;
}

}  // namespace relume::test
