// relume_sample_project: makes and checks samples/projects/hotel-room.relume.json (README.md).
//
//   relume_sample_project view YAW PITCH FOV W H OUT.png [EXPOSURE]   a view with a pixel grid
//   relume_sample_project views PICKS.txt OUT_DIR [EXPOSURE]          every view of the picks file,
//                                                                      with its picks drawn on it
//   relume_sample_project lsd YAW PITCH FOV W H [MIN_LENGTH_PX]        straight edges in a view
//   relume_sample_project aim YAW PITCH FOV W H X Y                   yaw/pitch of a pixel
//   relume_sample_project build PICKS.txt OUT.relume.json             the project
//   relume_sample_project overlay PROJECT.relume.json PICKS.txt OUT_DIR [EXPOSURE]
//                                             solve, print residuals, draw the wireframe per view
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "picks_file.h"
#include "reconstruct/base/tonemap.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/probe/view_camera.h"
#include "reconstruct/scene/project.h"

namespace relume::sample {
namespace {

const char* kProbe = RELUME_SOURCE_DIR "/samples/probes/interior.exr";

Image loadProbe() {
  auto probe = readImage(kProbe);
  if (!probe) throw std::runtime_error(probe.error().message);
  return std::move(probe->image);
}

cv::Mat toMat(const Image& image, float exposure) {
  ToneMap tone;
  tone.exposure_stops = exposure;
  cv::Mat mat(image.height, image.width, CV_8UC3);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const glm::vec3 c = image.at(x, y);
      mat.at<cv::Vec3b>(y, x) =
          cv::Vec3b(toneMapToByte(c.b, tone), toneMapToByte(c.g, tone), toneMapToByte(c.r, tone));
    }
  }
  return mat;
}

cv::Mat renderView(const Image& latlong, const PickView& view, float exposure) {
  return toMat(renderViewCpu(latlong, view.camera, view.width, view.height, 2), exposure);
}

void drawGrid(cv::Mat& img) {
  const cv::Scalar minor(0, 200, 255), label(0, 255, 255);
  for (int x = 50; x < img.cols; x += 50) {
    const bool major = x % 100 == 0;
    for (int y = 0; y < img.rows; y += major ? 2 : 6) img.at<cv::Vec3b>(y, x) = {0, 200, 255};
    if (major) cv::putText(img, std::to_string(x), {x + 2, 12}, cv::FONT_HERSHEY_PLAIN, 0.9, label);
  }
  for (int y = 50; y < img.rows; y += 50) {
    const bool major = y % 100 == 0;
    for (int x = 0; x < img.cols; x += major ? 2 : 6) img.at<cv::Vec3b>(y, x) = {0, 200, 255};
    if (major) cv::putText(img, std::to_string(y), {2, y - 2}, cv::FONT_HERSHEY_PLAIN, 0.9, label);
  }
  (void)minor;
}

cv::Scalar axisColour(const std::string& label) {
  if (label.size() > 1 && label[0] == 'L') {
    switch (label.back()) {
      case 'X':
        return {60, 60, 255};
      case 'Y':
        return {60, 255, 60};
      default:
        return {255, 120, 60};
    }
  }
  return {255, 0, 255};
}

void drawMarks(cv::Mat& img, const PicksFile& file, const std::string& view) {
  for (size_t i = 0; i < file.marks.size(); ++i) {
    const PixelMark& m = file.marks[i];
    if (m.view != view) continue;
    const cv::Point2d p(m.pixel.x, m.pixel.y);
    const cv::Scalar c = axisColour(m.label);
    if (file.mark_is_line_start[i] && i + 1 < file.marks.size()) {
      const PixelMark& n = file.marks[i + 1];
      cv::line(img, p, cv::Point2d(n.pixel.x, n.pixel.y), c, 1, cv::LINE_AA);
      cv::putText(img, m.label, (p + cv::Point2d(n.pixel.x, n.pixel.y)) * 0.5,
                  cv::FONT_HERSHEY_PLAIN, 0.9, c);
    } else if (m.label[0] != 'L') {
      cv::drawMarker(img, p, c, cv::MARKER_CROSS, 10, 1);
      cv::putText(img, m.label, p + cv::Point2d(4, -4), cv::FONT_HERSHEY_PLAIN, 0.8, c);
    }
  }
}

