// Room calibration: accuracy against pick noise and the number of lines per axis, and solve time.
// Relume's calibrate() (robust vanishing directions on the sphere, weighted Procrustes) and its
// global solveRoom() (when built) against the method fSpy uses, in the same run on the same
// picks: exactly two lines per vanishing point, each vanishing point the intersection of its two
// lines, the third axis from orthogonality.
//
// Ground truth: seeded random box rooms (3-6.5 m wide and long, 2.4-3 m high) with a probe at a
// random place (at least 0.6 m from every wall, 1-1.7 m above the floor) and a random rotation
// (yaw +-40 deg, tilt up to 5 deg). Lines are what a user draws from the probe: segments of 20-40
// degrees on the room's edges (floor-wall, ceiling-wall, corners), then on features parallel to
// them (door and window frames, skirting, shelves). Noise: Gaussian on each end direction, per
// tangent axis, stated in pixels of a 1000-pixel 60-degree view (1 px = 0.06 deg).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_report.h"
#include "benchmarks.h"
#include "reconstruct/model/calibration.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/scene/project.h"
#include "reconstruct/scene/synthetic_room.h"

namespace relume::bench {
namespace {

using synthetic::kDeg;
using synthetic::rotationErrorDeg;
using synthetic::rotationX;
using synthetic::rotationY;
using synthetic::rotationZ;
constexpr int kMaxLinesPerAxis = 8;

/// A box room in world metres (origin on the floor below the probe) and the probe's pose.
struct Room {
  glm::dvec3 lo{0.0}, hi{0.0};  // lo.z = 0 (floor), hi.z = ceiling height
  double probe_height = 1.0;
  glm::dmat3 world_from_probe{1.0};
  glm::dvec3 centre() const { return {0.0, 0.0, probe_height}; }
};

Room randomRoom(std::mt19937& rng) {
  std::uniform_real_distribution<double> size(3.0, 6.5), height(2.4, 3.0), unit(0.0, 1.0),
      probe(1.0, 1.7), yaw(-40.0, 40.0), tilt(-5.0, 5.0);
  Room room;
  for (int k = 0; k < 2; ++k) {
    const double s = size(rng), margin = 0.6;
    const double lo = -(margin + unit(rng) * (s - 2 * margin));
    room.lo[k] = lo;
    room.hi[k] = lo + s;
  }
  room.lo.z = 0.0;
  room.hi.z = height(rng);
  room.probe_height = std::min(probe(rng), room.hi.z - 0.5);
  room.world_from_probe = rotationZ(yaw(rng)) * rotationX(tilt(rng)) * rotationY(tilt(rng));
  return room;
}

/// Noisy probe-frame directions from the room's probe centre (one seeded stream per picker).
synthetic::NoisyProbe makePicker(const Room& room, double noise_px, unsigned seed) {
  return synthetic::NoisyProbe(room.world_from_probe, room.centre(), noise_px, seed);
}

/// A 3D segment along one axis (world metres).
struct Edge3 {
  glm::dvec3 a, b;
  Axis axis;
};

/// Grows a segment of the infinite line through `mid` along axis k (clipped to [lo, hi] of that
/// axis) until it subtends `length_deg` from the probe centre, as a user drags along an edge.
Edge3 segmentAround(const Room& room, glm::dvec3 mid, int k, double length_deg) {
  glm::dvec3 a = mid, b = mid;
  const double step = 0.01;
  const glm::dvec3 c = room.centre();
  for (int i = 0; i < 2000; ++i) {
    const double angle =
        std::acos(std::clamp(glm::dot(glm::normalize(a - c), glm::normalize(b - c)), -1.0, 1.0)) /
        kDeg;
    if (angle >= length_deg) break;
    const bool can_a = a[k] - step >= room.lo[k], can_b = b[k] + step <= room.hi[k];
    if (!can_a && !can_b) break;
    if (can_a) a[k] -= step;
    if (can_b) b[k] += step;
  }
  return {a, b, static_cast<Axis>(k)};
}

/// Up to kMaxLinesPerAxis segments per axis: first the room's own edges, then features.
std::vector<Edge3> drawLines(const Room& room, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0), length(20.0, 40.0);
  std::vector<Edge3> edges;
  for (int k = 0; k < 3; ++k) {
    std::vector<int> order = {0, 1, 2, 3};
    std::shuffle(order.begin(), order.end(), rng);
    for (int i = 0; i < kMaxLinesPerAxis; ++i) {
      glm::dvec3 mid;
      const double t = 0.1 + 0.8 * unit(rng);  // where along the edge the user starts
      if (k < 2) {
        const int across = 1 - k;  // the wall is at lo or hi of `across`
        const int j = i < 4 ? order[i] : static_cast<int>(unit(rng) * 4) % 4;
        mid[across] = (j & 1) ? room.hi[across] : room.lo[across];
        // Room edges at floor or ceiling first; then features at random heights.
        mid.z = i < 4 ? ((j & 2) ? room.hi.z : 0.0) : (0.1 + 0.8 * unit(rng)) * room.hi.z;
        mid[k] = room.lo[k] + t * (room.hi[k] - room.lo[k]);
      } else {
        const int j = i < 4 ? order[i] : static_cast<int>(unit(rng) * 4) % 4;
        if (i < 4) {  // a corner of the room
          mid.x = (j & 1) ? room.hi.x : room.lo.x;
          mid.y = (j & 2) ? room.hi.y : room.lo.y;
        } else {  // a vertical feature on a wall (door jamb, window side)
          const int axis_of_wall = j & 1, side = j >> 1;
          mid[axis_of_wall] = side ? room.hi[axis_of_wall] : room.lo[axis_of_wall];
          const int along = 1 - axis_of_wall;
          mid[along] = room.lo[along] + (0.1 + 0.8 * unit(rng)) * (room.hi[along] - room.lo[along]);
        }
        mid.z = t * room.hi.z;
      }
      edges.push_back(segmentAround(room, mid, k, length(rng)));
    }
  }
  return edges;
}

/// fSpy's calibration (github.com/stuffmatic/fSpy, src/gui/solver/solver.ts, after Guillou et
/// al.): two vanishing points, each from exactly two line segments, the rotation's columns the
/// directions to the first and second vanishing points and their cross product. fSpy
/// intersects the two image lines in a perspective photograph; on the sphere of a probe the
/// same construction is the cross product of the two great-circle normals. fSpy's focal length
/// is solved from the two vanishing points, which makes them orthogonal; here the directions are
/// known, so the second axis is orthogonalised against the first (Gram-Schmidt: the first
/// vanishing point is kept exact, as fSpy keeps it) and the third is their cross product.
/// The two axes are X and Y (the horizontal room edges). Signs follow calibrate()'s convention.
glm::dmat3 fspyWorldFromProbe(const LineSegment& x0, const LineSegment& x1, const LineSegment& y0,
                              const LineSegment& y1) {
  auto vanishing = [](const LineSegment& p, const LineSegment& q) {
    const glm::dvec3 np = glm::cross(p.a, p.b), nq = glm::cross(q.a, q.b);
    return glm::normalize(glm::cross(np, nq));
  };
  glm::dvec3 vx = vanishing(x0, x1), vy = vanishing(y0, y1);
  if (vy.y < 0) vy = -vy;  // world +Y nearest the probe's forward
  vx = glm::normalize(vx);
  glm::dvec3 vz = glm::cross(vx, vy);
  if (vz.z < 0) vz = -vz, vx = -vx;  // +Z up, right-handed
  // Gram-Schmidt from the first vanishing point.
  const glm::dvec3 ex = glm::normalize(vx);
  const glm::dvec3 ey = glm::normalize(vy - glm::dot(vy, ex) * ex);
  const glm::dvec3 ez = glm::cross(ex, ey);
  // Rows of world_from_probe are the world axes in the probe frame.
  return glm::transpose(glm::dmat3(ex, ey, ez));
}

struct Sample {
  std::vector<double> error_deg;      // rotation error per room
  std::vector<double> dim_error_pct;  // largest relative error of width/length/height per room
  std::vector<double> micros;         // solve time per room (wall)
  std::vector<double> cpu_micros;     // solve time per room (this process's CPU)
  int failures = 0;
  std::string first_error;  // the message of the first failure
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double idx = p * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(idx));
  const size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (idx - i) * (v[j] - v[i]);
}

double cpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Timing {
  double wall_us = 0.0;
  double cpu_us = 0.0;  // this process's CPU time: robust to other jobs on a shared machine
};

template <class F>
Timing timeMicros(F&& work, int repeats) {
  const double cpu0 = cpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < repeats; ++r) work();
  Timing t;
  t.wall_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() /
      repeats;
  t.cpu_us = (cpuSeconds() - cpu0) * 1e6 / repeats;
  return t;
}

/// Times `solve` (returning Expected<T> with a world_from_probe) over `repeats` runs and records
/// its time and rotation error in `sample`; a failure counts, and the first failure's message is
/// kept. The last run's result, or nullopt when it failed.
template <class T, class F>
std::optional<T> timedSolve(F&& solve, int repeats, const Room& room, Sample& sample) {
  std::optional<T> result;
  const Timing us = timeMicros(
      [&] {
        auto r = solve();
        if (r) {
          result = std::move(*r);
        } else {
          result.reset();
          if (sample.first_error.empty()) sample.first_error = r.error().message;
        }
      },
      repeats);
  if (!result) {
    ++sample.failures;
    return result;
  }
  sample.micros.push_back(us.wall_us);
  sample.cpu_micros.push_back(us.cpu_us);
  sample.error_deg.push_back(rotationErrorDeg(result->world_from_probe, room.world_from_probe));
  return result;
}

