#pragma once
// Small helpers for benchmarks: robust timing, markdown tables and time-vs-error plots.
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace relume::bench {

/// Median wall time in seconds of `repeats` runs of `work` (after one warm-up run when `warm_up`).
double medianSeconds(const std::function<void()>& work, int repeats, bool warm_up = true);

/// A markdown table built row by row.
class Table {
 public:
  explicit Table(std::vector<std::string> header) : header_(std::move(header)) {}
  void addRow(std::vector<std::string> cells) { rows_.push_back(std::move(cells)); }
  std::string markdown() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

std::string format(double value, int precision);

/// One series of a time-vs-error plot.
struct Series {
  std::string name;
  std::vector<double> seconds;
  std::vector<double> errors;
};
/// Writes a log-log scatter/line plot of error against time as PNG.
void writeTimeErrorPlot(const std::filesystem::path& png, const std::string& title,
                        const std::string& error_label, const std::vector<Series>& series);

/// Replaces the text between `<!-- bench:NAME -->` and `<!-- /bench:NAME -->` in the markdown
/// file (appending the section if it is not there yet); written atomically.
void updateMarkdownSection(const std::filesystem::path& markdown, const std::string& name,
                           const std::string& body);

}  // namespace relume::bench
