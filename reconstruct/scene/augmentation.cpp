// The augmentation session's edits (augmentation.h): where a placed object is, and the mesh its
// source describes.
#include "reconstruct/scene/augmentation.h"

#include <glm/gtc/matrix_transform.hpp>

namespace relume {

glm::dmat4 PlacedObject::worldFromObject() const {
  const glm::dmat4 identity(1.0);
  return glm::translate(identity, position_m) *
         glm::rotate(identity, glm::radians(yaw_deg), glm::dvec3(0.0, 0.0, 1.0)) *
         glm::scale(identity, glm::dvec3(scale));
}

std::string shadowScaleName(int shadow_scale) {
  if (shadow_scale == 0) return "automatic";
  return shadow_scale == 1 ? std::string("full resolution") : "1/" + std::to_string(shadow_scale);
}

Expected<ObjectMesh> loadObjectMesh(const ObjectSource& source, ObjectImportReport* report) {
  if (report) *report = ObjectImportReport{};
  if (source.kind == ObjectSource::Kind::kFile) {
    if (!source.import.check()) {
      return Error{source.path.string() +
                   ": the import's metres per unit must be finite and > 0, and its up axis Y or Z"};
    }
    Expected<ObjectMesh> mesh = importObjectMesh(source.path, source.import, report);
    if (mesh) mesh->shadow_proxy = makeShadowProxy(*mesh);
    return mesh;
  }
  // A source read from a project may hold any numbers: the shapes' own checks (one copy of the
  // rules, in object_mesh.cpp) become an error here.
  try {
    ObjectMesh mesh = source.kind == ObjectSource::Kind::kBox
                          ? makeBoxObject(source.size_m, source.albedo)
                          : makeSphereObject(source.radius_m, source.albedo);
    if (report) report->triangles = mesh.triangleCount();
    mesh.shadow_proxy = makeShadowProxy(mesh);
    return mesh;
  } catch (const PreconditionError& e) {
    return Error{std::string(source.kind == ObjectSource::Kind::kBox ? "a box: " : "a sphere: ") +
                 e.what()};
  }
}

}  // namespace relume
