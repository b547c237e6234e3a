#pragma once
// The augmentation session's edits (issue 11, render mode; DESIGN.md section 3: "ui/ edits only
// the document"): the virtual objects placed in the room, and the render settings. Saved in the
// project (docs/project-format.md, "augmentation"), drawn by render/ from a read-only render
// scene built from the room, the radiometry and these edits.
#include <filesystem>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/model/object_mesh.h"

namespace relume {

/// What an object is made from: a file or a built-in shape.
struct ObjectSource {
  enum class Kind { kFile, kSphere, kBox };
  Kind kind = Kind::kSphere;
  /// kFile: the OBJ or PLY. Absolute in memory; written relative to the project's folder.
  std::filesystem::path path;
  ObjectImportOptions import;
  /// kSphere: radius; kBox: size; both with one diffuse albedo.
  double radius_m = 0.25;
  glm::dvec3 size_m{0.5, 0.5, 0.5};
  glm::vec3 albedo{0.7f};

  bool operator==(const ObjectSource&) const = default;
};

/// One object in the room. Its own frame (object_mesh.h: origin at the bottom centre) goes to the
/// world by translate(position) * rotateZ(yaw) * scale.
struct PlacedObject {
  std::string name;  // shown in the window's list; unique in a session
  ObjectSource source;
  glm::dvec3 position_m{0.0};  // world metres
  double yaw_deg = 0.0;        // about world +Z; positive turns +X towards +Y
  double scale = 1.0;          // uniform, > 0

  glm::dmat4 worldFromObject() const;
  bool operator==(const PlacedObject&) const = default;
};

/// How virtual objects are shaded (paper section 4.1): `fast` lights them from the irradiance
/// volume's total irradiance; `accurate` from the volume without the important lights plus every
/// important light per pixel with its visibility.
enum class ShadingMode { kFast, kAccurate };

struct RenderSettings {
  /// Important lights that cast shadows and are evaluated per pixel: -1 all the estimate found,
  /// else at most this many (by decreasing share).
  int lights = -1;
  ShadingMode mode = ShadingMode::kAccurate;
  /// The shadow layer's pixel, in the view's pixels: 1 full resolution, 2 half (the light lost
  /// in soft shadows is smooth; edges in the room are kept exactly), up to 4; 0 automatic, from
  /// the view's angular resolution (render/augment_renderer.h resolvedShadowScale: 1/2 for a
  /// 400x400 view of 70 degrees, 1/3 for 1280x720).
  int shadow_scale = 0;
  bool operator==(const RenderSettings&) const = default;
};

/// A shadow scale as the window, the command line and the benchmark say it: "automatic", "full
/// resolution", or "1/N".
std::string shadowScaleName(int shadow_scale);

struct Augmentation {
  std::vector<PlacedObject> objects;
  RenderSettings settings;
  bool operator==(const Augmentation&) const = default;
};

/// The mesh an object's source describes (imported, or built for a sphere or box). Errors name
/// the file.
Expected<ObjectMesh> loadObjectMesh(const ObjectSource& source,
                                    ObjectImportReport* report = nullptr);

}  // namespace relume
