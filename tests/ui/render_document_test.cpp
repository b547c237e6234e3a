// Render mode's document, headless (ui/render/render_edits.h, ui/project_session.h): objects
// dropped on a synthetic room's floor through the pick ray of a window pixel, named uniquely;
// a drop is one undo step that undo and redo take away and bring back, and it leaves the model
// (what the estimate compares) as it was; the augmentation is unsaved work, saved into the
// project and restored on opening; the hit test of a placed, turned and scaled object; the
// bundled furniture found in samples/.
#include <gtest/gtest.h>

#include <filesystem>

#include <glm/geometric.hpp>

#include "support/solved_rooms.h"
#include "support/test_support.h"
#include "ui/modelling_document.h"
#include "ui/project_session.h"
#include "ui/render/render_edits.h"
#include "ui/undo_stack.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// A 4 x 3 x 2.5 m room, the probe 1.3 m above the origin.
PlacementScene testRoom() {
  RoomSolution solution;
  solution.probe_height.metres = 1.3;
  std::vector<Primitive> primitives;
  const std::vector<MaterialGroup> materials = {{"floor"}, {"ceiling"}, {"walls"}};
  const SupportRef floor{SupportRef::Kind::kFloor, -1};
  using K = PrimitiveKind;
  test::addSolvedPrimitive(&solution, &primitives, 1, K::kFloor, 0, {-2, -1.5, 0}, {2, 1.5, 0},
                           floor, Axis::kX, 0.0);
  test::addSolvedPrimitive(&solution, &primitives, 2, K::kCeiling, 1, {-2, -1.5, 2.5},
                           {2, 1.5, 2.5}, floor, Axis::kX, 2.5);
  test::addSolvedPrimitive(&solution, &primitives, 3, K::kWall, 2, {-2, -1.5, 0}, {-2, 1.5, 2.5},
                           floor, Axis::kX, -2.0);
  test::addSolvedPrimitive(&solution, &primitives, 4, K::kWall, 2, {2, -1.5, 0}, {2, 1.5, 2.5},
                           floor, Axis::kX, 2.0);
  test::addSolvedPrimitive(&solution, &primitives, 5, K::kWall, 2, {-2, -1.5, 0}, {2, -1.5, 2.5},
                           floor, Axis::kY, -1.5);
  test::addSolvedPrimitive(&solution, &primitives, 6, K::kWall, 2, {-2, 1.5, 0}, {2, 1.5, 2.5},
                           floor, Axis::kY, 1.5);
  Expected<RoomMesh> room = buildRoomMesh(solution, primitives, materials);
  EXPECT_TRUE(room) << room.error().message;
  Expected<PlacementScene> scene = PlacementScene::build(*room);
  EXPECT_TRUE(scene) << scene.error().message;
  return std::move(*scene);
}

ObjectSource sphere() {
  ObjectSource s;
  s.kind = ObjectSource::Kind::kSphere;
  s.radius_m = 0.2;
  s.albedo = glm::vec3(0.6f, 0.5f, 0.4f);
  return s;
}

TEST(RenderDocument, ThePickRayStartsAtTheProbeCentreThroughThePixel) {
  ProbePose pose;
  pose.centre_in_world = {0.5, -0.25, 1.3};
  ViewCamera camera;
  camera.yaw_deg = 30.0f;
  camera.pitch_deg = -40.0f;
  const PickRay ray = pickRayAt(camera, {200.0f, 300.0f}, {800, 600}, pose);
  EXPECT_EQ(ray.origin, pose.centre_in_world);
  const glm::dvec3 expected(camera.rayDirection({200.0f, 300.0f}, 800, 600));
  EXPECT_NEAR(glm::distance(ray.direction, expected), 0.0, 1e-6);
}

TEST(RenderDocument, NamesAreUniquePerKind) {
  Augmentation a;
  EXPECT_EQ(nextObjectName(a, sphere()), "sphere 1");
  a.objects.push_back({"sphere 1", sphere()});
  a.objects.push_back({"sphere 3", sphere()});
  EXPECT_EQ(nextObjectName(a, sphere()), "sphere 2");
  ObjectSource box;
  box.kind = ObjectSource::Kind::kBox;
  EXPECT_EQ(nextObjectName(a, box), "box 1");
  ObjectSource file;
  file.kind = ObjectSource::Kind::kFile;
  file.path = "/somewhere/armchair2.obj";
  EXPECT_EQ(nextObjectName(a, file), "armchair2 1");
  EXPECT_EQ(findObject(a, "sphere 3"), 1);
  EXPECT_EQ(findObject(a, "sphere 2"), -1);
}