// The view of a command's arguments YAW PITCH FOV WIDTH HEIGHT (a[1] to a[5]).
PickView viewFromArgs(const std::vector<std::string>& a) {
  PickView v;
  v.camera.yaw_deg = std::stof(a[1]);
  v.camera.pitch_deg = std::stof(a[2]);
  v.camera.fov_y_deg = std::stof(a[3]);
  v.width = std::stoi(a[4]);
  v.height = std::stoi(a[5]);
  return v;
}

int commandView(const std::vector<std::string>& a) {
  if (a.size() < 7) return 2;
  const PickView v = viewFromArgs(a);
  const float exposure = a.size() > 7 ? std::stof(a[7]) : 0.0f;
  cv::Mat img = renderView(loadProbe(), v, exposure);
  drawGrid(img);
  return cv::imwrite(a[6], img) ? 0 : 1;
}

int commandViews(const std::vector<std::string>& a) {
  if (a.size() < 3) return 2;
  auto file = readPicksFile(a[1], kProbe);
  if (!file) {
    std::cerr << file.error().message << "\n";
    return 1;
  }
  const float exposure = a.size() > 3 ? std::stof(a[3]) : 0.0f;
  const Image latlong = loadProbe();
  std::filesystem::create_directories(a[2]);
  for (const PickView& v : file->views) {
    cv::Mat img = renderView(latlong, v, exposure);
    drawGrid(img);
    drawMarks(img, *file, v.name);
    cv::imwrite((std::filesystem::path(a[2]) / (v.name + ".png")).string(), img);
  }
  return 0;
}

int commandLsd(const std::vector<std::string>& a) {
  if (a.size() < 6) return 2;
  const PickView v = viewFromArgs(a);
  const double min_length = a.size() > 6 ? std::stod(a[6]) : 40.0;
  const float exposure = a.size() > 7 ? std::stof(a[7]) : 0.0f;
  cv::Mat img = renderView(loadProbe(), v, exposure), grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  cv::Ptr<cv::LineSegmentDetector> lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_ADV);
  std::vector<cv::Vec4f> segments;
  lsd->detect(grey, segments);
  int index = 0;
  for (const cv::Vec4f& s : segments) {
    const double length = std::hypot(s[2] - s[0], s[3] - s[1]);
    if (length < min_length) continue;
    std::printf("%3d %7.1f %7.1f %7.1f %7.1f  len %5.0f\n", index, s[0], s[1], s[2], s[3], length);
    cv::line(img, {int(s[0]), int(s[1])}, {int(s[2]), int(s[3])}, {0, 0, 255}, 1);
    cv::putText(img, std::to_string(index),
                {int(0.5 * (s[0] + s[2])) + 3, int(0.5 * (s[1] + s[3])) - 3},
                cv::FONT_HERSHEY_PLAIN, 1.0, {255, 255, 0}, 1);
    ++index;
  }
  if (a.size() > 8) cv::imwrite(a[8], img);
  return 0;
}

// Yaw and pitch of a pixel of a view, to centre a zoomed view on it.
int commandAim(const std::vector<std::string>& a) {
  if (a.size() < 8) return 2;
  const PickView v = viewFromArgs(a);
  const glm::vec3 d = v.camera.rayDirection({std::stof(a[6]), std::stof(a[7])}, v.width, v.height);
  std::printf("%.2f %.2f\n", glm::degrees(std::atan2(d.x, d.y)),
              glm::degrees(std::asin(std::clamp(d.z, -1.0f, 1.0f))));
  return 0;
}

