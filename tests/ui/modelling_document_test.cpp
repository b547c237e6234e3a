// The modelling document: fresh ids, deletes that leave no dangling reference, material groups,
// and the solver cache that re-solves only when the model changes.
#include "ui/modelling_document.h"

#include <gtest/gtest.h>

#include "ui/undo_stack.h"

namespace relume {
namespace {

Primitive make(int id, PrimitiveKind kind, SupportRef support = {}) {
  Primitive p;
  p.id = id;
  p.kind = kind;
  p.support = support;
  return p;
}

ModelState room() {
  ModelState m;
  m.primitives.push_back(make(0, PrimitiveKind::kFloor));
  Primitive wall = make(1, PrimitiveKind::kWall);
  wall.picks = {{{0, 1, -1}, PickRole::kFloorEdge, 0}, {{0, 1, 1}, PickRole::kCeilingEdge, 0}};
  m.primitives.push_back(wall);
  m.primitives.push_back(make(2, PrimitiveKind::kCeiling));
  m.primitives.push_back(make(3, PrimitiveKind::kRectangle, {SupportRef::Kind::kWall, 1}));
  Primitive box = make(4, PrimitiveKind::kBox);
  box.snaps = {{1}};
  box.material = 4;
  m.primitives.push_back(box);
  m.primitives.push_back(make(5, PrimitiveKind::kBox, {SupportRef::Kind::kBoxTop, 4}));
  m.primitives.push_back(make(6, PrimitiveKind::kRectangle, {SupportRef::Kind::kBoxTop, 5}));
  m.primitives.push_back(make(7, PrimitiveKind::kRectangle, {SupportRef::Kind::kCeiling, -1}));
  m.lines = {{0, Axis::kX, {0, 1, 0}, {1, 1, 0}}, {4, Axis::kY, {1, 0, 0}, {1, 1, 0}}};
  return m;
}

TEST(ModellingDocument, FreshIdsAreUnused) {
  const ModelState m = room();
  EXPECT_EQ(nextPrimitiveId(m), 8);
  EXPECT_EQ(nextLineId(m), 5);
  EXPECT_EQ(nextPrimitiveId(ModelState{}), 0);
  EXPECT_EQ(findPrimitive(m, 5), 5);
  EXPECT_EQ(findLine(m, 4), 1);
  EXPECT_EQ(findLine(m, 1), -1);
}

TEST(ModellingDocument, DeletingABoxTakesWhatStandsOnItTransitively) {
  ModelState m = room();
  const std::string text = deletePrimitive(m, 4);
  EXPECT_EQ(findPrimitive(m, 4), -1);
  EXPECT_EQ(findPrimitive(m, 5), -1) << "the box on its top";
  EXPECT_EQ(findPrimitive(m, 6), -1) << "the rectangle on that box";
  EXPECT_GE(findPrimitive(m, 3), 0);
  EXPECT_NE(text.find("2 primitives on it"), std::string::npos) << text;
}

TEST(ModellingDocument, DeletingAWallRemovesItsSnapsAndItsRectangles) {
  ModelState m = room();
  deletePrimitive(m, 1);
  EXPECT_EQ(findPrimitive(m, 3), -1);
  EXPECT_TRUE(m.primitives[findPrimitive(m, 4)].snaps.empty());
}

TEST(ModellingDocument, DeletingTheCeilingRemovesTheCeilingEdgePicks) {
  ModelState m = room();
  const std::string text = deletePrimitive(m, 2);
  EXPECT_EQ(findPrimitive(m, 7), -1) << "the rectangle on the ceiling";
  const Primitive& wall = m.primitives[findPrimitive(m, 1)];
  ASSERT_EQ(wall.picks.size(), 1u);
  EXPECT_EQ(wall.picks[0].role, PickRole::kFloorEdge);
  EXPECT_NE(text.find("ceiling-edge pick"), std::string::npos) << text;
  EXPECT_TRUE(deletePrimitive(m, 99).empty());
}

TEST(ModellingDocument, DeletingAMaterialRemapsThePrimitives) {
  ModelState m = room();
  ASSERT_EQ(m.materials.size(), 5u);
  m.primitives[0].material = 2;
  deleteMaterial(m, 1);
  EXPECT_EQ(m.materials.size(), 4u);
  EXPECT_EQ(m.primitives[0].material, 1) << "later groups shift down";
  EXPECT_EQ(m.primitives[findPrimitive(m, 4)].material, 3);
  deleteMaterial(m, 1);
  EXPECT_EQ(m.primitives[0].material, 0) << "users of the deleted group take group 0";
  while (m.materials.size() > 1) deleteMaterial(m, 0);
  deleteMaterial(m, 0);
  EXPECT_EQ(m.materials.size(), 1u) << "the last group stays";
}

TEST(ModellingDocument, DefaultMaterials) {
  const ModelState m;
  EXPECT_EQ(m.materials[defaultMaterialFor(m, PrimitiveKind::kWall, {})].name, "walls");
  EXPECT_EQ(
      m.materials[defaultMaterialFor(m, PrimitiveKind::kRectangle, {SupportRef::Kind::kWall, 1})]
          .name,
      "openings");
  EXPECT_EQ(m.materials[defaultMaterialFor(m, PrimitiveKind::kBox, {})].name, "furniture");
}

TEST(ModellingDocument, ProjectRoundTrip) {
  Project p;
  p.probe.path = "/x/probe.exr";
  const ModelState m = room();
  const Project q = projectWithModel(p, m);
  EXPECT_EQ(q.probe, p.probe);
  EXPECT_EQ(modelOfProject(q), m);
}

TEST(ModellingDocument, EveryEditIsOneUndoStepAndUndoRestoresExactly) {
  DocumentState doc;
  doc.model = room();
  UndoStack<DocumentState> undo(doc);
  std::vector<DocumentState> states = {doc};
  auto edit = [&](auto change) {
    DocumentState next = undo.current();
    change(next);
    ASSERT_TRUE(undo.push(next));
    undo.endMerge();
    states.push_back(next);
  };
  edit([](DocumentState& d) { d.model.lines[0].axis = Axis::kZ; });
  edit([](DocumentState& d) { deletePrimitive(d.model, 4); });
  edit([](DocumentState& d) { d.model.materials[0].name = "parquet"; });
  edit([](DocumentState& d) { d.model.scale = KnownDistance{ScaleKind::kFloorToCeiling, 2.4}; });
  edit([](DocumentState& d) { d.settings.camera.yaw_deg = 30.0f; });
  EXPECT_EQ(undo.undoCount(), 5u);
  for (size_t i = states.size() - 1; i > 0; --i) {
    EXPECT_EQ(undo.current(), states[i]);
    undo.undo();
  }
  EXPECT_EQ(undo.current(), states[0]);
}

TEST(ModellingDocument, SolverSaysWhatIsMissingAndCachesBySnapshot) {
  ModelSolver solver;
  ModelState m;
  EXPECT_EQ(solver.update(m), nullptr);
  EXPECT_NE(solver.error().find("two lines on each of two axes"), std::string::npos)
      << solver.error();
  const int solves = solver.solveCount();
  solver.update(m);
  EXPECT_EQ(solver.solveCount(), solves) << "the same model is not solved again";
}

}  // namespace
}  // namespace relume
