#pragma once
// Checks for numbers that a damaged file can hold or a computation can blow up to (DESIGN.md
// section 4, "Numbers that can blow up"), one copy for every part of reconstruct/.
#include <cmath>

#include <glm/vec3.hpp>

namespace relume {

/// True when no component is NaN or infinite.
inline bool isFinite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// How far from the origin a point of a room may lie, metres (a mesh's points after the import's
/// scale, an imported mesh's probe centre): beyond this it is not a room in metres (wrong units,
/// or a damaged file), and float geometry on the GPU would lose its millimetres.
inline constexpr double kMaxRoomCoordinateMetres = 1e5;

}  // namespace relume
