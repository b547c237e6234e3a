#pragma once
// Example projects for the tests of the project file (tests/reconstruct/scene/): values with no
// short decimal form, every primitive kind, pick role and support kind (header-only: the tests
// that include it link reconstruct/scene).
#include <cmath>
#include <filesystem>

#include <glm/geometric.hpp>

#include "reconstruct/scene/project.h"

namespace relume::test {

/// A project touching every member but the room mesh and the radiometry settings (those keep
/// their defaults), every value different from its default.
inline Project fullProject(const std::filesystem::path& dir) {
  Project p;
  p.probe.path = dir / "probes" / "room.exr";
  p.probe.mapping = ProbeMapping::kMirrorBallPerspective;
  p.probe.circle = BallCircle{{511.25f, 383.7f}, 301.123f};
  p.probe.camera_fov_y_deg = 17.3f;
  p.probe.blind_spot_deg = 12.5f;
  p.probe.yaw_deg = 33.3f;
  p.probe.pitch_deg = -2.1f;
  p.probe.roll_deg = 0.7f;
  p.probe.latlong_width = 4096;
  // Directions with no short decimal form, to check full double precision.
  p.lines.push_back({3, Axis::kX, glm::normalize(glm::dvec3(0.3, -0.7, 0.11)),
                     glm::normalize(glm::dvec3(0.1 + 0.2, 0.7, 1.0 / 3.0))});
  p.lines.push_back({11, Axis::kZ, glm::normalize(glm::dvec3(1e-9, 1.0, 0.9)),
                     glm::normalize(glm::dvec3(-0.2, 1.0, -std::sqrt(2.0)))});
  p.lines.push_back(
      {12, Axis::kY, glm::normalize(glm::dvec3(0.5, 0.5, -0.5)), glm::dvec3(0.0, 0.0, -1.0)});
  p.scale = KnownDistance{ScaleKind::kTwoPoints, 3.14159265358979,
                          glm::normalize(glm::dvec3(0.3, 0.4, -1.0)),
                          glm::normalize(glm::dvec3(-0.3, 0.45, -1.0))};
  p.view.camera = ViewCamera{-123.456f, 12.75f, 63.3f};
  p.view.tone = ToneMap{-2.25f, false, 2.4f};
  p.materials = {{"oak floor", {0.61f, 0.4321f, 0.1f}},
                 {"plaster", {0.9f, 0.9f, 0.85f}},
                 {"", {0.0f, 1.0f, 1.0f / 3.0f}}};
  // Every kind, pick role, support kind and a two-wall snap, with directions that have no
  // short decimal form; ids neither sorted nor contiguous, and sharing numbers with line ids.
  const auto unit = [](double x, double y, double z) {
    return glm::normalize(glm::dvec3(x, y, z));
  };
  using K = PrimitiveKind;
  using R = PickRole;
  using S = SupportRef::Kind;
  p.primitives = {
      {20, K::kFloor, "floor", 0, Axis::kX, {}, {}, {}},
      {3,
       K::kCeiling,
       "ceiling",
       1,
       Axis::kX,
       {},
       {},
       {{unit(0.1, 0.7, 1.0 / 3.0), R::kCorner, 0}}},
      {5,
       K::kWall,
       "east",
       1,
       Axis::kX,
       {},
       {},
       {{unit(1.0, 0.3, -0.4), R::kFloorEdge, 0}, {unit(1.0, -0.2, 0.45), R::kCeilingEdge, 0}}},
      {6, K::kWall, "north", 1, Axis::kY, {}, {}, {{unit(-0.1, 1.0, -0.3), R::kFloorEdge, 0}}},
      {7,
       K::kRectangle,
       "door",
       2,
       Axis::kX,
       {S::kWall, 6},
       {},
       {{unit(0.2, 1.0, -0.3), R::kCorner, 0}, {unit(0.4, 1.0, 0.2), R::kCorner, 1}}},
      {8,
       K::kBox,
       "bed",
       2,
       Axis::kX,
       {S::kFloor, -1},
       {{5}, {6}},
       {{unit(0.5, 0.9, -0.7), R::kCorner, 0},
        {unit(0.7, 0.8, -0.6), R::kCorner, 1},
        {unit(0.6, 0.9, -0.5), R::kCorner, 2},
        {unit(0.6, 0.8, -0.1), R::kTop, 3}}},
      {9,
       K::kBox,
       "lamp",
       2,
       Axis::kX,
       {S::kBoxTop, 8},
       {},
       {{unit(0.55, 0.85, -0.4), R::kCorner, 3}, {unit(0.55, 0.85, -0.2), R::kTop, 2}}},
      {10,
       K::kRectangle,
       "rug",
       0,
       Axis::kX,
       {S::kFloor, -1},
       {},
       {{unit(-0.2, -0.5, -1.0), R::kCorner, 0}, {unit(0.1, -0.6, -1.0), R::kCorner, 1}}},
      {11,
       K::kRectangle,
       "book",
       2,
       Axis::kX,
       {S::kBoxTop, 8},
       {},
       {{unit(0.5, 0.85, -0.55), R::kCorner, 1}}},
      {12,
       K::kRectangle,
       "skylight",
       2,
       Axis::kX,
       {S::kCeiling, -1},
       {},
       {{unit(0.1, 0.2, 1.0), R::kCorner, 0}, {unit(-0.1, 0.3, 1.0), R::kCorner, 1}}},
      {-4, K::kBox, "", 2, Axis::kX, {S::kFloor, -1}, {}, {}},  // no picks yet
  };
  return p;
}

/// An imported room mesh with every member different from its default.
inline ProjectRoomMesh exampleRoomMesh(const std::filesystem::path& dir) {
  ProjectRoomMesh mesh;
  mesh.path = dir / "scans" / "room.obj";
  mesh.metres_per_unit = 0.01;
  mesh.flip_faces = true;
  mesh.probe_centre_m = {0.1, -0.2, 1.3333333333333333};
  mesh.probe_yaw_deg = 12.5;
  mesh.probe_pitch_deg = -3.0;
  mesh.probe_roll_deg = 0.1;
  return mesh;
}

/// Radiometry settings with every member different from its default.
inline RadiometrySettings exampleRadiometry() { return {0.02, 0.001, 64, 7, 3, 0.75, 8, 32}; }

/// An augmentation with every member different from its default: an imported file (centimetres,
/// Y up), a sphere and a box, with values that have no short decimal form. The members a kind
/// does not use keep their defaults (they are not written, so they would not read back).
inline Augmentation exampleAugmentation(const std::filesystem::path& dir) {
  Augmentation a;
  PlacedObject chair;
  chair.name = "armchair";
  chair.source.kind = ObjectSource::Kind::kFile;
  chair.source.path = dir / "furniture" / "armchair.obj";
  chair.source.import.metres_per_unit = 0.01;
  chair.source.import.up = UpAxis::kY;
  chair.position_m = {0.1 + 0.2, -1.0 / 3.0, 0.0};
  chair.yaw_deg = 123.456;
  chair.scale = 1.1;
  PlacedObject ball;
  ball.name = "grey ball";
  ball.source.kind = ObjectSource::Kind::kSphere;
  ball.source.radius_m = 0.1234567;
  ball.source.albedo = {0.18f, 0.5f, 0.9f};
  ball.position_m = {1.2, 0.4, 0.75};
  ball.yaw_deg = -10.0;
  ball.scale = 0.5;
  PlacedObject crate;
  crate.name = "crate";
  crate.source.kind = ObjectSource::Kind::kBox;
  crate.source.size_m = {0.3, 0.4, 1.0 / 7.0};
  crate.source.albedo = {0.25f, 0.3f, 1.0f};
  crate.position_m = {-1.5, 0.25, 0.0};
  a.objects = {chair, ball, crate};
  a.settings.lights = 8;
  a.settings.mode = ShadingMode::kFast;
  a.settings.shadow_scale = 1;
  return a;
}

}  // namespace relume::test
