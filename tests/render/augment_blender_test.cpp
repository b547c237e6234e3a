// Render mode against a renderer nobody here wrote (issue 11, "Against Cycles ground truth"): the
// radiometry test room (tools/blender/make_radiometry_room.py) rendered by Cycles with a diffuse
// sphere and with the bundled armchair added (tools/blender/make_augmentation_fixtures.py), from
// the probe position, as panoramas. Relume renders the same augmentations from the unaugmented
// probe (Cycles' own render of the empty room at the same size and seed), with the exact mesh
// imported and with the room modelled from picks (support/blender_rooms.h), and the errors are
// compared with those of doing nothing, solid-angle weighted:
//   - in the shadow region (where the truth differs from the unaugmented probe): at most a third
//     of doing nothing's mean absolute luminance error;
//   - on the object (its fully covered pixels): the mean luminance within 10 % of the truth's;
//   - over the whole panorama: less than doing nothing's.
// The regions come with the fixtures (truth.json, *_mask.exr, *_regions.png).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/mesh_import.h"
#include "reconstruct/model/room_mesh.h"
#include "reconstruct/model/room_solve.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/radiometry/radiometry.h"
#include "reconstruct/scene/augmentation.h"
#include "render/augment_renderer.h"
#include "render/gl_context.h"
#include "render/render_scene.h"
#include "render/render_target.h"
#include "support/blender_rooms.h"
#include "support/test_support.h"

