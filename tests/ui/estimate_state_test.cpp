// The Estimate step's headless side (ui/estimate_state.h) and the document fields it reads: the
// radiometry settings and an imported mesh go through modelOfProject / projectWithModel (so they
// are saved and undone with the model) without making the modelling solver re-solve; why an
// estimate cannot start; a small imported room estimated through the background job; a cancel
// from the progress callback; staleness; and the default probe placement in an imported mesh.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include <glm/geometric.hpp>

#include "reconstruct/probe/latlong.h"
#include "reconstruct/probe/probe_source.h"
#include "support/test_support.h"
#include "ui/estimate/estimate_state.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

// A 4 x 4 x 2.5 m room, faces inward, a brighter ceiling material ("lamp") in its middle.
fs::path writeBoxRoom(const fs::path& dir) {
  const fs::path obj = dir / "box_room.obj";
  std::ofstream(dir / "box_room.mtl") << "newmtl floor\nKd 0.4 0.3 0.2\nnewmtl wall\nKd 0.7 0.7 "
                                         "0.6\nnewmtl ceiling\nKd 0.8 0.8 0.8\nnewmtl lamp\nKd "
                                         "1 1 1\n";
  std::ofstream out(obj);
  out << "mtllib box_room.mtl\n";
  out << "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\n"
         "v -2 -2 2.5\nv 2 -2 2.5\nv 2 2 2.5\nv -2 2 2.5\n"
         "v -0.5 -0.5 2.5\nv 0.5 -0.5 2.5\nv 0.5 0.5 2.5\nv -0.5 0.5 2.5\n";
  out << "usemtl floor\nf 1 2 3 4\n";
  out << "usemtl wall\nf 1 4 8 5\nf 3 2 6 7\nf 2 1 5 6\nf 4 3 7 8\n";
  // The ceiling around the lamp (four quads) and the lamp, all facing down.
  out << "usemtl ceiling\nf 5 8 12 9\nf 8 7 11 12\nf 7 6 10 11\nf 6 5 9 10\n";
  out << "usemtl lamp\nf 9 12 11 10\n";
  return obj;
}

// A lat-long map of the room seen from (0, 0, 1.2): the lamp straight up bright, the rest grey.
std::shared_ptr<const EnvironmentMap> roomMap() {
  auto map = std::make_shared<EnvironmentMap>();
  const int w = 256, h = 128;
  map->radiance = Image(w, h);
  map->confidence = ScalarImage(w, h, 1.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const glm::vec3 d = latlong::directionFromPixel(x, y, w, h);
      const bool lamp =
          d.z > 0.0f && std::abs(d.x / d.z) * 1.3f < 0.5f && std::abs(d.y / d.z) * 1.3f < 0.5f;
      map->radiance.at(x, y) = lamp ? glm::vec3(20.0f) : glm::vec3(d.z < 0 ? 0.2f : 0.35f);
    }
  }
  return map;
}

Project boxRoomProject(const fs::path& dir) {
  Project project;
  project.probe.path = dir / "probe.exr";  // not read: the map is handed over
  ProjectRoomMesh room;
  room.path = writeBoxRoom(dir);
  room.probe_centre_m = glm::dvec3(0.0, 0.0, 1.2);
  project.room_mesh = room;
  project.radiometry.patch_area_m2 = 0.5;
  project.radiometry.min_patch_area_m2 = 0.1;
  project.radiometry.rays_per_patch = 16;
  project.radiometry.max_iterations = 5;
  project.radiometry.volume_resolution = 2;
  project.radiometry.volume_rays = 16;
  return project;
}

TEST(EstimateState, SettingsAndImportedMeshTravelWithTheModel) {
  Project project;
  project.radiometry.rays_per_patch = 77;
  project.room_mesh = ProjectRoomMesh{};
  project.room_mesh->metres_per_unit = 0.01;
  const ModelState model = modelOfProject(project);
  EXPECT_EQ(model.radiometry.rays_per_patch, 77);
  ASSERT_TRUE(model.room_mesh.has_value());
  EXPECT_EQ(model.room_mesh->metres_per_unit, 0.01);
  const Project back = projectWithModel(Project{}, model);
  EXPECT_EQ(back.radiometry, project.radiometry);
  EXPECT_EQ(back.room_mesh, project.room_mesh);
}

