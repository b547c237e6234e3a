#pragma once
// The latitude/longitude (equirectangular) convention, written once (DESIGN.md section 4).
//
// Probe frame: right-handed, metres-free, +Z up, +Y the panorama's forward axis (the centre
// column), +X to its right. A lat-long map of W x H pixels:
//   u = (x + 0.5) / W in [0,1], left to right;  v = (y + 0.5) / H in [0,1], top to bottom.
//   longitude  phi   = 2*pi*(u - 0.5)   in [-pi, pi]; phi = 0 looks along +Y, phi = +pi/2 along +X
//   latitude   theta = pi*(0.5 - v)     in [-pi/2, pi/2]; theta = +pi/2 is the zenith +Z
//   direction  = (cos(theta) sin(phi), cos(theta) cos(phi), sin(theta))
// The seam (u = 0 == u = 1) looks along -Y (behind); the top row is the zenith, the bottom row
// the nadir. Turning right in the image (u increasing) turns right in the room (clockwise seen
// from above). The solid angle of pixel row y is (2*pi/W) * (pi/H) * cos(theta_y).
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace relume::latlong {

/// Unit direction in the probe frame for normalised lat-long coordinates (u, v).
glm::vec3 directionFromUv(glm::vec2 uv);

/// Normalised (u, v) of a direction (need not be unit; must be non-zero). u in [0,1), v in [0,1].
/// At the poles u is 0.5 by convention.
glm::vec2 uvFromDirection(glm::vec3 dir);

/// Direction of the centre of pixel (x, y) of a width x height map.
glm::vec3 directionFromPixel(int x, int y, int width, int height);

/// Continuous pixel coordinates (centre of pixel x at x + 0.5) of a direction.
glm::vec2 pixelFromDirection(glm::vec3 dir, int width, int height);

/// Solid angle in steradians covered by one pixel of row y; the rows sum to 4*pi.
double pixelSolidAngle(int y, int width, int height);

}  // namespace relume::latlong