// A drop on the floor is one undo step; undo takes it away, redo brings it back; the model the
// estimate compares is untouched.
TEST(RenderDocument, ADropIsOneUndoStepAndLeavesTheModel) {
  const PlacementScene room = testRoom();
  const ObjectMesh mesh = makeSphereObject(0.2, glm::vec3(0.6f));
  const glm::dvec3 probe(0.0, 0.0, 1.3), target(1.0, 0.5, 0.0);
  const Expected<Placement> placed =
      placeObject(room, {probe, target - probe}, boundsOf(mesh), 0.0, 1.0);
  ASSERT_TRUE(placed) << placed.error().message;
  EXPECT_NEAR(glm::distance(placed->position_m, target), 0.0, 1e-9);

  DocumentState doc;
  UndoStack<DocumentState> undo(doc);
  DocumentState edited = doc;
  const int index = dropObject(edited.augmentation, sphere(), *placed);
  EXPECT_EQ(index, 0);
  EXPECT_EQ(edited.augmentation.objects[0].name, "sphere 1");
  EXPECT_TRUE(edited.model == doc.model) << "a drop is no modelling edit";
  ASSERT_TRUE(undo.push(edited));
  doc = edited;
  EXPECT_EQ(undo.undoCount(), 1u);
  doc = undo.undo();
  EXPECT_TRUE(doc.augmentation.objects.empty());
  doc = undo.redo();
  ASSERT_EQ(doc.augmentation.objects.size(), 1u);
  EXPECT_NEAR(glm::distance(doc.augmentation.objects[0].position_m, target), 0.0, 1e-9);

  // A drag along the floor merges into one step.
  for (double x : {1.1, 1.2, 1.3}) {
    DocumentState moved = doc;
    const glm::dvec3 to(x, 0.5, 0.0);
    const Expected<Placement> m =
        moveOnSupport(room, 0.0, {probe, to - probe}, boundsOf(mesh), 0.0, 1.0);
    ASSERT_TRUE(m) << m.error().message;
    moved.augmentation.objects[0].position_m = m->position_m;
    undo.push(moved, "render drag sphere 1");
    doc = moved;
  }
  undo.endMerge();
  EXPECT_EQ(undo.undoCount(), 2u);
  EXPECT_NEAR(doc.augmentation.objects[0].position_m.x, 1.3, 1e-9);
  doc = undo.undo();
  EXPECT_NEAR(doc.augmentation.objects[0].position_m.x, 1.0, 1e-9);
}

// The augmentation is unsaved work, goes into the project and comes back on opening.
TEST(RenderDocument, TheAugmentationIsSavedAndRestored) {
  const fs::path file = test::outputDir() / "augmented.relume.json";
  DocumentState doc;
  doc.settings.probe.path = test::samplePath("probes/interior.exr");
  ProjectSession session = newProjectSession(doc.settings.probe, nullptr);
  EXPECT_FALSE(hasUnsavedChanges(session, doc));
  PlacedObject ball{"sphere 1", sphere(), {1.0, 0.5, 0.0}, 30.0, 1.5};
  doc.augmentation.objects.push_back(ball);
  PlacedObject chair;
  chair.name = "armchair2 1";
  chair.source.kind = ObjectSource::Kind::kFile;
  chair.source.path = test::samplePath("furniture/armchair2/armchair2.obj");
  chair.source.import.metres_per_unit = 0.01;
  chair.source.import.up = UpAxis::kY;
  chair.position_m = {-1.0, 0.2, 0.0};
  doc.augmentation.objects.push_back(chair);
  doc.augmentation.settings.lights = 3;
  doc.augmentation.settings.mode = ShadingMode::kFast;
  doc.augmentation.settings.shadow_scale = 1;
  EXPECT_TRUE(hasUnsavedChanges(session, doc)) << "an object is unsaved work";
  EXPECT_TRUE(autosaveDue(session, doc, /*force=*/true));
  const Status saved = saveProjectTo(session, doc, file);
  ASSERT_TRUE(saved.ok()) << saved.message();
  EXPECT_FALSE(hasUnsavedChanges(session, doc));
  Expected<OpenedProject> opened = openProjectFile(file, ViewerSettings{});
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  EXPECT_TRUE(opened->doc.augmentation == doc.augmentation);
  EXPECT_FALSE(hasUnsavedChanges(opened->session, opened->doc));
  // Moving an object afterwards is unsaved again.
  opened->doc.augmentation.objects[0].yaw_deg = 45.0;
  EXPECT_TRUE(hasUnsavedChanges(opened->session, opened->doc));
}

TEST(RenderDocument, HitTestOfAPlacedTurnedScaledObject) {
  PlacedObject o{"box 1", {}, {1.0, 0.0, 0.0}, 45.0, 2.0};
  const ObjectBounds bounds{{-0.25, -0.25, 0.0}, {0.25, 0.25, 0.5}};  // 1 m cube once scaled
  const glm::dvec3 probe(0.0, 0.0, 1.3);
  EXPECT_TRUE(hitObject({probe, glm::dvec3(1.0, 0.0, 0.5) - probe}, o, bounds).has_value());
  // Turned 45 degrees, the corner reaches sqrt(0.5) = 0.707 m from the centre along x.
  EXPECT_TRUE(hitObject({{-5.0, 0.0, 0.2}, {1.0, 0.0, 0.0}}, o, bounds).has_value());
  EXPECT_NEAR(*hitObject({{-5.0, 0.0, 0.2}, {1.0, 0.0, 0.0}}, o, bounds), 6.0 - std::sqrt(0.5),
              1e-9);
  EXPECT_FALSE(hitObject({{-5.0, 0.8, 0.2}, {1.0, 0.0, 0.0}}, o, bounds).has_value());
  EXPECT_FALSE(hitObject({probe, glm::dvec3(-1.0, 0.0, 0.0) - probe}, o, bounds).has_value());
}

TEST(RenderDocument, TheBundledFurnitureIsInCentimetresYUp) {
  const std::vector<LibraryItem> items = bundledFurniture(test::samplePath(""));
  ASSERT_GE(items.size(), 3u);
  EXPECT_EQ(items[0].label, "armchair2");
  for (const LibraryItem& item : items) {
    EXPECT_EQ(item.source.kind, ObjectSource::Kind::kFile);
    EXPECT_TRUE(item.source.path.is_absolute());
    EXPECT_TRUE(fs::exists(item.source.path));
    EXPECT_EQ(item.source.import.metres_per_unit, 0.01);
    EXPECT_EQ(item.source.import.up, UpAxis::kY);
  }
  EXPECT_TRUE(bundledFurniture("/no/such/folder").empty());
}

}  // namespace
}  // namespace relume
