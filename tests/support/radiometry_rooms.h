#pragma once
// Box rooms built by hand for the radiometry tests of reconstruct/ and app/: one quad per face,
// each with a material group and no primitive (header-only).
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/vec3.hpp>

#include "reconstruct/model/room_mesh.h"

namespace relume::test {

/// Adds the quad o, o + a, o + a + b, o + b (in that order) with material group `material`.
inline void addRect(RoomMesh* room, glm::dvec3 o, glm::dvec3 a, glm::dvec3 b, int material) {
  std::vector<RoomPolyMesh::VertexHandle> vs;
  for (const glm::dvec3& p : {o, o + a, o + a + b, o + b}) {
    vs.push_back(room->mesh.add_vertex({p.x, p.y, p.z}));
  }
  const auto fh = room->mesh.add_face(vs);
  ASSERT_TRUE(fh.is_valid());
  room->mesh.property(room->material, fh) = material;
  room->mesh.property(room->primitive, fh) = -1;
}

/// The material groups of lampBoxRoom, in order.
inline const std::vector<std::string> kLampBoxMaterials = {"floor", "ceiling", "walls", "lamp"};

/// A 2 x 2 x 2 m box room with a 1 x 1 m lamp in a ceiling corner: floor 0, ceiling 1, walls 2,
/// lamp 3. `wall_x` moves the wall x = 2 (a different room for the same material table).
inline RoomMesh lampBoxRoom(double wall_x = 2.0) {
  RoomMesh room;
  for (const std::string& m : kLampBoxMaterials) room.materials.push_back({m});
  const double w = 2.0, d = 2.0, h = 2.0;
  addRect(&room, {0, 0, 0}, {w, 0, 0}, {0, d, 0}, 0);
  addRect(&room, {0, 0, h}, {0, d, 0}, {1.0, 0, 0}, 1);
  addRect(&room, {1.0, 0, h}, {0, 1.0, 0}, {1.0, 0, 0}, 1);
  addRect(&room, {1.0, 1.0, h}, {0, 1.0, 0}, {1.0, 0, 0}, 3);
  addRect(&room, {0, 0, 0}, {0, d, 0}, {0, 0, h}, 2);
  addRect(&room, {wall_x, 0, 0}, {0, 0, h}, {0, d, 0}, 2);
  addRect(&room, {0, 0, 0}, {0, 0, h}, {w, 0, 0}, 2);
  addRect(&room, {0, d, 0}, {w, 0, 0}, {0, 0, h}, 2);
  room.mesh.update_face_normals();
  return room;
}

}  // namespace relume::test
