// What the modelling overlay draws, headless: lines in their axis colours, a flagged line
// banded, the vanishing extension on request, the wireframe of a solved box clipped at the near
// plane (nothing of it when it is behind the viewer), the selection and the cursor cross.
#include "ui/modelling/overlay_shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace relume {
namespace {

constexpr int kW = 1000, kH = 600;

struct Scene {
  ModelState model;
  RoomSolution solution;
  ToolOptions options;
  OverlayInput input() const {
    OverlayInput in;
    in.width = kW;
    in.height = kH;
    in.model = &model;
    in.solution = &solution;
    in.options = &options;
    return in;
  }
};

Scene scene() {
  Scene s;
  s.model.lines = {{0, Axis::kX, glm::normalize(glm::dvec3(-0.3, 1, 0.1)),
                    glm::normalize(glm::dvec3(0.3, 1, 0.1))},
                   {1, Axis::kY, glm::normalize(glm::dvec3(-0.4, 1, -0.2)),
                    glm::normalize(glm::dvec3(-0.2, 2, -0.2))},
                   {2, Axis::kZ, glm::normalize(glm::dvec3(0.3, 1, -0.2)),
                    glm::normalize(glm::dvec3(0.3, 1, 0.2))}};
  Primitive box;
  box.id = 7;
  box.kind = PrimitiveKind::kBox;
  box.material = materialNamed(s.model, "furniture");
  s.model.primitives.push_back(box);
  s.solution.world_from_probe = glm::dmat3(1.0);
  s.solution.probe_height.metres = 1.5;
  s.solution.calibration.lines.resize(3);
  SolvedPrimitive solved;
  solved.id = 7;
  solved.kind = PrimitiveKind::kBox;
  solved.min = {-0.5, 3.0, 0.0};
  solved.max = {0.5, 4.0, 0.9};
  s.solution.primitives.push_back(solved);
  return s;
}

int countColour(const std::vector<OverlayShape>& shapes, uint32_t colour,
                OverlayShape::Kind kind = OverlayShape::Kind::kSegment) {
  return static_cast<int>(std::count_if(shapes.begin(), shapes.end(), [&](const OverlayShape& s) {
    return s.colour == colour && s.kind == kind;
  }));
}

uint32_t furniture(const Scene& s) {
  const glm::vec3 c = s.model.materials[materialNamed(s.model, "furniture")].display_colour;
  auto byte = [](float v) { return static_cast<int>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
  return rgba(byte(c.r), byte(c.g), byte(c.b), 220);
}

TEST(OverlayShapes, LinesInTheirAxisColoursAndTheBoxWireframe) {
  const Scene s = scene();
  const std::vector<OverlayShape> shapes = buildModellingOverlay(s.input());
  EXPECT_EQ(countColour(shapes, axisColour(Axis::kX)), 1);
  EXPECT_EQ(countColour(shapes, axisColour(Axis::kY)), 1);
  EXPECT_EQ(countColour(shapes, axisColour(Axis::kZ)), 1);
  // The X line's segment runs between its projected ends.
  const auto x = std::find_if(shapes.begin(), shapes.end(), [](const OverlayShape& sh) {
    return sh.colour == axisColour(Axis::kX);
  });
  glm::vec2 a, b;
  ASSERT_TRUE(ViewCamera{}.project(glm::vec3(s.model.lines[0].a), kW, kH, &a));
  ASSERT_TRUE(ViewCamera{}.project(glm::vec3(s.model.lines[0].b), kW, kH, &b));
  EXPECT_LT(glm::length(x->a - a), 1e-3f);
  EXPECT_LT(glm::length(x->b - b), 1e-3f);
  EXPECT_EQ(countColour(shapes, furniture(s)), 12) << "a box in front: all 12 edges";
  EXPECT_EQ(countColour(shapes, rgba(255, 150, 0, 200)), 0) << "nothing flagged";
}

TEST(OverlayShapes, AFlaggedLineIsBandedAndTheVanishingExtensionIsOptional) {
  Scene s = scene();
  s.solution.calibration.lines[1].likely_misassigned = true;
  std::vector<OverlayShape> shapes = buildModellingOverlay(s.input());
  EXPECT_EQ(countColour(shapes, rgba(255, 150, 0, 200)), 1);
  EXPECT_EQ(countColour(shapes, axisColour(Axis::kX, 90)), 0);
  VanishingDirection v;
  v.axis = Axis::kX;
  v.dir_in_probe = {1.0, 0.0, 0.0};
  s.solution.calibration.axes[0] = v;
  s.options.show_vanishing = true;
  shapes = buildModellingOverlay(s.input());
  EXPECT_EQ(countColour(shapes, axisColour(Axis::kX, 90)), 1);
}

TEST(OverlayShapes, AWireframeBehindTheViewerIsNotDrawnAndOneAcrossItIsClipped) {
  Scene s = scene();
  OverlayInput in = s.input();
  in.camera.yaw_deg = 180.0f;  // facing away from the box
  EXPECT_EQ(countColour(buildModellingOverlay(in), furniture(s)), 0);
  // A long box reaching from in front to behind the probe: its visible parts only, finite and
  // within the guard band.
  s.solution.primitives[0].min = {-0.5, -4.0, 0.0};
  s.solution.primitives[0].max = {0.5, 4.0, 0.9};
  in = s.input();
  const std::vector<OverlayShape> shapes = buildModellingOverlay(in);
  const int drawn = countColour(shapes, furniture(s));
  EXPECT_GT(drawn, 0);
  EXPECT_LT(drawn, 12) << "the edges entirely behind are dropped";
  for (const OverlayShape& sh : shapes) {
    EXPECT_TRUE(std::isfinite(sh.a.x + sh.a.y + sh.b.x + sh.b.y));
    EXPECT_LE(std::abs(sh.a.x), 3.0f * kW);
    EXPECT_LE(std::abs(sh.b.y), 3.0f * kH);
  }
}

TEST(OverlayShapes, SelectionAndCursor) {
  Scene s = scene();
  OverlayInput in = s.input();
  in.cursor = {500, 300};
  in.cursor_known = true;
  auto cursorShapes = [](const std::vector<OverlayShape>& shapes) {
    return std::count_if(shapes.begin(), shapes.end(),
                         [](const OverlayShape& sh) { return sh.cursor; });
  };
  EXPECT_EQ(cursorShapes(buildModellingOverlay(in)), 0) << "no cross in Navigate";
  s.options.tool = Tool::kLine;
  EXPECT_EQ(cursorShapes(buildModellingOverlay(in)), 4);
  // The selected box: its edges get a white outline under them.
  in.selection.primitive_id = 7;
  EXPECT_EQ(countColour(buildModellingOverlay(in), rgba(255, 255, 255, 230)), 12);
}

TEST(OverlayShapes, NoSolutionMeansNoWireframeButTheLines) {
  Scene s = scene();
  OverlayInput in = s.input();
  in.solution = nullptr;
  const std::vector<OverlayShape> shapes = buildModellingOverlay(in);
  EXPECT_EQ(countColour(shapes, furniture(s)), 0);
  EXPECT_EQ(countColour(shapes, axisColour(Axis::kY)), 1);
}

}  // namespace
}  // namespace relume
