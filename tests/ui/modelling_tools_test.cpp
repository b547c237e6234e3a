// The modelling tools as state machines: synthetic mouse and key events on a synthetic room whose
// geometry is known, checking the project edits they make, the picks they record (probe-frame
// unit directions of the cursor), and that each action is exactly one undo step that undo
// restores exactly.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "support/input_events.h"
#include "ui/modelling/modelling_geometry.h"
#include "ui/modelling/modelling_tools.h"
#include "ui/modelling_document.h"
#include "ui/undo_stack.h"
#include "ui/viewer_settings.h"

namespace relume {
namespace {

constexpr int kW = 1280, kH = 720;
constexpr double kProbeHeight = 1.5;
const glm::dvec3 kCentre(0.0, 0.0, kProbeHeight);

// The room: x in [-2, 2], y in [-3, 3], z in [0, 2.5]; the probe upright (world_from_probe = I)
// at (0, 0, 1.5), so a world point's direction is normalize(p - centre).
glm::dvec3 dirTo(const glm::dvec3& p) { return glm::normalize(p - kCentre); }

ModelLine line(int id, Axis axis, glm::dvec3 a, glm::dvec3 b) {
  return {id, axis, dirTo(a), dirTo(b)};
}

ModelState calibratedRoom() {
  ModelState m;
  m.lines = {
      line(0, Axis::kX, {-1.5, 3, 0}, {1.5, 3, 0}),
      line(1, Axis::kX, {-1.5, 3, 2.5}, {1.5, 3, 2.5}),
      line(2, Axis::kX, {-1.5, -3, 0}, {1.5, -3, 0}),
      line(3, Axis::kY, {2, -2, 0}, {2, 2, 0}),
      line(4, Axis::kY, {-2, -2, 0}, {-2, 2, 0}),
      line(5, Axis::kY, {2, -2, 2.5}, {2, 2, 2.5}),
      line(6, Axis::kZ, {2, 3, 0.2}, {2, 3, 2.3}),
      line(7, Axis::kZ, {-2, 3, 0.2}, {-2, 3, 2.3}),
  };
  KnownDistance scale;
  scale.kind = ScaleKind::kProbeHeight;
  scale.metres = kProbeHeight;
  m.scale = scale;
  return m;
}

using test::button;
using test::cursor;
using test::key;

// The viewer's loop in miniature: a document on an undo stack, the solver, the tools.
struct Session {
  DocumentState doc;
  UndoStack<DocumentState> undo{doc};
  ModelSolver solver;
  ToolOptions options;
  ToolState state;
  Selection selection;
  ViewCamera camera;
  ToolFrame last;
  std::string said;  // the last message any frame gave
  bool said_error = false;

  explicit Session(ModelState model) {
    doc.model = std::move(model);
    undo = UndoStack<DocumentState>(doc);
    solver.update(doc.model);
  }
  const RoomSolution* solution() { return solver.update(doc.model); }
  void frame(const std::vector<InputEvent>& events, InputCapture capture = {}) {
    DocumentState edited = doc;
    last = handleToolInput(events, capture, kW, kH, camera, solution(), options, state, selection,
                           edited.model);
    if (!(edited == doc)) {
      undo.push(edited, last.merge_key);
      doc = edited;
    }
    if (!last.gesture_active) undo.endMerge();
    if (!last.message.empty()) said = last.message, said_error = last.message_is_error;
  }
  glm::vec2 pixelOf(const glm::dvec3& world) const {
    glm::vec2 p(-1.0f);
    EXPECT_TRUE(camera.project(glm::vec3(dirTo(world)), kW, kH, &p)) << "behind the camera";
    EXPECT_TRUE(p.x > 0 && p.y > 0 && p.x < kW && p.y < kH) << p.x << ", " << p.y;
    return p;
  }
  void click(const glm::dvec3& world) {
    const glm::vec2 p = pixelOf(world);
    frame({cursor(p), button(GLFW_PRESS, p)});
    frame({button(GLFW_RELEASE, p)});
  }
  // A drag in `steps` frames.
  void drag(glm::vec2 from, glm::vec2 to, int steps = 10) {
    frame({cursor(from), button(GLFW_PRESS, from)});
    for (int i = 1; i <= steps; ++i) frame({cursor(from + (to - from) * (float(i) / steps))});
    frame({button(GLFW_RELEASE, to)});
  }
};

double angleDeg(const glm::dvec3& a, const glm::dvec3& b) {
  return glm::degrees(
      std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0)));
}