namespace relume {
namespace {

using json = nlohmann::json;

const json& truth() {
  static const json t = [] {
    std::ifstream in(test::fixturePath("blender/augment/truth.json"));
    return json::parse(in);
  }();
  return t;
}

Image fixture(const std::string& name) {
  Expected<LoadedImage> read = readImage(test::fixturePath("blender/augment/" + name));
  EXPECT_TRUE(read.ok()) << (read.ok() ? "" : read.error().message);
  return read.ok() ? std::move(read.value().image) : Image{};
}

glm::dvec3 vec3(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

/// The room estimated once from the unaugmented probe, shared by the tests.
struct Room {
  RoomMesh mesh;
  EnvironmentMap map;
  ProbePose pose;
  Radiometry radiometry;
};

/// The room of `mesh` seen from `pose`, estimated from the unaugmented probe.
std::unique_ptr<Room> estimatedRoom(RoomMesh mesh, const ProbePose& pose) {
  auto room = std::make_unique<Room>();
  room->mesh = std::move(mesh);
  room->map.radiance = fixture("empty.exr");
  room->map.confidence = ScalarImage(room->map.radiance.width, room->map.radiance.height, 1.0f);
  room->pose = pose;
  glm::dvec3 lo(1e9), hi(-1e9);
  for (const auto& v : room->mesh.mesh.vertices()) {
    const auto& p = room->mesh.mesh.point(v);
    lo = glm::min(lo, glm::dvec3(p[0], p[1], p[2]));
    hi = glm::max(hi, glm::dvec3(p[0], p[1], p[2]));
  }
  const RadiometryOptions options;  // a new project's
  Expected<Radiometry> estimate =
      estimateRadiometry(room->mesh, room->map, room->pose, lo, hi, options);
  EXPECT_TRUE(estimate.ok()) << estimate.error().message;
  if (!estimate) return room;
  std::printf(
      "estimate: %zu important lights carrying %.1f %% of the direct light (%d candidates)\n",
      estimate->lights.lights.size(), 100.0 * estimate->lights.carried_share,
      estimate->lights.candidates);
  room->radiometry = std::move(estimate).value();
  return room;
}

/// The exact mesh imported, the probe where Cycles' camera was.
const Room& importedRoom() {
  static const std::unique_ptr<Room> r = [] {
    Expected<RoomMesh> mesh = importRoomMesh(test::fixturePath("blender/radiometry_room/room.obj"));
    EXPECT_TRUE(mesh.ok()) << mesh.error().message;
    ProbePose pose;
    pose.centre_in_world = vec3(truth()["probe"]["position_m"]);
    return estimatedRoom(std::move(mesh).value(), pose);
  }();
  return *r;
}

/// The room modelled from exact picks and solved: its own mesh, probe height and pose (the
/// Blender scene's frame, to the solver's precision).
const Room& modelledRoom() {
  static const std::unique_ptr<Room> r = [] {
    std::ifstream in(test::fixturePath("blender/radiometry_room/truth.json"));
    const Project project = test::modelledBlenderRoom(json::parse(in));
    Expected<RoomSolution> solution = solveRoom(project.roomInputs());
    EXPECT_TRUE(solution.ok()) << solution.error().message;
    Expected<RoomMesh> mesh = buildRoomMesh(*solution, project.primitives, project.materials);
    EXPECT_TRUE(mesh.ok()) << mesh.error().message;
    ProbePose pose;
    pose.centre_in_world = probeCentre(*solution);
    pose.world_from_probe = solution->world_from_probe;
    return estimatedRoom(std::move(mesh).value(), pose);
  }();
  return *r;
}

struct RegionErrors {
  double relume = 0.0, nothing = 0.0;  // solid-angle-weighted mean |luminance error|
  double relume_mean = 0.0, truth_mean = 0.0, nothing_mean = 0.0;  // mean luminance
  double solid_angle_sr = 0.0;
  void add(double w, float relume_y, float truth_y, float nothing_y) {
    relume += w * std::abs(relume_y - truth_y);
    nothing += w * std::abs(nothing_y - truth_y);
    relume_mean += w * relume_y;
    truth_mean += w * truth_y;
    nothing_mean += w * nothing_y;
    solid_angle_sr += w;
  }
  void finish() {
    if (solid_angle_sr <= 0.0) return;
    for (double* x : {&relume, &nothing, &relume_mean, &truth_mean, &nothing_mean})
      *x /= solid_angle_sr;
  }
};

struct Errors {
  RegionErrors object, shadow, whole;
};

/// Renders `object` into the room and compares with the truth `name`.exr by region.
Errors compareAugmentation(const Room& r, const std::string& label, const std::string& name,
                           const PlacedObject& placed, const ObjectMesh& mesh, ShadingMode mode,
                           Image* rendered) {
  auto context = createHeadlessContext();
  EXPECT_TRUE(context.ok()) << context.error().message;
  auto scene = RenderScene::build(r.mesh, r.radiometry, r.map.radiance, r.pose);
  EXPECT_TRUE(scene.ok()) << scene.error().message;
  auto gpu = ObjectGpuMesh::upload(mesh);
  EXPECT_TRUE(gpu.ok()) << gpu.error().message;
  AugmentRenderer renderer;
  AugmentSettings settings;
  settings.mode = mode;
  const Image empty = r.map.radiance;
  RenderTarget target(empty.width, empty.height);
  target.bind();
  renderer.drawPanorama(**scene, {{gpu->get(), glm::mat4(placed.worldFromObject())}}, settings,
                        empty.width, empty.height);
  *rendered = target.readback();

  const Image truth_image = fixture(name + ".exr"), mask = fixture(name + "_mask.exr"),
              regions = fixture(name + "_regions.png");
  Errors e;
  for (int y = 0; y < empty.height; ++y) {
    const double w = latlong::pixelSolidAngle(y, empty.width, empty.height);
    for (int x = 0; x < empty.width; ++x) {
      const float ry = luminance(rendered->at(x, y)), ty = luminance(truth_image.at(x, y)),
                  ny = luminance(empty.at(x, y));
      const float m = mask.at(x, y).x, region = regions.at(x, y).x;
      e.whole.add(w, ry, ty, ny);
      if (m >= 0.999f) e.object.add(w, ry, ty, ny);
      // 128 in the 8-bit regions image (read raw, 0.502, or sRGB-decoded, 0.216).
      if (m == 0.0f && region > 0.1f && region < 0.7f) e.shadow.add(w, ry, ty, ny);
    }
  }
  for (RegionErrors* region : {&e.object, &e.shadow, &e.whole}) region->finish();
  std::printf(
      "%s (%s): object %.4f sr mean %.4f vs truth %.4f (%+.1f %%); shadow %.4f sr mean %.4f vs "
      "truth %.4f (unaugmented %.4f), error %.5f, doing nothing %.5f (ratio %.2f); whole error "
      "%.5f, doing nothing %.5f\n",
      label.c_str(), mode == ShadingMode::kFast ? "fast" : "accurate", e.object.solid_angle_sr,
      e.object.relume_mean, e.object.truth_mean,
      100.0 * (e.object.relume_mean / e.object.truth_mean - 1.0), e.shadow.solid_angle_sr,
      e.shadow.relume_mean, e.shadow.truth_mean, e.shadow.nothing_mean, e.shadow.relume,
      e.shadow.nothing, e.shadow.relume / e.shadow.nothing, e.whole.relume, e.whole.nothing);
  const std::string key = label + (mode == ShadingMode::kFast ? "_fast" : "_accurate");
  test::reportMeasured(key + "_object_mean_error_percent",
                       100.0 * (e.object.relume_mean / e.object.truth_mean - 1.0));
  test::reportMeasured(key + "_shadow_error_ratio_to_nothing", e.shadow.relume / e.shadow.nothing);
  test::reportMeasured(key + "_whole_error", e.whole.relume);
  test::reportMeasured(key + "_whole_error_nothing", e.whole.nothing);
  return e;
}

void writeOnFailure(const std::string& fixture_name, const std::string& name,
                    const Image& rendered) {
  if (!::testing::Test::HasFailure()) return;
  const std::filesystem::path dir = test::outputDir();
  (void)writeExr(dir / (name + "-relume.exr"), rendered);
  ToneMap tone;
  tone.exposure_stops = 1.5f;
  (void)writePng(dir / (name + "-relume.png"), rendered, tone);
  (void)writePng(dir / (name + "-truth.png"), fixture(fixture_name + ".exr"), tone);
  std::printf("wrote %s\n", dir.string().c_str());
}

PlacedObject placedFromTruth(const json& o) {
  PlacedObject placed;
  placed.name = o["name"];
  placed.position_m = vec3(o["position_m"]);
  placed.yaw_deg = o["yaw_deg"].get<double>();
  placed.scale = o["scale"].get<double>();
  return placed;
}

const json& truthObject(const std::string& name) {
  for (const json& o : truth()["objects"]) {
    if (o["name"] == name) return o;
  }
  ADD_FAILURE() << "no object " << name << " in truth.json";
  static const json none;
  return none;
}

/// The targets: the shadow region's error at most a third of doing nothing's, the
/// object's mean within 10 %, the whole panorama better than doing nothing.
void expectTargets(const Errors& e) {
  EXPECT_LE(e.shadow.relume, e.shadow.nothing / 3.0);
  EXPECT_LE(std::abs(e.object.relume_mean / e.object.truth_mean - 1.0), 0.10);
  EXPECT_LT(e.whole.relume, e.whole.nothing);
}

/// Cycles' diffuse sphere rendered into `r`, accurate and fast, against the targets; `label`
/// names the figures and the images written on failure.
void expectSphereMatchesCycles(const Room& r, const std::string& label) {
  const json& o = truthObject("sphere");
  const PlacedObject placed = placedFromTruth(o);
  const ObjectMesh mesh = makeSphereObject(o["source"]["radius_m"].get<double>(),
                                           glm::vec3(vec3(o["source"]["albedo"])), 128);
  for (ShadingMode mode : {ShadingMode::kAccurate, ShadingMode::kFast}) {
    Image rendered;
    expectTargets(compareAugmentation(r, label, "sphere", placed, mesh, mode, &rendered));
    writeOnFailure("sphere", label + (mode == ShadingMode::kFast ? "-fast" : "-accurate"),
                   rendered);
  }
}

TEST(AugmentBlender, ADiffuseSphereAndItsShadowMatchCycles) {
  expectSphereMatchesCycles(importedRoom(), "sphere");
}

TEST(AugmentBlender, TheBundledArmchairAndItsShadowMatchCycles) {
  const json& o = truthObject("armchair");
  const PlacedObject placed = placedFromTruth(o);
  ObjectImportOptions import;
  import.metres_per_unit = o["source"]["import"]["metres_per_unit"].get<double>();
  import.up = UpAxis::kY;
  Expected<ObjectMesh> mesh =
      importObjectMesh(test::samplePath("furniture/armchair2/armchair2.obj"), import);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  // Cycles rendered it purely diffuse with the MTL's Kd (truth.json "material").
  for (ObjectMaterial& m : mesh->materials) {
    m.diffuse = glm::vec3(vec3(o["source"]["albedo"]));
    m.specular = glm::vec3(0.0f);
  }
  Image rendered;
  const Errors e = compareAugmentation(importedRoom(), "armchair", "armchair", placed, *mesh,
                                       ShadingMode::kAccurate, &rendered);
  expectTargets(e);
  writeOnFailure("armchair", "armchair", rendered);
}

// The same sphere in the room as a user models it from picks (its reflectances estimated, its
// mesh its own): the same targets.
TEST(AugmentBlender, TheSphereInTheModelledRoomMatchesCycles) {
  expectSphereMatchesCycles(modelledRoom(), "modelled_sphere");
}

}  // namespace
}  // namespace relume
