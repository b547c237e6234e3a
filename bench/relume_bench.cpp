// relume_bench [--quick] [--only convert|viewer|calibration|radiometry|augment]
//              [--out docs/benchmarks.md]
// Runs the benchmarks and writes their tables into docs/benchmarks.md and plots into
// docs/images/. Every figure stands beside a peer's run from the same invocation.
#include <cstdlib>
#include <iostream>
#include <string>

#include "bench_report.h"
#include "benchmarks.h"

int main(int argc, char** argv) {
  relume::bench::BenchContext context;
  context.source_dir = RELUME_SOURCE_DIR;
  std::filesystem::path out = context.source_dir / "docs" / "benchmarks.md";
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick") {
      context.quick = true;
    } else if (arg == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else if (arg == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else {
      std::cerr << "usage: relume_bench [--quick] [--only convert|viewer|calibration|radiometry|augment] "
                   "[--out FILE.md]\n";
      return 2;
    }
  }
  if (!only.empty() && only != "convert" && only != "viewer" && only != "calibration" &&
      only != "radiometry" && only != "augment") {
    std::cerr << "relume_bench: unknown benchmark '" << only
              << "' (choices: convert, viewer, calibration, radiometry, augment)\n";
    return 2;
  }
  context.work_dir = std::filesystem::temp_directory_path() / "relume-bench";
  std::filesystem::create_directories(context.work_dir);
  try {
    if (only.empty() || only == "convert") {
      const std::string md = relume::bench::benchConvert(context);
      std::cout << md << "\n";
      relume::bench::updateMarkdownSection(out, "convert", md);
    }
    if (only.empty() || only == "viewer") {
      const std::string md = relume::bench::benchViewer(context);
      std::cout << md << "\n";
      relume::bench::updateMarkdownSection(out, "viewer", md);
    }
    if (only.empty() || only == "calibration") {
      const std::string md = relume::bench::benchCalibration(context);
      std::cout << md << "\n";
      relume::bench::updateMarkdownSection(out, "calibration", md);
    }
    if (only.empty() || only == "radiometry") {
      const std::string md = relume::bench::benchRadiometry(context);
      std::cout << md << "\n";
      relume::bench::updateMarkdownSection(out, "radiometry", md);
    }
    if (only.empty() || only == "augment") {
      const std::string md = relume::bench::benchAugment(context);
      std::cout << md << "\n";
      relume::bench::updateMarkdownSection(out, "augment", md);
    }
  } catch (const std::exception& e) {
    std::cerr << "relume_bench: " << e.what() << "\n";
    return 1;
  }
  std::cout << "wrote " << out.string() << "\n";
  return 0;
}
