#pragma once
// The sample project's inputs as a person reads them off rendered views: pixel coordinates, each
// with the view (yaw, pitch, field of view, size) it was read in. readPicksFile() turns them into
// probe-frame directions (ViewCamera::rayDirection) and a Project ready for saveProject().
//
// Format (README.md): one statement per line, '#' starts a comment, fields separated by blanks.
//   view NAME YAW PITCH FOV_Y WIDTH HEIGHT
//   line AXIS VIEW X1 Y1 X2 Y2                 a room edge parallel to world axis X, Y or Z
//   floor ID NAME | ceiling ID NAME
//   wall ID AXIS NAME                          plane x = d (AXIS X) or y = d (AXIS Y)
//   rect ID NAME SUPPORT [material=NAME]       SUPPORT: floor, ceiling, wall:ID, box:ID
//   box ID NAME SUPPORT [snap=ID[,ID]] [material=NAME]
//   pick ID ROLE CORNER VIEW X Y               ROLE floor_edge|ceiling_edge|corner|top; CORNER
//                                              0..3 (or '-' for edge picks)
//   scale KIND METRES                          KIND probe_height|floor_to_ceiling
// A box against a wall needs no picks of its hidden back corners: its snaps and the corners and
// top corners that are visible place it (room_solve.h).
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec2.hpp>

#include "reconstruct/base/result.h"
#include "reconstruct/probe/view_camera.h"
#include "reconstruct/scene/project.h"

namespace relume::sample {

/// A view the picks were read in.
struct PickView {
  std::string name;
  ViewCamera camera;
  int width = 0;
  int height = 0;
};

/// Where one pick or line end was read: for drawing the picks back over their view.
struct PixelMark {
  std::string view;
  glm::dvec2 pixel{0.0};
  std::string label;  // "line 3 X", "wall 12 floor_edge"
  int line_number = 0;
};

struct PicksFile {
  std::vector<PickView> views;
  std::vector<PixelMark> marks;  // pairs for lines (a then b), single points for picks
  std::vector<bool> mark_is_line_start;
  Project project;
};

/// Parses a picks file; the project's probe path is `probe`. Errors name the file and line.
Expected<PicksFile> readPicksFile(const std::filesystem::path& path,
                                  const std::filesystem::path& probe);

}  // namespace relume::sample