TEST(EstimateState, ASettingsEditDoesNotReSolveTheModel) {
  // Two lines on each of X and Y: enough to be solved (whatever the solve says).
  ModelState model;
  auto line = [&](int id, Axis axis, glm::dvec3 a, glm::dvec3 b) {
    model.lines.push_back({id, axis, glm::normalize(a), glm::normalize(b)});
  };
  line(0, Axis::kX, {-0.5, 1.0, 0.3}, {0.5, 1.0, 0.3});
  line(1, Axis::kX, {-0.5, 1.0, -0.3}, {0.5, 1.0, -0.3});
  line(2, Axis::kY, {1.0, -0.5, 0.3}, {1.0, 0.5, 0.3});
  line(3, Axis::kY, {1.0, -0.5, -0.3}, {1.0, 0.5, -0.3});
  ModelSolver solver;
  solver.update(model);
  ASSERT_EQ(solver.solveCount(), 1);
  model.radiometry.max_iterations = 3;
  model.room_mesh = ProjectRoomMesh{};
  solver.update(model);
  EXPECT_EQ(solver.solveCount(), 1);
  line(4, Axis::kX, {-0.5, 1.0, 0.1}, {0.5, 1.0, 0.1});
  solver.update(model);
  EXPECT_EQ(solver.solveCount(), 2);
}

TEST(EstimateState, BlockersSayWhatIsMissing) {
  DocumentState doc;
  EXPECT_NE(estimateBlocker(doc, nullptr).find("no probe loaded"), std::string::npos);
  LoadedProbe shown;
  shown.source.path = "a.exr";
  doc.settings.probe.path = "b.exr";
  EXPECT_NE(estimateBlocker(doc, &shown).find("still loading"), std::string::npos);
  doc.settings.probe.path = "a.exr";
  EXPECT_NE(estimateBlocker(doc, &shown).find("nothing to estimate"), std::string::npos);
  doc.model.room_mesh = ProjectRoomMesh{};
  EXPECT_EQ(estimateBlocker(doc, &shown), "");
}

TEST(EstimateState, EstimatesAnImportedRoomInTheBackgroundAndGoesStale) {
  const fs::path dir = test::outputDir();
  const Project project = boxRoomProject(dir);
  DocumentState doc;
  doc.model = modelOfProject(project);
  doc.settings.probe.path = project.probe.path.string();
  LoadedProbe shown;
  shown.source = doc.settings.probe;
  shown.map = *roomMap();
  ASSERT_EQ(estimateBlocker(doc, &shown), "");

  Estimator estimator;
  estimator.start(project, doc, shown);
  EXPECT_TRUE(estimator.running());
  std::optional<Estimator::Finished> done;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!done && std::chrono::steady_clock::now() < end) {
    done = estimator.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(done.has_value());
  ASSERT_TRUE(done->ok) << done->message;
  const EstimateResult& result = *estimator.last();
  std::cout << done->message << "\n";
  EXPECT_EQ(result.materials().size(), 4u);
  EXPECT_GT(result.radiometry.observed.patches.size(), 20);
  EXPECT_EQ(result.radiometry.reflectance.patches.size(),
            result.radiometry.observed.patches.patches.size());
  EXPECT_FALSE(result.radiometry.lights.lights.empty());
  for (const MaterialReflectance& m : result.radiometry.reflectance.materials) {
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(m.reflectance[c]));
  }
  EXPECT_FALSE(estimateIsStale(result, doc));
  DocumentState edited = doc;
  edited.model.radiometry.rays_per_patch = 32;
  EXPECT_TRUE(estimateIsStale(result, edited));
  edited = doc;
  edited.settings.probe.path = "other.exr";
  EXPECT_TRUE(estimateIsStale(result, edited));
  edited = doc;
  edited.settings.camera.yaw_deg = 40.0f;  // the view is not an input
  EXPECT_FALSE(estimateIsStale(result, edited));
  estimator.reset();
  EXPECT_EQ(estimator.last(), nullptr);
}

TEST(EstimateState, CancelFromTheProgressCallbackAndMissingInputsAreErrors) {
  const fs::path dir = test::outputDir();
  EstimateRequest request{boxRoomProject(dir), roomMap(), {}, {}, {}};
  int calls = 0;
  Expected<std::shared_ptr<const EstimateResult>> cancelled =
      runEstimate(request, [&calls](double, std::string_view) { return ++calls < 3; });
  ASSERT_FALSE(cancelled.ok());
  EXPECT_NE(cancelled.error().message.find(kCancelledMessage), std::string::npos)
      << cancelled.error().message;
  request.map.reset();
  Expected<std::shared_ptr<const EstimateResult>> no_map = runEstimate(request);
  ASSERT_FALSE(no_map.ok());
  EXPECT_NE(no_map.error().message.find("no probe"), std::string::npos);
  request.map = roomMap();
  request.project.room_mesh->path = dir / "missing.obj";
  Expected<std::shared_ptr<const EstimateResult>> missing = runEstimate(request);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("missing.obj"), std::string::npos)
      << missing.error().message;
}