/// The room as a project: n lines per axis, floor, ceiling, four walls (two floor-edge picks
/// and one ceiling-edge pick each), the probe height as the known distance.
Project roomProject(const Room& room, const std::vector<LineSegment>& lines,
                    synthetic::NoisyProbe& picker, std::mt19937& rng) {
  Project project;
  int id = 1;
  for (const LineSegment& s : lines) project.lines.push_back({id++, s.axis, s.a, s.b});
  synthetic::addFloorAndCeiling(&project, 1);
  std::uniform_real_distribution<double> along(0.15, 0.85);
  int wall_id = 3;
  for (int axis = 0; axis < 2; ++axis) {
    for (int side = 0; side < 2; ++side) {
      Primitive wall = synthetic::wallPrimitive(wall_id++, static_cast<Axis>(axis));
      const int other = 1 - axis;
      auto onWall = [&](double z) {
        glm::dvec3 p;
        p[axis] = side ? room.hi[axis] : room.lo[axis];
        p[other] = room.lo[other] + along(rng) * (room.hi[other] - room.lo[other]);
        p.z = z;
        return p;
      };
      for (int k = 0; k < 2; ++k)
        wall.picks.push_back({picker.direction(onWall(0.0)), PickRole::kFloorEdge, 0});
      wall.picks.push_back({picker.direction(onWall(room.hi.z)), PickRole::kCeilingEdge, 0});
      project.primitives.push_back(wall);
    }
  }
  project.scale = KnownDistance{ScaleKind::kProbeHeight, room.probe_height};
  return project;
}

struct Method {
  std::string name;
  int lines_per_axis;
  int kind;  // 0 fSpy, 1 calibrate XY only, 2 calibrate XYZ, 3 solveRoom
};

std::string cellFormat(double v, int precision) {
  if (!std::isfinite(v)) return "-";
  return format(v, precision);
}

