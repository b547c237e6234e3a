#pragma once
// The small room of the window tests (header-only, as each test executable links only
// test_support.cpp): an imported OBJ shell with a window (the light) and a box on the floor, an
// equirect probe of it ray cast here, and a project that opens them.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/image.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/scene/project.h"

namespace relume::test {

// The room: x in [-2, 2], y in [-2, 3], z in [0, 2.6]; a window (the light) in the far wall
// y = 3; a box on the floor.
inline const glm::dvec3 kRoomMin(-2.0, -2.0, 0.0), kRoomMax(2.0, 3.0, 2.6);
inline const glm::dvec3 kBoxMin(-1.2, 1.5, 0.0), kBoxMax(-0.2, 2.5, 0.8);
inline const double kWindowX0 = -0.6, kWindowX1 = 0.6, kWindowZ0 = 1.0, kWindowZ1 = 2.0;
inline const glm::dvec3 kCentre(0.3, -0.2, 1.2);
inline const glm::dvec3 kWindowRadiance(8.0, 8.0, 9.0);

inline const glm::dvec3 kWall(0.7, 0.65, 0.55), kFloor(0.4, 0.3, 0.2), kCeiling(0.8, 0.8, 0.78),
    kBox(0.25, 0.35, 0.55);

// The OBJ: shell faces point into the room, box faces out (as reconstruct/model/mesh_import.h takes
// them); the far wall is a 3 x 3 grid whose middle cell is the window.
inline void writeRoom(const std::filesystem::path& obj) {
  std::ofstream mtl(obj.parent_path() / "room.mtl");
  auto material = [&](const char* name, const glm::dvec3& kd) {
    mtl << "newmtl " << name << "\nKd " << kd.r << " " << kd.g << " " << kd.b << "\n\n";
  };
  material("wall", kWall);
  material("floor", kFloor);
  material("ceiling", kCeiling);
  material("window", glm::dvec3(1.0, 1.0, 1.0));
  material("box", kBox);
  std::ofstream out(obj);
  out << "mtllib room.mtl\n";
  int next = 1;
  auto face = [&](std::initializer_list<glm::dvec3> corners) {
    const int first = next;
    for (const glm::dvec3& c : corners) out << "v " << c.x << " " << c.y << " " << c.z << "\n";
    out << "f";
    for (size_t i = 0; i < corners.size(); ++i) out << " " << first + static_cast<int>(i);
    out << "\n";
    next += static_cast<int>(corners.size());
  };
  const double x0 = kRoomMin.x, x1 = kRoomMax.x, y0 = kRoomMin.y, y1 = kRoomMax.y, h = kRoomMax.z;
  out << "usemtl floor\n";
  face({{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}});
  out << "usemtl wall\n";
  face({{x0, y0, 0}, {x0, y1, 0}, {x0, y1, h}, {x0, y0, h}});
  face({{x1, y1, 0}, {x1, y0, 0}, {x1, y0, h}, {x1, y1, h}});
  face({{x1, y0, 0}, {x0, y0, 0}, {x0, y0, h}, {x1, y0, h}});
  const double xs[4] = {x0, kWindowX0, kWindowX1, x1}, zs[4] = {0.0, kWindowZ0, kWindowZ1, h};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out << (i == 1 && j == 1 ? "usemtl window\n" : "usemtl wall\n");
      face({{xs[i], y1, zs[j]},
            {xs[i + 1], y1, zs[j]},
            {xs[i + 1], y1, zs[j + 1]},
            {xs[i], y1, zs[j + 1]}});
    }
  }
  out << "usemtl ceiling\n";
  face({{x0, y0, h}, {x0, y1, h}, {x1, y1, h}, {x1, y0, h}});
  const glm::dvec3 a = kBoxMin, b = kBoxMax;
  out << "usemtl box\n";
  face({{a.x, a.y, b.z}, {b.x, a.y, b.z}, {b.x, b.y, b.z}, {a.x, b.y, b.z}});
  face({{a.x, b.y, 0}, {a.x, a.y, 0}, {a.x, a.y, b.z}, {a.x, b.y, b.z}});
  face({{b.x, a.y, 0}, {b.x, b.y, 0}, {b.x, b.y, b.z}, {b.x, a.y, b.z}});
  face({{a.x, a.y, 0}, {b.x, a.y, 0}, {b.x, a.y, b.z}, {a.x, a.y, b.z}});
  face({{b.x, b.y, 0}, {a.x, b.y, 0}, {a.x, b.y, b.z}, {b.x, b.y, b.z}});
}