TEST(ModellingTools, SyntheticRoomCalibrates) {
  ModelSolver solver;
  const RoomSolution* s = solver.update(calibratedRoom());
  ASSERT_NE(s, nullptr) << solver.error();
  EXPECT_NEAR(s->calibration.tilt_deg, 0.0, 1e-3);
  EXPECT_NEAR(s->probe_height.metres, kProbeHeight, 1e-6);
}

TEST(ModellingTools, LineDragDrawsOneLineOnTheChosenAxisAsOneUndoStep) {
  Session s{ModelState{}};
  s.options.tool = Tool::kLine;
  s.frame({key(GLFW_KEY_Y)});
  EXPECT_EQ(s.options.line_axis, Axis::kY);
  const glm::vec2 from(300, 400), to(700, 380);
  s.drag(from, to);
  ASSERT_EQ(s.doc.model.lines.size(), 1u);
  const ModelLine& l = s.doc.model.lines[0];
  EXPECT_EQ(l.axis, Axis::kY);
  // The picks are the camera's rays through the press and release pixels.
  EXPECT_LT(angleDeg(l.a, glm::dvec3(s.camera.rayDirection(from, kW, kH))), 1e-4);
  EXPECT_LT(angleDeg(l.b, glm::dvec3(s.camera.rayDirection(to, kW, kH))), 1e-4);
  EXPECT_NEAR(glm::length(l.a), 1.0, 1e-9);
  EXPECT_EQ(s.selection.line_id, l.id);
  EXPECT_EQ(s.undo.undoCount(), 1u);
  s.doc = s.undo.undo();
  EXPECT_TRUE(s.doc.model.lines.empty());
  s.doc = s.undo.redo();
  EXPECT_EQ(s.doc.model.lines.size(), 1u);
}

TEST(ModellingTools, AShortDragIsAClickThatSelects) {
  Session s{calibratedRoom()};
  s.options.tool = Tool::kLine;
  const size_t before = s.doc.model.lines.size();
  // The middle of line 0 (the far wall's floor edge).
  const glm::vec2 p = s.pixelOf({0.0, 3.0, 0.0});
  s.drag(p, p + glm::vec2(2, 0), 2);
  EXPECT_EQ(s.doc.model.lines.size(), before);
  EXPECT_EQ(s.selection.line_id, 0);
  EXPECT_EQ(s.undo.undoCount(), 0u);
}

TEST(ModellingTools, EndpointDragAdjustsTheLineInOneStepAndAxisKeysReassign) {
  Session s{calibratedRoom()};
  s.options.tool = Tool::kLine;
  const ModelState original = s.doc.model;
  const glm::vec2 end = s.pixelOf({1.5, 3.0, 0.0});  // line 0's b
  const glm::vec2 to = end + glm::vec2(30, 12);
  s.drag(end, to, 12);
  EXPECT_EQ(s.doc.model.lines.size(), original.lines.size());
  EXPECT_LT(angleDeg(s.doc.model.lines[0].b, glm::dvec3(s.camera.rayDirection(to, kW, kH))), 1e-4);
  EXPECT_EQ(s.doc.model.lines[0].a, original.lines[0].a);
  EXPECT_EQ(s.undo.undoCount(), 1u) << "a drag of 12 frames is one step";
  // A plain axis key only chooses the axis of the next lines; Shift reassigns the selected line,
  // another step.
  EXPECT_EQ(s.selection.line_id, 0);
  s.frame({key(GLFW_KEY_Z)});
  EXPECT_EQ(s.options.line_axis, Axis::kZ);
  EXPECT_EQ(s.doc.model.lines[0].axis, Axis::kX);
  EXPECT_EQ(s.undo.undoCount(), 1u);
  s.frame({key(GLFW_KEY_Z, GLFW_MOD_SHIFT)});
  EXPECT_EQ(s.doc.model.lines[0].axis, Axis::kZ);
  EXPECT_EQ(s.undo.undoCount(), 2u);
  // Ctrl+Z is the viewer's undo, not an axis.
  s.frame({key(GLFW_KEY_X, GLFW_MOD_CONTROL)});
  EXPECT_EQ(s.doc.model.lines[0].axis, Axis::kZ);
  s.doc = s.undo.undo();
  s.doc = s.undo.undo();
  EXPECT_EQ(s.doc.model, original) << "undo restores exactly";
}