int commandBuild(const std::vector<std::string>& a) {
  if (a.size() < 3) return 2;
  auto file = readPicksFile(a[1], kProbe);
  if (!file) {
    std::cerr << file.error().message << "\n";
    return 1;
  }
  // Reopening the sample shows the first wide view.
  for (const PickView& v : file->views)
    if (v.name.rfind("wide", 0) == 0) {
      file->project.view.camera = v.camera;
      break;
    }
  if (Status s = saveProject(file->project, a[2]); !s) {
    std::cerr << s.message() << "\n";
    return 1;
  }
  std::cout << "wrote " << a[2] << ": " << file->project.lines.size() << " lines, "
            << file->project.primitives.size() << " primitives\n";
  return 0;
}

// Draws a world-space segment into a view as a polyline (so it bends correctly near the edges of
// a wide view and is cut where it passes behind the camera).
void drawWorldSegment(cv::Mat& img, const PickView& view, const RoomSolution& solution,
                      glm::dvec3 a, glm::dvec3 b, cv::Scalar colour, int thickness) {
  const glm::dmat3 probe_from_world = glm::transpose(solution.world_from_probe);
  const glm::dvec3 centre = probeCentre(solution);
  const int steps = 64;
  bool have_previous = false;
  cv::Point2d previous;
  for (int i = 0; i <= steps; ++i) {
    const glm::dvec3 p = a + (b - a) * (static_cast<double>(i) / steps);
    glm::vec2 pixel;
    const bool visible = view.camera.project(glm::vec3(probe_from_world * (p - centre)), view.width,
                                             view.height, &pixel);
    const cv::Point2d q(pixel.x, pixel.y);
    if (visible && have_previous) cv::line(img, previous, q, colour, thickness, cv::LINE_AA);
    have_previous = visible && std::abs(q.x) < 1e5 && std::abs(q.y) < 1e5;
    previous = q;
  }
}

void drawSolved(cv::Mat& img, const PickView& view, const RoomSolution& solution,
                int thickness = 1) {
  for (const SolvedPrimitive& p : solution.primitives) {
    std::vector<std::pair<glm::dvec3, glm::dvec3>> edges;
    cv::Scalar colour(0, 255, 255);
    if (p.kind == PrimitiveKind::kBox || p.kind == PrimitiveKind::kRectangle ||
        p.kind == PrimitiveKind::kWall) {
      for (int i = 0; i < 8; ++i) {
        for (int bit = 0; bit < 3; ++bit) {
          const int j = i | (1 << bit);
          if (j == i) continue;
          const glm::dvec3 ci = boundsCorner(p, i), cj = boundsCorner(p, j);
          if (glm::length(ci - cj) < 1e-9) continue;
          edges.push_back({ci, cj});
        }
      }
      if (p.kind == PrimitiveKind::kBox) colour = cv::Scalar(255, 80, 255);
      if (p.kind == PrimitiveKind::kRectangle) colour = cv::Scalar(80, 255, 80);
    }
    for (const auto& [a, b] : edges) drawWorldSegment(img, view, solution, a, b, colour, thickness);
  }
}