/// Error against noise, one curve per method (log error axis), in the convert plot's style.
void writeNoisePlot(const std::filesystem::path& png, const std::string& title,
                    const std::vector<double>& noise, const std::vector<Series>& series) {
  const int width = 760, height = 480, left = 70, right = 250, top = 40, bottom = 55;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double emin = INFINITY, emax = 0;
  for (const Series& s : series)
    for (double e : s.errors)
      if (e > 0) emin = std::min(emin, e), emax = std::max(emax, e);
  if (!(emax > 0)) return;
  const double le0 = std::floor(std::log10(emin)), le1 = std::ceil(std::log10(emax));
  const double n1 = noise.back();
  auto px = [&](double n, double e) {
    const double x = left + n / n1 * (width - left - right);
    const double y = height - bottom -
                     (std::log10(e) - le0) / std::max(le1 - le0, 1e-9) * (height - top - bottom);
    return cv::Point(static_cast<int>(x), static_cast<int>(y));
  };
  const cv::Scalar black(0, 0, 0), grey(210, 210, 210);
  cv::rectangle(img, {left, top}, {width - right, height - bottom}, black, 1);
  for (double n : noise) {
    const cv::Point p = px(n, std::pow(10.0, le0));
    cv::line(img, {p.x, top}, {p.x, height - bottom}, grey, 1);
    std::ostringstream label;
    label << n << " px";
    cv::putText(img, label.str(), {p.x - 15, height - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                black);
  }
  for (double le = le0; le <= le1 + 1e-9; le += 1) {
    const cv::Point p = px(0, std::pow(10.0, le));
    cv::line(img, {left, p.y}, {width - right, p.y}, grey, 1);
    std::ostringstream label;
    label << std::pow(10.0, le);
    cv::putText(img, label.str(), {5, p.y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
  }
  cv::putText(img, title, {left, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black);
  cv::putText(img, "pick noise per end point (px of a 1000 px, 60 deg view)",
              {left + 10, height - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.42, black);
  cv::putText(img, "deg (log)", {5, top - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
  const cv::Scalar colours[] = {{0, 0, 0},      {20, 20, 200}, {200, 80, 20}, {20, 150, 20},
                                {150, 20, 150}, {0, 140, 220}, {120, 120, 0}, {80, 80, 80},
                                {200, 160, 40}, {60, 200, 200}};
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const cv::Scalar c = colours[k % 10];
    for (size_t i = 0; i < s.errors.size(); ++i) {
      if (!(s.errors[i] > 0)) continue;
      const cv::Point p = px(s.seconds[i], s.errors[i]);
      cv::circle(img, p, 4, c, cv::FILLED, cv::LINE_AA);
      if (i > 0 && s.errors[i - 1] > 0)
        cv::line(img, px(s.seconds[i - 1], s.errors[i - 1]), p, c, 2, cv::LINE_AA);
    }
    const int ly = top + 15 + 20 * static_cast<int>(k);
    cv::circle(img, {width - right + 15, ly - 4}, 4, c, cv::FILLED);
    cv::putText(img, s.name, {width - right + 25, ly}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black);
  }
  std::filesystem::create_directories(png.parent_path());
  cv::imwrite(png.string(), img);
}

}  // namespace

std::string benchCalibration(const BenchContext& context) {
  const int rooms = context.quick ? 20 : 200;
  const std::vector<double> noise_levels = {0.0, 0.5, 1.0, 2.0};
  std::vector<Method> methods = {{"fSpy method (2 VPs from 2 lines each)", 2, 0},
                                 {"Relume calibrate, X and Y only", 2, 1}};
  for (int n : {2, 3, 4, 8}) methods.push_back({"Relume calibrate", n, 2});
  for (int n : {2, 3, 4, 8}) methods.push_back({"Relume solveRoom", n, 3});
  // samples[noise][method]
  std::vector<std::vector<Sample>> samples(noise_levels.size(),
                                           std::vector<Sample>(methods.size()));
  std::mt19937 rng(20261214);
  for (int r = 0; r < rooms; ++r) {
    const Room room = randomRoom(rng);
    const std::vector<Edge3> edges = drawLines(room, rng);
    for (size_t ni = 0; ni < noise_levels.size(); ++ni) {
      synthetic::NoisyProbe picker =
          makePicker(room, noise_levels[ni], 1000u * r + static_cast<unsigned>(ni));
      // Every method sees the same noisy lines: per axis, the first n of them.
      std::array<std::vector<LineSegment>, 3> by_axis;
      for (const Edge3& e : edges)
        by_axis[static_cast<int>(e.axis)].push_back(
            {picker.direction(e.a), picker.direction(e.b), e.axis});
      for (size_t m = 0; m < methods.size(); ++m) {
        const Method& method = methods[m];
        Sample& sample = samples[ni][m];
        std::vector<LineSegment> lines;
        for (int k = 0; k < (method.kind == 1 ? 2 : 3); ++k)
          for (int i = 0; i < method.lines_per_axis; ++i) lines.push_back(by_axis[k][i]);
        if (method.kind == 0) {
          glm::dmat3 result{1.0};
          const auto& x = by_axis[0];
          const auto& y = by_axis[1];
          const Timing us = timeMicros(
              [&] {
                result = fspyWorldFromProbe(x[0], x[1], y[0], y[1]);
                asm volatile("" : : "g"(&result) : "memory");
              },
              200);
          sample.micros.push_back(us.wall_us);
          sample.cpu_micros.push_back(us.cpu_us);
          sample.error_deg.push_back(rotationErrorDeg(result, room.world_from_probe));
        } else if (method.kind <= 2) {
          const std::optional<Calibration> result = timedSolve<Calibration>(
              [&] { return calibrate(lines); }, context.quick ? 2 : 5, room, sample);
          if (!result) continue;
        } else {
          // The same wall picks (places and noise) for every line count.
          synthetic::NoisyProbe pick_noise =
              makePicker(room, noise_levels[ni], 5000u * r + static_cast<unsigned>(ni));
          std::mt19937 pick_rng(77u * r + static_cast<unsigned>(ni));
          const Project project = roomProject(room, lines, pick_noise, pick_rng);
          const std::optional<RoomSolution> result = timedSolve<RoomSolution>(
              [&] { return solveRoom(project.roomInputs()); }, 1, room, sample);
          if (!result) continue;
          const glm::dvec3 truth = room.hi - room.lo;
          const double dims[3] = {result->room.width.metres, result->room.length.metres,
                                  result->room.height.metres};
          double worst = 0.0;
          for (int k = 0; k < 3; ++k)
            worst = std::max(worst, std::abs(dims[k] - truth[k]) / truth[k] * 100.0);
          sample.dim_error_pct.push_back(worst);
        }
      }
    }
  }

  // Tables: one row per method and noise level.
  Table table({"method", "lines per axis", "noise (px)", "rotation error median (deg)", "p95 (deg)",
               "max (deg)", "error ratio to fSpy (median)", "solve time median, wall / CPU (us)",
               "CPU time ratio to fSpy", "room dimension error median / p95 (%)", "failures"});
  std::vector<Series> plot_series;
  for (size_t m = 0; m < methods.size(); ++m) {
    Series series;
    series.name = methods[m].kind == 0 ? "fSpy method, 2 lines x 2 axes"
                  : methods[m].kind == 1
                      ? "calibrate, 2 lines x 2 axes"
                      : (methods[m].kind == 2 ? "calibrate, " : "solveRoom, ") +
                            std::to_string(methods[m].lines_per_axis) + " lines x 3 axes";
    for (size_t ni = 0; ni < noise_levels.size(); ++ni) {
      const Sample& s = samples[ni][m];
      const Sample& base = samples[ni][0];
      const double median = percentile(s.error_deg, 0.5);
      const double base_median = percentile(base.error_deg, 0.5);
      const double t = percentile(s.micros, 0.5);
      const double cpu = percentile(s.cpu_micros, 0.5), base_cpu = percentile(base.cpu_micros, 0.5);
      std::string dims = "-";
      if (!s.dim_error_pct.empty())
        dims = format(percentile(s.dim_error_pct, 0.5), 2) + " / " +
               format(percentile(s.dim_error_pct, 0.95), 2);
      const std::string axes = methods[m].kind <= 1 ? " (X, Y)" : " (X, Y, Z)";
      table.addRow({methods[m].name, std::to_string(methods[m].lines_per_axis) + axes,
                    format(noise_levels[ni], 1), cellFormat(median, 4),
                    cellFormat(percentile(s.error_deg, 0.95), 4),
                    cellFormat(percentile(s.error_deg, 1.0), 4),
                    m == 0 || noise_levels[ni] == 0.0 ? "-" : cellFormat(median / base_median, 2),
                    cellFormat(t, t < 10 ? 2 : 0) + " / " + cellFormat(cpu, cpu < 10 ? 2 : 0),
                    m == 0 ? "1" : cellFormat(cpu / base_cpu, 0), dims,
                    std::to_string(s.failures)});
      if (noise_levels[ni] > 0) {
        series.seconds.push_back(noise_levels[ni]);  // the plot's x: noise in px
        series.errors.push_back(median);
      }
    }
    plot_series.push_back(series);
  }
  // Why solves failed (degenerate draws: two lines on nearly one great circle).
  std::string failure_md;
  for (size_t m = 0; m < methods.size(); ++m) {
    int total = 0;
    std::string message;
    for (size_t ni = 0; ni < noise_levels.size(); ++ni) {
      total += samples[ni][m].failures;
      if (message.empty()) message = samples[ni][m].first_error;
    }
    if (total > 0)
      failure_md += "- " + methods[m].name + ", " + std::to_string(methods[m].lines_per_axis) +
                    " lines: " + std::to_string(total) + " of " +
                    std::to_string(rooms * static_cast<int>(noise_levels.size())) +
                    " solves refused, for example: \"" + message + "\"\n";
  }
  if (!failure_md.empty())
    failure_md =
        "\nFailures are solves that returned an error instead of a rotation (left out of "
        "the statistics; fSpy's method never refuses, its largest errors are those "
        "draws):\n\n" +
        failure_md;

  std::vector<double> plotted_noise;
  for (double n : noise_levels)
    if (n > 0) plotted_noise.push_back(n);
  writeNoisePlot(context.source_dir / "docs/images/bench_calibration.png",
                 "Room rotation error (median of " + std::to_string(rooms) + " rooms)",
                 plotted_noise, plot_series);

  // The bundled sample room, re-solved as the UI does after every edit.
  std::string sample_md;
  if (auto sample = loadProject(context.source_dir / "samples/projects/hotel-room.relume.json")) {
    std::vector<double> wall, cpu;
    for (int r = 0; r < (context.quick ? 5 : 50); ++r) {
      const Timing t = timeMicros([&] { (void)solveRoom(sample->roomInputs()); }, 1);
      wall.push_back(t.wall_us);
      cpu.push_back(t.cpu_us);
    }
    RoomSolveOptions no_uncertainties;
    no_uncertainties.uncertainties = false;
    std::vector<double> cpu_fast;
    for (int r = 0; r < (context.quick ? 5 : 50); ++r)
      cpu_fast.push_back(
          timeMicros([&] { (void)solveRoom(sample->roomInputs(), no_uncertainties); }, 1).cpu_us);
    std::ostringstream out;
    out << "\nThe sample hotel room (samples/projects/hotel-room.relume.json: "
        << sample->lines.size() << " lines, " << sample->primitives.size()
        << " primitives), re-solved with solveRoom: "
        << "median " << format(percentile(wall, 0.5) / 1000.0, 2) << " ms wall, "
        << format(percentile(cpu, 0.5) / 1000.0, 2) << " ms CPU with uncertainties, "
        << format(percentile(cpu_fast, 0.5) / 1000.0, 2)
        << " ms CPU without (a 60 Hz frame lasts 16.7 ms).\n";
    sample_md = out.str();
  }

  std::ostringstream md;
  md << "### Room calibration: accuracy against noise and lines per axis\n\n"
     << rooms << " seeded random box rooms per cell (3-6.5 m wide and long, 2.4-3 m high; probe "
     << "at least 0.6 m from each wall, 1-1.7 m above the floor; yaw +-40 deg, tilt up to 5 "
     << "deg). Lines as a user draws them from the probe: segments of 20-40 deg, first on the "
     << "room's edges (floor-wall, ceiling-wall, corners), then on parallel features at random "
     << "places on the walls (door and window frames). Gaussian noise on each end direction, per "
     << "tangent axis, in pixels of a 1000-pixel 60-degree view (1 px = 0.06 deg). Every method "
     << "gets the same noisy lines: the first n of each axis. Baseline: fSpy's method (two "
     << "vanishing points, each the intersection of exactly two lines, the third axis from "
     << "orthogonality; the first two lines of X and Y). `calibrate` is Relume's vanishing-"
     << "direction solve (reconstruct/model/calibration.h); `solveRoom` the global refinement "
     << "(reconstruct/model/room_solve.h) with floor, ceiling and four walls (two floor-edge and "
        "one "
     << "ceiling-edge pick each, same noise) and the probe height known; its dimension error is "
     << "the largest of the width, length and height errors of each room. Times: median per "
     << "room, one thread; ratios are against fSpy's method at the same noise.\n\n"
     << table.markdown() << failure_md << sample_md
     << "\n![rotation error against noise](images/bench_calibration.png)\n";
  return md.str();
}

}  // namespace relume::bench