TEST(ModellingTools, DeleteRemovesTheSelectedLine) {
  Session s{calibratedRoom()};
  s.options.tool = Tool::kLine;
  s.selection.line_id = 3;
  s.frame({key(GLFW_KEY_DELETE)});
  EXPECT_EQ(findLine(s.doc.model, 3), -1);
  EXPECT_EQ(s.doc.model.lines.size(), 7u);
  EXPECT_EQ(s.selection.line_id, -1);
  EXPECT_EQ(s.undo.undoCount(), 1u);
  // Keys typed into a text field are not the tools'.
  s.selection.line_id = 4;
  InputCapture typing;
  typing.text_input = true;
  s.frame({key(GLFW_KEY_DELETE)}, typing);
  EXPECT_EQ(s.doc.model.lines.size(), 7u);
}

TEST(ModellingTools, WallFromTwoFloorEdgeClicks) {
  Session s{calibratedRoom()};
  s.camera.pitch_deg = -20.0f;
  s.camera.fov_y_deg = 90.0f;
  s.options.tool = Tool::kWall;
  s.click({-1.0, 3.0, 0.0});
  EXPECT_TRUE(s.doc.model.primitives.empty());
  EXPECT_EQ(s.state.clicks.size(), 1u);
  // The preview follows the cursor along the floor.
  s.frame({cursor(s.pixelOf({0.5, 3.0, 0.0}))});
  EXPECT_EQ(s.last.preview.edges.size(), 1u);
  s.click({1.0, 3.0, 0.0});
  ASSERT_EQ(s.doc.model.primitives.size(), 2u);
  const Primitive& wall = s.doc.model.primitives[1];
  EXPECT_EQ(wall.kind, PrimitiveKind::kWall);
  EXPECT_EQ(s.doc.model.primitives[0].kind, PrimitiveKind::kFloor)
      << "the floor comes with the first wall";
  EXPECT_EQ(wall.wall_axis, Axis::kY) << "an edge along X bounds the plane y = const";
  ASSERT_EQ(wall.picks.size(), 2u);
  EXPECT_EQ(wall.picks[0].role, PickRole::kFloorEdge);
  EXPECT_EQ(wall.picks[1].role, PickRole::kFloorEdge);
  EXPECT_EQ(wall.material, materialNamed(s.doc.model, "walls"));
  EXPECT_EQ(s.undo.undoCount(), 1u);
  const RoomSolution* sol = s.solution();
  ASSERT_NE(sol, nullptr) << s.solver.error();
  const SolvedPrimitive* solved = solvedPrimitive(*sol, wall.id);
  ASSERT_NE(solved, nullptr);
  EXPECT_NEAR(solved->offset.metres, 3.0, 1e-4);
}

TEST(ModellingTools, PlacingToolsNeedACalibration) {
  Session s{ModelState{}};
  s.options.tool = Tool::kWall;
  s.frame({cursor({640, 500}), button(GLFW_PRESS, {640, 500})});
  EXPECT_TRUE(s.said_error);
  EXPECT_NE(s.said.find("calibration"), std::string::npos) << s.said;
  EXPECT_TRUE(s.doc.model.primitives.empty());
}

// Walls x = 2 and y = 3, placed through the tools.
Session roomWithWalls() {
  Session s{calibratedRoom()};
  s.camera.pitch_deg = -20.0f;
  s.camera.fov_y_deg = 90.0f;
  s.options.tool = Tool::kWall;
  s.click({-1.0, 3.0, 0.0});
  s.click({1.0, 3.0, 0.0});
  s.camera.yaw_deg = 90.0f;  // turn to face +X and keep modelling
  s.click({2.0, -1.0, 0.0});
  s.click({2.0, 1.0, 0.0});
  s.camera = ViewCamera{};
  return s;
}

// Looking down at the floor beside the probe with the box tool: where the box tests draw.
void lookDownWithBoxTool(Session& s) {
  s.camera.pitch_deg = -45.0f;
  s.camera.fov_y_deg = 90.0f;
  s.options.tool = Tool::kBox;
}