int commandOverlay(const std::vector<std::string>& a) {
  if (a.size() < 4) return 2;
  auto project = loadProject(a[1]);
  if (!project) {
    std::cerr << project.error().message << "\n";
    return 1;
  }
  auto file = readPicksFile(a[2], kProbe);
  if (!file) {
    std::cerr << file.error().message << "\n";
    return 1;
  }
  auto solution = solveRoom(project->roomInputs());
  if (!solution) {
    std::cerr << "solve: " << solution.error().message << "\n";
    return 1;
  }
  const RoomSolution& s = *solution;
  std::printf("rms pick %.3f deg, rms line %.3f deg, sigma %.3f deg, probe height %.3f m\n",
              s.rms_pick_residual_deg, s.rms_line_residual_deg, s.sigma_deg, s.probe_height.metres);
  std::printf("room %.3f x %.3f x %.3f m (+- %.3f %.3f %.3f)\n", s.room.width.metres,
              s.room.length.metres, s.room.height.metres, s.room.width.sigma_m,
              s.room.length.sigma_m, s.room.height.sigma_m);
  for (const std::string& w : s.warnings) std::printf("warning: %s\n", w.c_str());
  for (size_t i = 0; i < s.line_residual_deg.size(); ++i)
    std::printf("line %d %s residual %.3f deg\n", project->lines[i].id,
                axisName(project->lines[i].axis), s.line_residual_deg[i]);
  for (const PickResidual& r : s.picks) {
    std::string name;
    for (const Primitive& p : project->primitives)
      if (p.id == r.primitive_id) name = p.name;
    std::printf("pick %s #%d residual %.3f deg%s\n", name.c_str(), r.pick_index, r.residual_deg,
                r.outlier ? " OUTLIER" : "");
  }
  // Where each floor corner pick meets the floor: to check the corner labels.
  for (const Primitive& p : project->primitives) {
    if (p.support.kind != SupportRef::Kind::kFloor ||
        (p.kind != PrimitiveKind::kBox && p.kind != PrimitiveKind::kRectangle))
      continue;
    for (const PrimitivePick& pick : p.picks) {
      if (pick.role != PickRole::kCorner) continue;
      auto hit = pointOnSupport(s, p.support, pick.dir);
      if (hit)
        std::printf("%s corner %d on the floor at (%.3f %.3f)\n", p.name.c_str(), pick.corner,
                    hit->x, hit->y);
    }
  }
  for (const SolvedPrimitive& p : s.primitives) {
    std::printf("%s %d: min (%.3f %.3f %.3f) max (%.3f %.3f %.3f) offset %.3f\n",
                primitiveKindName(p.kind), p.id, p.min.x, p.min.y, p.min.z, p.max.x, p.max.y,
                p.max.z, p.offset.metres);
  }
  const float exposure = a.size() > 4 ? std::stof(a[4]) : 0.0f;
  const Image latlong = loadProbe();
  std::filesystem::create_directories(a[3]);
  std::vector<cv::Mat> overview;  // the "wide" views, side by side: the picture for the docs
  for (const PickView& v : file->views) {
    cv::Mat photo = renderView(latlong, v, exposure);
    cv::Mat img = photo.clone();
    drawSolved(img, v, s);
    if (v.name.rfind("wide", 0) == 0) {
      cv::Mat thick = photo.clone(), small;
      drawSolved(thick, v, s, 3);
      cv::resize(thick, small, {520, thick.rows * 520 / thick.cols}, 0, 0, cv::INTER_AREA);
      overview.push_back(small);
    }
    drawMarks(img, *file, v.name);
    cv::imwrite((std::filesystem::path(a[3]) / (v.name + ".png")).string(), img);
  }
  if (!overview.empty()) {
    cv::Mat row;
    cv::hconcat(overview, row);
    cv::imwrite((std::filesystem::path(a[3]) / "wireframe.png").string(), row);
  }
  return 0;
}

}  // namespace
}  // namespace relume::sample

int main(int argc, char** argv) {
  using namespace relume::sample;
  const std::vector<std::string> a(argv + 1, argv + argc);
  int rc = 2;
  try {
    if (!a.empty() && a[0] == "view") rc = commandView(a);
    if (!a.empty() && a[0] == "views") rc = commandViews(a);
    if (!a.empty() && a[0] == "lsd") rc = commandLsd(a);
    if (!a.empty() && a[0] == "build") rc = commandBuild(a);
    if (!a.empty() && a[0] == "aim") rc = commandAim(a);
    if (!a.empty() && a[0] == "overlay") rc = commandOverlay(a);
  } catch (const std::exception& e) {
    std::cerr << "relume_sample_project: " << e.what() << "\n";
    return 1;
  }
  if (rc == 2) {
    std::cerr << "usage: see the comment at the top of tools/sample_project/sample_project.cpp\n";
  }
  return rc;
}