TEST(EstimateState, ASecondEstimateOfTheSameInputsComesFromTheProjectsCache) {
  const fs::path dir = test::outputDir();
  EstimateRequest request{boxRoomProject(dir), roomMap(), {}, {}, dir / "box.relume.json"};
  Expected<std::shared_ptr<const EstimateResult>> first = runEstimate(request);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_FALSE((*first)->from_cache);
  Expected<std::shared_ptr<const EstimateResult>> second = runEstimate(request);
  ASSERT_TRUE(second.ok()) << second.error().message;
  EXPECT_TRUE((*second)->from_cache);
  ASSERT_EQ((*second)->radiometry.reflectance.materials.size(),
            (*first)->radiometry.reflectance.materials.size());
  for (size_t i = 0; i < (*first)->radiometry.reflectance.materials.size(); ++i) {
    EXPECT_EQ((*second)->radiometry.reflectance.materials[i].reflectance,
              (*first)->radiometry.reflectance.materials[i].reflectance);
  }
}

TEST(EstimateState, ImportedMeshPlacementAndPreviewEdges) {
  const fs::path dir = test::outputDir();
  const fs::path obj = writeBoxRoom(dir);
  Expected<RoomMesh> mesh = importRoomMesh(obj);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  const ProjectRoomMesh room = roomMeshFor(obj, *mesh, 1.0, false);
  EXPECT_NEAR(room.probe_centre_m.x, 0.0, 1e-9);
  EXPECT_NEAR(room.probe_centre_m.y, 0.0, 1e-9);
  EXPECT_NEAR(room.probe_centre_m.z, 1.2, 1e-9);  // 1.2 m above the floor
  ImportedMeshPreview preview;
  ASSERT_TRUE(updateImportedMeshPreview(preview, room));
  EXPECT_EQ(preview.edges.size(), meshEdges(*mesh).size());
  EXPECT_GE(preview.edges.size(), 12u);
  ProjectRoomMesh broken = room;
  broken.path = dir / "missing.obj";
  EXPECT_FALSE(updateImportedMeshPreview(preview, broken));
  EXPECT_NE(preview.error.find("missing.obj"), std::string::npos);
}

// Polls `done` every 10 ms for up to 30 s.
template <class Done>
bool waitFor(const Done& done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// The window's previewer reads a mesh off the UI thread: nothing is shown until the read is
// collected, a changed flip reads again, and a missing file comes back as the preview's error.
TEST(EstimateState, MeshPreviewerReadsInTheBackground) {
  const fs::path dir = test::outputDir();
  const fs::path obj = writeBoxRoom(dir);
  Expected<RoomMeshRead> read = readRoomMeshFile(obj, 1.0, false);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_GE(read->edges.size(), 12u);
  EXPECT_EQ(read->room.path, obj);

  MeshPreviewer previewer;
  previewer.update(&read->room);
  EXPECT_TRUE(previewer.preview().edges.empty());  // started, not collected
  ASSERT_TRUE(waitFor([&] {
    previewer.update(&read->room);
    return !previewer.busy();
  }));
  EXPECT_TRUE(previewShows(previewer.preview(), read->room));
  EXPECT_EQ(previewer.preview().edges.size(), read->edges.size());
  EXPECT_TRUE(previewer.preview().error.empty());

  ProjectRoomMesh flipped = read->room;
  flipped.flip_faces = true;
  previewer.update(&flipped);
  EXPECT_TRUE(previewer.busy());
  ASSERT_TRUE(waitFor([&] {
    previewer.update(&flipped);
    return !previewer.busy();
  }));
  EXPECT_TRUE(previewShows(previewer.preview(), flipped));

  ProjectRoomMesh missing = read->room;
  missing.path = dir / "missing.obj";
  ASSERT_TRUE(waitFor([&] {
    previewer.update(&missing);
    return !previewer.busy() && previewShows(previewer.preview(), missing);
  }));
  EXPECT_NE(previewer.preview().error.find("missing.obj"), std::string::npos);
  EXPECT_TRUE(previewer.preview().edges.empty());

  // An import's read becomes the preview without reading again.
  previewer.show(*read);
  EXPECT_FALSE(previewer.busy());
  EXPECT_EQ(previewer.preview().edges.size(), read->edges.size());
  previewer.update(&read->room);
  EXPECT_FALSE(previewer.busy());
}

}  // namespace
}  // namespace relume
