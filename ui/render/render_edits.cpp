#include "ui/render/render_edits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

#include <glm/mat4x4.hpp>

namespace relume {

namespace fs = std::filesystem;

std::vector<LibraryItem> bundledFurniture(const fs::path& samples) {
  std::vector<LibraryItem> items;
  std::error_code ec;
  const fs::path folder = samples / "furniture";
  if (samples.empty() || !fs::is_directory(folder, ec)) return items;
  for (const fs::directory_entry& dir : fs::directory_iterator(folder, ec)) {
    if (!dir.is_directory(ec)) continue;
    for (const fs::directory_entry& file : fs::directory_iterator(dir.path(), ec)) {
      std::string ext = file.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (ext != ".obj") continue;
      LibraryItem item;
      item.label = file.path().stem().string();
      item.source.kind = ObjectSource::Kind::kFile;
      item.source.path = fs::absolute(file.path(), ec);
      item.source.import.metres_per_unit = 0.01;  // the bundled furniture is in centimetres
      item.source.import.up = UpAxis::kY;
      items.push_back(item);
    }
  }
  std::sort(items.begin(), items.end(),
            [](const LibraryItem& a, const LibraryItem& b) { return a.label < b.label; });
  return items;
}

fs::path findSamplesFolder() {
  constexpr const char* kMarker = "samples/furniture";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (fs::path dir = exe.parent_path(); !dir.empty(); dir = dir.parent_path()) {
      if (fs::is_directory(dir / kMarker, ec)) return dir / "samples";
      if (dir == dir.root_path()) break;
    }
  }
  if (fs::is_directory(kMarker, ec)) return fs::absolute("samples", ec);
  return {};
}

std::string sourceLabel(const ObjectSource& source) {
  switch (source.kind) {
    case ObjectSource::Kind::kSphere:
      return "sphere";
    case ObjectSource::Kind::kBox:
      return "box";
    case ObjectSource::Kind::kFile:
      break;
  }
  const std::string stem = source.path.stem().string();
  return stem.empty() ? std::string("object") : stem;
}

int findObject(const Augmentation& augmentation, const std::string& name) {
  for (size_t i = 0; i < augmentation.objects.size(); ++i) {
    if (augmentation.objects[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::string nextObjectName(const Augmentation& augmentation, const ObjectSource& source) {
  const std::string label = sourceLabel(source);
  for (int n = 1;; ++n) {
    const std::string name = label + " " + std::to_string(n);
    if (findObject(augmentation, name) < 0) return name;
  }
}

PickRay pickRayAt(const ViewCamera& camera, glm::vec2 pixel, glm::ivec2 size,
                  const ProbePose& pose) {
  const glm::dvec3 dir_in_probe(camera.rayDirection(pixel, size.x, size.y));
  PickRay ray;
  ray.origin = pose.centre_in_world;
  ray.direction = pose.world_from_probe * dir_in_probe;
  return ray;
}

int dropObject(Augmentation& augmentation, const ObjectSource& source, const Placement& placement,
               double yaw_deg, double scale) {
  PlacedObject object;
  object.name = nextObjectName(augmentation, source);
  object.source = source;
  object.position_m = placement.position_m;
  object.yaw_deg = yaw_deg;
  object.scale = scale;
  augmentation.objects.push_back(object);
  return static_cast<int>(augmentation.objects.size()) - 1;
}

std::optional<double> hitObject(const PickRay& ray, const PlacedObject& object,
                                const ObjectBounds& bounds) {
  const glm::dmat4 object_from_world = glm::inverse(object.worldFromObject());
  const glm::dvec3 origin = glm::dvec3(object_from_world * glm::dvec4(ray.origin, 1.0));
  const glm::dvec3 direction = glm::dvec3(object_from_world * glm::dvec4(ray.direction, 0.0));
  // Slabs; the parameter is the same in both frames (an affine map keeps ratios along a line).
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(direction[i]) < 1e-15) {
      if (origin[i] < bounds.min[i] || origin[i] > bounds.max[i]) return std::nullopt;
      continue;
    }
    double a = (bounds.min[i] - origin[i]) / direction[i];
    double b = (bounds.max[i] - origin[i]) / direction[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

std::string formatPoint(const glm::dvec3& point) {
  char text[96];
  std::snprintf(text, sizeof text, "%.3f,%.3f,%.3f", point.x, point.y, point.z);
  return text;
}

}  // namespace relume
