#pragma once
#include <filesystem>
#include <string>

namespace relume::bench {

struct BenchContext {
  std::filesystem::path source_dir;  // the repository (samples/, docs/)
  std::filesystem::path work_dir;    // scratch files
  bool quick = false;                // fewer repeats, for a smoke run
};

/// Mirror ball 1024^2 -> lat-long 2048x1024, Relume against pfspanoramic; returns markdown.
std::string benchConvert(const BenchContext& context);
/// Panorama viewer frames per second at 1280x720 (headless GL) against the CPU reference.
std::string benchViewer(const BenchContext& context);
/// Room calibration: rotation (and room dimension) error against pick noise and lines per axis,
/// and solve time, Relume against fSpy's two-lines-per-vanishing-point method.
std::string benchCalibration(const BenchContext& context);
/// Radiometry of the Blender test room: reflectance error and time against patch size, rays per
/// patch and hole-filling iterations, Relume against the paper's method; the irradiance volume's
/// time against its error; the paper's Table 1 beside ours.
std::string benchRadiometry(const BenchContext& context);
/// Render mode: frame time against shadow and object error for 1..64 lights, fast and accurate,
/// at 400x400 and 1280x720, beside Cycles' time to the same error (samples swept in the run).
std::string benchAugment(const BenchContext& context);

}  // namespace relume::bench