// A 0.9 x 1.0 x 0.8 m box on the floor from three clicks (two base corners, then the height);
// its id.
int drawBox(Session& s) {
  lookDownWithBoxTool(s);
  s.click({0.5, 1.0, 0.0});
  s.click({1.4, 2.0, 0.0});
  s.click({0.5, 1.0, 0.8});
  return s.doc.model.primitives.back().id;
}

TEST(ModellingTools, BoxFromThreeClicksWithLivePreview) {
  Session s = roomWithWalls();
  ASSERT_EQ(s.doc.model.primitives.size(), 3u);
  const size_t steps = s.undo.undoCount();
  lookDownWithBoxTool(s);
  s.options.snap_to_walls = true;
  s.click({0.5, 1.0, 0.0});
  s.frame({cursor(s.pixelOf({1.4, 2.0, 0.0}))});
  EXPECT_EQ(s.last.preview.edges.size(), 4u) << "the base follows the cursor";
  s.click({1.4, 2.0, 0.0});
  s.frame({cursor(s.pixelOf({0.5, 1.0, 0.8}))});
  EXPECT_EQ(s.last.preview.edges.size(), 12u) << "the whole box while choosing the height";
  EXPECT_EQ(s.undo.undoCount(), steps) << "nothing is committed before the third click";
  s.click({0.5, 1.0, 0.8});
  ASSERT_EQ(s.doc.model.primitives.size(), 4u);
  EXPECT_EQ(s.undo.undoCount(), steps + 1);
  const Primitive& box = s.doc.model.primitives.back();
  EXPECT_EQ(box.kind, PrimitiveKind::kBox);
  EXPECT_EQ(box.support.kind, SupportRef::Kind::kFloor);
  ASSERT_EQ(box.picks.size(), 3u);
  EXPECT_EQ(box.picks[0].role, PickRole::kCorner);
  EXPECT_EQ(box.picks[0].corner, 0);
  EXPECT_EQ(box.picks[1].corner, 1);
  EXPECT_EQ(box.picks[2].role, PickRole::kTop);
  EXPECT_EQ(box.picks[2].corner, 0) << "(0.5, 1) is the base corner nearest the probe";
  EXPECT_TRUE(box.snaps.empty()) << "60 cm from the nearest wall";
  const RoomSolution* sol = s.solution();
  ASSERT_NE(sol, nullptr) << s.solver.error();
  const SolvedPrimitive* solved = solvedPrimitive(*sol, box.id);
  ASSERT_NE(solved, nullptr);
  EXPECT_NEAR(solved->min.x, 0.5, 1e-3);
  EXPECT_NEAR(solved->min.y, 1.0, 1e-3);
  EXPECT_NEAR(solved->max.x, 1.4, 1e-3);
  EXPECT_NEAR(solved->max.y, 2.0, 1e-3);
  EXPECT_NEAR(solved->max.z, 0.8, 1e-3);
  EXPECT_NEAR(solved->min.z, 0.0, 1e-9);
}

TEST(ModellingTools, BoxNearAWallSnapsOntoIt) {
  Session s = roomWithWalls();
  lookDownWithBoxTool(s);
  s.click({1.3, 1.0, 0.0});
  s.click({1.95, 2.0, 0.0});
  s.click({1.3, 1.0, 0.6});
  ASSERT_EQ(s.doc.model.primitives.size(), 4u);
  const Primitive& box = s.doc.model.primitives.back();
  const int wall_x = s.doc.model.primitives[2].id;  // the wall x = 2
  ASSERT_EQ(s.doc.model.primitives[2].wall_axis, Axis::kX);
  ASSERT_EQ(box.snaps.size(), 1u);
  EXPECT_EQ(box.snaps[0].wall_id, wall_x);
  const RoomSolution* sol = s.solution();
  ASSERT_NE(sol, nullptr) << s.solver.error();
  const SolvedPrimitive* solved = solvedPrimitive(*sol, box.id);
  ASSERT_NE(solved, nullptr);
  const SolvedPrimitive* wall = solvedPrimitive(*sol, wall_x);
  ASSERT_NE(wall, nullptr);
  EXPECT_NEAR(solved->max.x, wall->offset.metres, 1e-6) << "the snapped side lies on the wall";
  // The clicks put the side 5 cm inside the wall: the joint solve meets in between.
  EXPECT_GT(wall->offset.metres, 1.95);
  EXPECT_LT(wall->offset.metres, 2.0);
  // Without snapping, the same clicks leave it 5 cm off the wall.
  Session t = roomWithWalls();
  t.camera = s.camera;
  t.options.tool = Tool::kBox;
  t.options.snap_to_walls = false;
  t.click({1.3, 1.0, 0.0});
  t.click({1.95, 2.0, 0.0});
  t.click({1.3, 1.0, 0.6});
  EXPECT_TRUE(t.doc.model.primitives.back().snaps.empty());
}