// The probe: each pixel's ray from the centre to the nearest surface; a surface's radiance is
// rho / pi times the window's direct irradiance (no shadows) plus a uniform ambient 0.3.
inline Image renderProbe(int width, int height) {
  Image image(width, height);
  const glm::dvec3 window_centre(0.5 * (kWindowX0 + kWindowX1), kRoomMax.y,
                                 0.5 * (kWindowZ0 + kWindowZ1));
  const double window_area = (kWindowX1 - kWindowX0) * (kWindowZ1 - kWindowZ0);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const glm::dvec3 d = glm::dvec3(latlong::directionFromPixel(x, y, width, height));
      double t = 1e30;
      int axis = 0;
      for (int i = 0; i < 3; ++i) {
        if (std::abs(d[i]) < 1e-12) continue;
        const double ti = ((d[i] > 0 ? kRoomMax[i] : kRoomMin[i]) - kCentre[i]) / d[i];
        if (ti > 0 && ti < t) t = ti, axis = i;
      }
      glm::dvec3 normal(0.0);
      normal[axis] = d[axis] > 0 ? -1.0 : 1.0;
      glm::dvec3 rho = axis == 2 ? (d.z < 0 ? kFloor : kCeiling) : kWall;
      double t0 = 0.0, t1 = 1e30;
      int entered = -1;
      for (int i = 0; i < 3; ++i) {
        if (std::abs(d[i]) < 1e-12) continue;
        double a = (kBoxMin[i] - kCentre[i]) / d[i], b = (kBoxMax[i] - kCentre[i]) / d[i];
        if (a > b) std::swap(a, b);
        if (a > t0) t0 = a, entered = i;
        t1 = std::min(t1, b);
      }
      if (t0 <= t1 && entered >= 0 && t0 < t) {
        t = t0;
        normal = glm::dvec3(0.0);
        normal[entered] = d[entered] > 0 ? -1.0 : 1.0;
        rho = kBox;
      }
      const glm::dvec3 p = kCentre + t * d;
      glm::dvec3 radiance;
      if (axis == 1 && d.y > 0 && rho == kWall && p.x > kWindowX0 && p.x < kWindowX1 &&
          p.z > kWindowZ0 && p.z < kWindowZ1) {
        radiance = kWindowRadiance;
      } else {
        const glm::dvec3 to_window = window_centre - p;
        const double r2 = std::max(glm::dot(to_window, to_window), 1e-6);
        const glm::dvec3 l = to_window / std::sqrt(r2);
        const double cos_p = std::max(0.0, glm::dot(normal, l));
        const double cos_w = std::max(0.0, l.y);  // the window faces -Y, into the room
        radiance =
            rho / 3.14159265358979 * (kWindowRadiance * window_area * cos_p * cos_w / r2 + 0.3);
      }
      image.at(x, y) = glm::vec3(radiance);
    }
  }
  return image;
}

// A project whose room is the OBJ `obj` (probe centre `centre`) and whose probe the equirect
// `probe`.
inline Project importedRoomProject(const std::filesystem::path& probe,
                                   const std::filesystem::path& obj, const glm::dvec3& centre) {
  Project project;
  project.probe.path = probe;
  project.probe.mapping = ProbeMapping::kEquirect;
  project.probe.latlong_width = 1024;
  ProjectRoomMesh room;
  room.path = obj;
  room.probe_centre_m = centre;
  project.room_mesh = room;
  return project;
}

}  // namespace relume::test
