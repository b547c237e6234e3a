#pragma once
// The window's default framebuffer: start a frame and read back what it shows. The ui/ layer
// makes no GL calls itself (DESIGN.md section 3); these are its two.
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace relume {

/// Binds the default framebuffer, sets the viewport to width x height and clears colour (linear
/// RGB written as is) and depth.
void beginWindowFrame(int width, int height, glm::vec3 clear_color);

/// Reads the default framebuffer's back buffer (what the next swap shows) as 8-bit RGB, row 0 at
/// the top, width * height * 3 bytes. Call before swapping.
std::vector<uint8_t> readWindowPixels(int width, int height);

}  // namespace relume