TEST(ModellingTools, EscapeCancelsAPlacement) {
  Session s = roomWithWalls();
  const ModelState before = s.doc.model;
  lookDownWithBoxTool(s);
  s.click({0.5, 1.0, 0.0});
  s.click({1.4, 2.0, 0.0});
  s.frame({key(GLFW_KEY_ESCAPE)});
  EXPECT_TRUE(s.state.clicks.empty());
  EXPECT_EQ(s.doc.model, before);
  // The next click starts a new base rather than finishing the cancelled box.
  s.click({0.5, 1.0, 0.0});
  EXPECT_EQ(s.state.clicks.size(), 1u);
  EXPECT_EQ(s.doc.model, before);
}

TEST(ModellingTools, RectangleOnTheWallUnderTheCursor) {
  Session s = roomWithWalls();
  s.camera.fov_y_deg = 90.0f;
  s.options.tool = Tool::kRectangle;
  s.click({-0.8, 3.0, 0.0 + 0.1});
  s.click({0.1, 3.0, 2.0});
  ASSERT_EQ(s.doc.model.primitives.size(), 4u);
  const Primitive& door = s.doc.model.primitives.back();
  EXPECT_EQ(door.kind, PrimitiveKind::kRectangle);
  EXPECT_EQ(door.support.kind, SupportRef::Kind::kWall);
  EXPECT_EQ(door.support.primitive_id, s.doc.model.primitives[1].id);
  EXPECT_EQ(door.material, materialNamed(s.doc.model, "openings"));
  const RoomSolution* sol = s.solution();
  ASSERT_NE(sol, nullptr) << s.solver.error();
  const SolvedPrimitive* solved = solvedPrimitive(*sol, door.id);
  ASSERT_NE(solved, nullptr);
  EXPECT_NEAR(solved->min.x, -0.8, 1e-3);
  EXPECT_NEAR(solved->max.x, 0.1, 1e-3);
  EXPECT_NEAR(solved->min.z, 0.1, 1e-3);
  EXPECT_NEAR(solved->max.z, 2.0, 1e-3);
}

TEST(ModellingTools, CeilingClickAddsAPickAndTheCeiling) {
  Session s = roomWithWalls();
  s.camera.pitch_deg = 25.0f;
  s.options.tool = Tool::kCeiling;
  s.click({0.3, 3.0, 2.5});
  const int ceiling = findPrimitiveOfKind(s.doc.model, PrimitiveKind::kCeiling);
  ASSERT_GE(ceiling, 0);
  const Primitive& wall = s.doc.model.primitives[1];
  ASSERT_EQ(wall.picks.size(), 3u);
  EXPECT_EQ(wall.picks[2].role, PickRole::kCeilingEdge);
  EXPECT_EQ(s.undo.undoCount(), 3u) << "two walls (one step each) and this click";
  const RoomSolution* sol = s.solution();
  ASSERT_NE(sol, nullptr) << s.solver.error();
  const SolvedPrimitive* solved = solvedPrimitive(*sol, s.doc.model.primitives[ceiling].id);
  ASSERT_NE(solved, nullptr);
  EXPECT_NEAR(solved->offset.metres, 2.5, 1e-3);
  // A second click adds a pick but no second ceiling.
  s.click({-0.5, 3.0, 2.5});
  int ceilings = 0;
  for (const Primitive& p : s.doc.model.primitives) ceilings += p.kind == PrimitiveKind::kCeiling;
  EXPECT_EQ(ceilings, 1);
}

