#include "bench_report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "reconstruct/base/file_io.h"
#include "reconstruct/io/hdr_io.h"

namespace relume::bench {

double medianSeconds(const std::function<void()>& work, int repeats, bool warm_up) {
  if (warm_up) work();
  std::vector<double> times;
  for (int i = 0; i < std::max(1, repeats); ++i) {
    const auto start = std::chrono::steady_clock::now();
    work();
    times.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

std::string Table::markdown() const {
  std::ostringstream out;
  auto row = [&](const std::vector<std::string>& cells) {
    out << "|";
    for (const std::string& c : cells) out << " " << c << " |";
    out << "\n";
  };
  row(header_);
  out << "|";
  for (size_t i = 0; i < header_.size(); ++i) out << " --- |";
  out << "\n";
  for (const auto& r : rows_) row(r);
  return out.str();
}

std::string format(double value, int precision) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << value;
  return out.str();
}

void writeTimeErrorPlot(const std::filesystem::path& png, const std::string& title,
                        const std::string& error_label, const std::vector<Series>& series) {
  const int width = 720, height = 480, left = 80, right = 200, top = 40, bottom = 60;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double tmin = INFINITY, tmax = 0, emin = INFINITY, emax = 0;
  for (const Series& s : series) {
    for (double t : s.seconds) tmin = std::min(tmin, t), tmax = std::max(tmax, t);
    for (double e : s.errors) emin = std::min(emin, e), emax = std::max(emax, e);
  }
  if (!(tmax > 0) || !(emax > 0)) return;
  const double lt0 = std::floor(std::log10(tmin)), lt1 = std::ceil(std::log10(tmax) + 1e-9);
  const double le0 = std::log10(emin) - 0.1, le1 = std::log10(emax) + 0.1;
  auto px = [&](double t, double e) {
    const double x =
        left + (std::log10(t) - lt0) / std::max(lt1 - lt0, 1e-9) * (width - left - right);
    const double y = height - bottom -
                     (std::log10(e) - le0) / std::max(le1 - le0, 1e-9) * (height - top - bottom);
    return cv::Point(static_cast<int>(x), static_cast<int>(y));
  };
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200);
  cv::rectangle(img, {left, top}, {width - right, height - bottom}, black, 1);
  for (double lt = lt0; lt <= lt1 + 1e-9; lt += 1) {
    const cv::Point p = px(std::pow(10.0, lt), std::pow(10.0, le0));
    cv::line(img, {p.x, top}, {p.x, height - bottom}, grey, 1);
    std::ostringstream label;
    label << std::pow(10.0, lt) << " s";
    cv::putText(img, label.str(), {p.x - 20, height - bottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                black);
  }
  for (int i = 0; i <= 4; ++i) {
    const double le = le0 + (le1 - le0) * i / 4.0;
    const cv::Point p = px(std::pow(10.0, lt0), std::pow(10.0, le));
    std::ostringstream label;
    label << std::setprecision(2) << std::pow(10.0, le);
    cv::putText(img, label.str(), {5, p.y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
  }
  cv::putText(img, title, {left, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.55, black);
  cv::putText(img, "time (log)", {width / 2 - 60, height - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              black);
  cv::putText(img, error_label + " (log)", {5, top - 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
  const cv::Scalar colours[] = {{200, 80, 20}, {20, 20, 200}, {20, 150, 20}, {150, 20, 150}};
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const cv::Scalar c = colours[k % 4];
    for (size_t i = 0; i < s.seconds.size(); ++i) {
      const cv::Point p = px(s.seconds[i], s.errors[i]);
      cv::circle(img, p, 4, c, cv::FILLED, cv::LINE_AA);
      if (i > 0) cv::line(img, px(s.seconds[i - 1], s.errors[i - 1]), p, c, 1, cv::LINE_AA);
    }
    const int ly = top + 20 + 20 * static_cast<int>(k);
    cv::circle(img, {width - right + 15, ly - 4}, 4, c, cv::FILLED);
    cv::putText(img, s.name, {width - right + 25, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
  }
  std::filesystem::create_directories(png.parent_path());
  cv::imwrite(png.string(), img);
}

void updateMarkdownSection(const std::filesystem::path& markdown, const std::string& name,
                           const std::string& body) {
  std::string text;
  if (std::ifstream in(markdown); in) {
    std::stringstream buffer;
    buffer << in.rdbuf();
    text = buffer.str();
  }
  const std::string open = "<!-- bench:" + name + " -->", close = "<!-- /bench:" + name + " -->";
  const std::string block = open + "\n" + body + close;
  const size_t a = text.find(open), b = text.find(close);
  if (a != std::string::npos && b != std::string::npos && b > a) {
    text.replace(a, b + close.size() - a, block);
  } else {
    text += "\n" + block + "\n";
  }
  const Status status = writeFileAtomically(markdown, text);
  if (!status) throw std::runtime_error(status.message());
}

}  // namespace relume::bench
