#pragma once
// Frame times, milliseconds: the mean of the recent ones (for the status bar) and a summary of
// all of them (logged when the window closes).
#include <algorithm>
#include <cstdio>
#include <deque>
#include <string>
#include <vector>

namespace relume {

class FrameTimer {
 public:
  void add(double ms) {
    all_.push_back(ms);
    recent_.push_back(ms);
    if (recent_.size() > 30) recent_.pop_front();
  }
  double recentMs() const {
    if (recent_.empty()) return 0.0;
    double sum = 0.0;
    for (double ms : recent_) sum += ms;
    return sum / static_cast<double>(recent_.size());
  }
  /// "N frames, mean M ms, median D ms, p95 P ms".
  std::string summary() const {
    if (all_.empty()) return "no frames";
    std::vector<double> sorted = all_;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0.0;
    for (double ms : sorted) sum += ms;
    const double mean = sum / static_cast<double>(sorted.size());
    const double median = sorted[sorted.size() / 2];
    const double p95 = sorted[std::min(sorted.size() - 1, sorted.size() * 95 / 100)];
    char buf[160];
    std::snprintf(buf, sizeof buf, "%zu frames, mean %.2f ms, median %.2f ms, p95 %.2f ms",
                  sorted.size(), mean, median, p95);
    return buf;
  }

 private:
  std::vector<double> all_;
  std::deque<double> recent_;
};

}  // namespace relume
