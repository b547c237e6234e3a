#pragma once
// Render mode's edits of the document, headless (STYLE.md "A headless data model, a thin view"):
// the object library (the bundled furniture, built-in shapes), names for new objects, the pick
// ray from the probe centre through a window pixel, a drop, and the hit test of placed objects.
// The window's render mode calls these on Frame::edited; the tests call them directly.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "reconstruct/probe/view_camera.h"
#include "reconstruct/radiometry/patches.h"
#include "reconstruct/scene/augmentation.h"
#include "reconstruct/scene/object_placement.h"

namespace relume {

/// One entry of the object library.
struct LibraryItem {
  std::string label;  // "armchair2"
  ObjectSource source;
};

/// The bundled furniture: every samples/furniture/*/*.obj under `samples` (centimetres, Y up),
/// by name. Empty when the folder is missing.
std::vector<LibraryItem> bundledFurniture(const std::filesystem::path& samples);

/// The bundled samples/ folder: beside the executable or in one of its parents (build trees,
/// installs), else under the current folder, as the window finds the sample probe. Empty when
/// there is none.
std::filesystem::path findSamplesFolder();

/// What an object is, for names and messages: "sphere", "box", or the file's stem.
std::string sourceLabel(const ObjectSource& source);

/// A name no object of `augmentation` has: "sphere 1", "sphere 2", "armchair2 1".
std::string nextObjectName(const Augmentation& augmentation, const ObjectSource& source);

/// Index of the object named `name`, or -1.
int findObject(const Augmentation& augmentation, const std::string& name);

/// The world ray from the probe centre through window pixel `pixel` (window of `size`, the
/// camera the photograph is drawn with).
PickRay pickRayAt(const ViewCamera& camera, glm::vec2 pixel, glm::ivec2 size,
                  const ProbePose& pose);

/// Adds an object made of `source` where `placement` put it (named by nextObjectName); returns
/// its index.
int dropObject(Augmentation& augmentation, const ObjectSource& source, const Placement& placement,
               double yaw_deg = 0.0, double scale = 1.0);

/// The distance along `ray` (in units of its direction) to where it enters `object`'s bounding
/// box (its bounds in its own frame, turned and scaled as placed), or nothing.
std::optional<double> hitObject(const PickRay& ray, const PlacedObject& object,
                                const ObjectBounds& bounds);

/// "1.250,0.400,0.000" (metres, for the session log).
std::string formatPoint(const glm::dvec3& point);

}  // namespace relume