TEST(ModellingTools, SelectClickAndPickDrag) {
  Session s = roomWithWalls();
  const int box_id = drawBox(s);
  s.options.tool = Tool::kSelect;
  s.selection = {};
  s.click({0.95, 1.5, 0.8});  // the middle of the box's top face
  EXPECT_EQ(s.selection.primitive_id, box_id);
  // Drag the top pick upwards: the box grows, in one step.
  const size_t steps = s.undo.undoCount();
  const glm::vec2 top = s.pixelOf({0.5, 1.0, 0.8});
  s.drag(top, s.pixelOf({0.5, 1.0, 1.0}), 8);
  EXPECT_EQ(s.undo.undoCount(), steps + 1);
  const RoomSolution* sol = s.solution();
  ASSERT_NE(sol, nullptr) << s.solver.error();
  EXPECT_NEAR(solvedPrimitive(*sol, box_id)->max.z, 1.0, 1e-3);
  // Delete it; undo brings it back exactly.
  const ModelState with_box = s.doc.model;
  s.frame({key(GLFW_KEY_DELETE)});
  EXPECT_EQ(findPrimitive(s.doc.model, box_id), -1);
  s.doc = s.undo.undo();
  EXPECT_EQ(s.doc.model, with_box);
}

TEST(ModellingTools, ScaleFromTwoFloorPoints) {
  Session s{calibratedRoom()};
  s.camera.pitch_deg = -30.0f;
  s.options.tool = Tool::kScale;
  s.options.scale_metres = 2.0;
  s.click({-1.0, 2.0, 0.0});
  s.click({1.0, 2.0, 0.0});
  ASSERT_TRUE(s.doc.model.scale.has_value());
  EXPECT_EQ(s.doc.model.scale->kind, ScaleKind::kTwoPoints);
  const RoomSolution* sol = s.solution();
  ASSERT_NE(sol, nullptr) << s.solver.error();
  EXPECT_NEAR(sol->probe_height.metres, kProbeHeight, 1e-3);
}

TEST(ModellingTools, RightDragTurnsTheViewInEveryTool) {
  std::vector<InputEvent> events = {
      button(GLFW_PRESS, {10, 10}, GLFW_MOUSE_BUTTON_RIGHT), cursor({20, 10}),
      button(GLFW_RELEASE, {20, 10}, GLFW_MOUSE_BUTTON_RIGHT), button(GLFW_PRESS, {30, 10})};
  const std::vector<InputEvent> line = viewEvents(events, Tool::kLine);
  ASSERT_EQ(line.size(), 3u);
  EXPECT_EQ(line[0].button, GLFW_MOUSE_BUTTON_LEFT);
  EXPECT_EQ(line[2].button, GLFW_MOUSE_BUTTON_LEFT);
  EXPECT_EQ(viewEvents(events, Tool::kNavigate).size(), 4u);
  // And the tools ignore the right button.
  Session s{ModelState{}};
  s.options.tool = Tool::kLine;
  s.frame(events);
  EXPECT_TRUE(s.state.drawing_line) << "only the left press starts a line";
  EXPECT_TRUE(s.doc.model.lines.empty());
}

TEST(ModellingTools, ToolKeysAndPressesOverThePanelsAreIgnored) {
  Session s{ModelState{}};
  s.frame({key(GLFW_KEY_B)});
  EXPECT_EQ(s.options.tool, Tool::kBox);
  s.frame({key(GLFW_KEY_L)});
  EXPECT_EQ(s.options.tool, Tool::kLine);
  InputCapture over_ui;
  over_ui.mouse_over_ui = true;
  s.frame({button(GLFW_PRESS, {100, 100})}, over_ui);
  EXPECT_FALSE(s.state.drawing_line);
}

TEST(ModellingTools, AZeroHeightBoxIsRefusedAndThePlacementStaysOpen) {
  Session s = roomWithWalls();
  const ModelState before = s.doc.model;
  lookDownWithBoxTool(s);
  s.click({0.5, 1.0, 0.0});
  s.click({1.4, 2.0, 0.0});
  s.click({0.5, 1.0, 0.0});  // the height click on the base corner itself: zero height
  EXPECT_TRUE(s.said_error);
  EXPECT_NE(s.said.find("height"), std::string::npos) << s.said;
  EXPECT_EQ(s.doc.model, before);
  EXPECT_EQ(s.state.clicks.size(), 2u) << "a better third click still finishes the box";
  s.click({0.5, 1.0, 0.5});
  EXPECT_EQ(s.doc.model.primitives.size(), before.primitives.size() + 1);
}

TEST(ModellingTools, BoxBaseMustBeOnTheFloorOrABoxTop) {
  Session s = roomWithWalls();
  s.camera.fov_y_deg = 90.0f;
  s.options.tool = Tool::kBox;
  s.click({0.0, 3.0, 1.2});  // on the far wall
  EXPECT_TRUE(s.said_error) << s.said;
  EXPECT_TRUE(s.state.clicks.empty());
}

TEST(ModellingTools, ABoxOnABoxStandsOnItsTop) {
  Session s = roomWithWalls();
  const int lower = drawBox(s);
  s.click({0.7, 1.3, 0.8});  // on the lower box's top
  s.click({1.1, 1.8, 0.8});
  s.click({0.7, 1.3, 1.1});
  ASSERT_EQ(s.doc.model.primitives.size(), 5u);
  const Primitive& upper = s.doc.model.primitives.back();
  EXPECT_EQ(upper.support.kind, SupportRef::Kind::kBoxTop);
  EXPECT_EQ(upper.support.primitive_id, lower);
  const RoomSolution* sol = s.solution();
  ASSERT_NE(sol, nullptr) << s.solver.error();
  const SolvedPrimitive* solved = solvedPrimitive(*sol, upper.id);
  ASSERT_NE(solved, nullptr);
  EXPECT_NEAR(solved->min.z, 0.8, 1e-3);
  EXPECT_NEAR(solved->max.z, 1.1, 1e-3);
  // Deleting the lower box takes the upper one with it, in one step; undo restores both.
  const ModelState both = s.doc.model;
  s.selection = {-1, lower};
  s.frame({key(GLFW_KEY_DELETE)});
  EXPECT_EQ(s.doc.model.primitives.size(), 3u);
  s.doc = s.undo.undo();
  EXPECT_EQ(s.doc.model, both);
}

TEST(ModellingTools, SwitchingToolsCancelsAPlacement) {
  Session s = roomWithWalls();
  s.camera.fov_y_deg = 90.0f;
  s.options.tool = Tool::kRectangle;
  s.click({-0.8, 3.0, 0.1});
  EXPECT_EQ(s.state.clicks.size(), 1u);
  s.frame({key(GLFW_KEY_B)});
  EXPECT_EQ(s.options.tool, Tool::kBox);
  EXPECT_TRUE(s.state.clicks.empty());
}

TEST(ModellingTools, CeilingClickWithoutAWallIsAnError) {
  Session s{calibratedRoom()};
  s.camera.pitch_deg = 25.0f;
  s.options.tool = Tool::kCeiling;
  s.click({0.3, 3.0, 2.5});
  EXPECT_TRUE(s.said_error) << s.said;
  EXPECT_EQ(findPrimitiveOfKind(s.doc.model, PrimitiveKind::kCeiling), -1);
}

TEST(ModellingTools, SelectOnNothingClearsTheSelection) {
  Session s = roomWithWalls();
  s.options.tool = Tool::kSelect;
  s.camera.pitch_deg = 60.0f;  // the open ceiling: no primitive there
  s.selection = {-1, s.doc.model.primitives[1].id};
  s.click({0.0, 0.5, 2.5});
  EXPECT_EQ(s.selection.primitive_id, -1);
  // A click on the far wall selects it.
  s.camera = ViewCamera{};
  s.click({0.5, 3.0, 1.0});
  EXPECT_EQ(s.selection.primitive_id, s.doc.model.primitives[1].id);
}

TEST(ModellingTools, TurningTheCameraKeepsThePicksInPlace) {
  // The same world point clicked from two views gives the same pick direction.
  Session a{calibratedRoom()}, b{calibratedRoom()};
  a.options.tool = b.options.tool = Tool::kScale;
  a.camera.pitch_deg = -30.0f;
  b.camera.yaw_deg = 25.0f;
  b.camera.pitch_deg = -40.0f;
  b.camera.fov_y_deg = 90.0f;
  for (Session* s : {&a, &b}) {
    s->click({-1.0, 2.0, 0.0});
    s->click({1.0, 2.0, 0.0});
  }
  ASSERT_TRUE(a.doc.model.scale && b.doc.model.scale);
  EXPECT_LT(angleDeg(a.doc.model.scale->pick_a, b.doc.model.scale->pick_a), 1e-3);
  EXPECT_LT(angleDeg(a.doc.model.scale->pick_b, b.doc.model.scale->pick_b), 1e-3);
}

}  // namespace
}  // namespace relume
