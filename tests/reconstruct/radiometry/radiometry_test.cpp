// The radiometry pipeline (reconstruct/radiometry/radiometry.h) on small synthetic box rooms: a map
// rendered from the exact radiosity of the very patches the pipeline makes gives the albedos back;
// the hard cases of issue 4 (no visible lamp, grazing patches, a material never seen, a lamp over
// half the ceiling, an open mesh, the probe outside) give a sensible result with a note and no
// NaN; cancel and progress; the room of a project; the report.
#include "reconstruct/radiometry/radiometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reconstruct/model/room_solve.h"
#include "reconstruct/probe/latlong.h"
#include "reconstruct/scene/project_room.h"
#include "reconstruct/scene/synthetic_room.h"
#include "support/radiometry_rooms.h"
#include "support/test_support.h"

namespace relume {
namespace {

constexpr double kPi = std::numbers::pi;
using glm::dvec3;
using test::addRect;

// ---------------------------------------------------------------------------------------------
// A box room built by hand

enum Material { kFloor, kCeiling, kWallX, kWallY, kLamp, kCupboardTop, kMaterialCount };

// The albedos of the materials (the lamp reflects nothing; it only emits).
const std::array<dvec3, kMaterialCount> kAlbedo = {
    dvec3(0.3, 0.25, 0.2), dvec3(0.8, 0.8, 0.8), dvec3(0.6, 0.5, 0.4),
    dvec3(0.4, 0.5, 0.6),  dvec3(0.0),           dvec3(0.5, 0.3, 0.3)};
const dvec3 kLampRadiance(20.0, 18.0, 15.0);  // emitted, L_e (B_e = pi L_e)

struct RoomSpec {
  double w = 3.0, d = 3.0, h = 2.5;
  bool half_ceiling_lamp = false;  // else the centre cell of a 3 x 3 ceiling
  bool missing_wall = false;       // x = w left out: an open mesh
  bool cupboard = false;           // a 0.6 x 0.6 x 1.6 m box, its top above the probe
};

// Floor, ceiling (with the lamp cut into it), walls x = 0, w (kWallX), y = 0, d (kWallY).
RoomMesh makeRoom(const RoomSpec& s) {
  RoomMesh room;
  room.materials = {{"floor"}, {"ceiling"}, {"wall_x"}, {"wall_y"}, {"lamp"}, {"cupboard_top"}};
  addRect(&room, {0, 0, 0}, {s.w, 0, 0}, {0, s.d, 0}, kFloor);
  if (s.half_ceiling_lamp) {
    addRect(&room, {0, 0, s.h}, {0, s.d, 0}, {s.w / 2, 0, 0}, kLamp);
    addRect(&room, {s.w / 2, 0, s.h}, {0, s.d, 0}, {s.w / 2, 0, 0}, kCeiling);
  } else {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        addRect(&room, {i * s.w / 3, j * s.d / 3, s.h}, {0, s.d / 3, 0}, {s.w / 3, 0, 0},
                i == 1 && j == 1 ? kLamp : kCeiling);
      }
    }
  }
  addRect(&room, {0, 0, 0}, {0, s.d, 0}, {0, 0, s.h}, kWallX);
  if (!s.missing_wall) addRect(&room, {s.w, 0, 0}, {0, 0, s.h}, {0, s.d, 0}, kWallX);
  addRect(&room, {0, 0, 0}, {0, 0, s.h}, {s.w, 0, 0}, kWallY);
  addRect(&room, {0, s.d, 0}, {s.w, 0, 0}, {0, 0, s.h}, kWallY);
  if (s.cupboard) {
    const dvec3 lo(2.2, 2.2, 0.0), hi(2.8, 2.8, 1.6), z = hi - lo;
    addRect(&room, {lo.x, lo.y, hi.z}, {z.x, 0, 0}, {0, z.y, 0}, kCupboardTop);
    addRect(&room, lo, {0, 0, z.z}, {0, z.y, 0}, kWallX);
    addRect(&room, {hi.x, lo.y, lo.z}, {0, z.y, 0}, {0, 0, z.z}, kWallX);
    addRect(&room, lo, {z.x, 0, 0}, {0, 0, z.z}, kWallY);
    addRect(&room, {lo.x, hi.y, lo.z}, {0, 0, z.z}, {z.x, 0, 0}, kWallY);
  }
  room.mesh.update_face_normals();
  return room;
}

RadiometryOptions smallOptions() {
  RadiometryOptions o;
  o.patches.max_area_m2 = 0.2;
  o.patches.max_refine_levels = 0;  // the exact solution is for the unrefined patches
  o.form_factors.rays_per_patch = 64;
  o.compute_volume = false;
  return o;
}

// The exact radiosity of the pipeline's own patches (same subdivision, same form factors with
// the lamp as the explicit source), and the lat-long map it makes: every pixel's ray hits a patch
// whose radiance is B / pi.
struct Rendered {
  ObservedPatches observed;
  std::vector<dvec3> radiosity;
  std::vector<int> lamp_patches;
  EnvironmentMap map;
};

Rendered renderExact(const RoomMesh& room, const ProbePose& pose, const RadiometryOptions& o,
                     int width, const std::vector<int>* sources = nullptr) {
  Rendered out;
  EnvironmentMap flat;
  flat.radiance = Image(64, 32, glm::vec3(1.0f));
  flat.confidence = ScalarImage(64, 32, 1.0f);
  Expected<ObservedPatches> observed = subdivideAndObserve(room, flat, pose, o.patches, o.observe);
  EXPECT_TRUE(observed.ok()) << (observed.ok() ? "" : observed.error().message);
  if (!observed) return out;
  out.observed = std::move(observed.value());
  const PatchSet& ps = out.observed.patches;
  const size_t n = ps.patches.size();
  for (int i = 0; i < ps.size(); ++i) {
    if (ps.patches[static_cast<size_t>(i)].material == kLamp) out.lamp_patches.push_back(i);
  }
  Expected<FormFactors> ff = computeFormFactors(
      ps, out.observed.scene, sources ? *sources : out.lamp_patches, o.form_factors);
  EXPECT_TRUE(ff.ok()) << (ff.ok() ? "" : ff.error().message);
  if (!ff) return out;
  // B = Be + rho F B by iteration (rho <= 0.8 and F's rows sum to at most 1: it contracts).
  std::vector<dvec3> be(n, dvec3(0.0)), b(n, dvec3(0.0)), e;
  for (size_t i = 0; i < n; ++i) {
    if (ps.patches[i].material == kLamp) be[i] = kPi * kLampRadiance;
  }
  b = be;
  for (int it = 0; it < 300; ++it) {
    ff->matrix.multiply(b, e);
    for (size_t i = 0; i < n; ++i) {
      b[i] = be[i] + kAlbedo[static_cast<size_t>(ps.patches[i].material)] * e[i];
    }
  }
  out.radiosity = b;
  out.map.radiance = Image(width, width / 2);
  out.map.confidence = ScalarImage(width, width / 2, 1.0f);
  for (int y = 0; y < width / 2; ++y) {
    for (int x = 0; x < width; ++x) {
      const glm::vec3 dir = glm::vec3(pose.world_from_probe *
                                      dvec3(latlong::directionFromPixel(x, y, width, width / 2)));
      const RayHit hit = out.observed.scene.intersect(glm::vec3(pose.centre_in_world), dir);
      if (hit.hit() && hit.front) {
        out.map.radiance.at(x, y) = glm::vec3(b[static_cast<size_t>(hit.id)] / kPi);
      }
    }
  }
  return out;
}

std::vector<int> explicitSourcesOf(const Radiometry& r) {
  std::vector<int> sources;
  for (int i = 0; i < r.observed.patches.size(); ++i) {
    if (r.form_factors.explicit_source[static_cast<size_t>(i)]) sources.push_back(i);
  }
  return sources;
}

void boundsOf(const RoomSpec& s, dvec3* lo, dvec3* hi) {
  *lo = dvec3(0.0);
  *hi = dvec3(s.w, s.d, s.h);
}

bool finite(const dvec3& c) {
  return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b);
}

// Every number a user or a later step reads is finite.
void expectAllFinite(const Radiometry& r) {
  for (size_t m = 0; m < r.reflectance.materials.size(); ++m) {
    const MaterialReflectance& mr = r.reflectance.materials[m];
    EXPECT_TRUE(finite(mr.reflectance) && finite(mr.spread) && finite(mr.standard_error))
        << "material " << m;
  }
  for (size_t i = 0; i < r.reflectance.patches.size(); ++i) {
    const PatchRadiometry& p = r.reflectance.patches[i];
    ASSERT_TRUE(finite(p.radiosity) && finite(p.irradiance) && finite(p.reflectance) &&
                finite(p.emitted_radiance) && finite(p.irradiance_sigma))
        << "patch " << i;
  }
  for (const PatchObservation& o : r.observed.observation.patches) {
    ASSERT_TRUE(finite(o.radiance) && std::isfinite(o.visible_fraction));
  }
  for (const ImportantLight& l : r.lights.lights) {
    EXPECT_TRUE(finite(l.flux) && finite(l.centroid) && finite(l.normal) && std::isfinite(l.share));
  }
  EXPECT_TRUE(std::isfinite(r.lights.carried_share));
  for (const HoleFillIteration& it : r.reflectance.iterations) {
    for (const dvec3& c : it.reflectance) EXPECT_TRUE(finite(c));
    EXPECT_TRUE(std::isfinite(it.max_change));
  }
}

bool hasNote(const Radiometry& r, const std::string& text) {
  return std::any_of(r.notes.begin(), r.notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

std::string allNotes(const Radiometry& r) {
  std::string s;
  for (const std::string& n : r.notes) s += "  " + n + "\n";
  return s;
}

ProbePose centredProbe(double z = 1.2) {
  ProbePose pose;
  pose.centre_in_world = dvec3(1.4, 1.3, z);
  return pose;
}

// ---------------------------------------------------------------------------------------------
// Self-consistency

TEST(Radiometry, MapOfTheExactRadiosityGivesTheAlbedosBack) {
  const RoomSpec spec;
  const RoomMesh room = makeRoom(spec);
  ProbePose pose = centredProbe();
  // A turned probe, so the map's frame is not the world's.
  const double a = 0.4;
  pose.world_from_probe =
      glm::dmat3(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
  const RadiometryOptions options = smallOptions();
  const Rendered exact = renderExact(room, pose, options, 512);
  ASSERT_FALSE(exact.radiosity.empty());
  dvec3 lo, hi;
  boundsOf(spec, &lo, &hi);
  Expected<Radiometry> r = estimateRadiometry(room, exact.map, pose, lo, hi, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  expectAllFinite(*r);
  ASSERT_EQ(r->observed.patches.size(), exact.observed.patches.size());

  // The pipeline chose the lamp as its explicit sources too, so its form factors are ours and
  // the only differences left are the map's float pixels averaged per patch.
  EXPECT_EQ(explicitSourcesOf(*r), exact.lamp_patches);

  for (int m = 0; m < kMaterialCount; ++m) {
    const MaterialReflectance& mr = r->reflectance.materials[static_cast<size_t>(m)];
    if (m == kLamp) {
      EXPECT_EQ(mr.emitter_patches, static_cast<int>(exact.lamp_patches.size()));
      continue;
    }
    if (m == kCupboardTop) {  // not in this room
      EXPECT_FALSE(mr.estimated);
      continue;
    }
    EXPECT_TRUE(mr.estimated) << m;
    for (int k = 0; k < 3; ++k) {
      // Tolerance 1e-3, not exact: each patch's B is the solid-angle mean of float pixels
      // (pixels vs patches), and a source pair the pipeline integrates by area sampling
      // uses the same seed only when it picks the same sources (checked above).
      EXPECT_NEAR(mr.reflectance[k], kAlbedo[static_cast<size_t>(m)][k], 1e-3)
          << room.materials[static_cast<size_t>(m)].name << " channel " << k;
    }
  }
  // The lamp is an emitter with its emitted radiance within 1 %.
  ASSERT_EQ(r->reflectance.emitters, exact.lamp_patches);
  for (int e : r->reflectance.emitters) {
    const dvec3 le = r->reflectance.patches[static_cast<size_t>(e)].emitted_radiance;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(le[k], kLampRadiance[k], 0.01 * kLampRadiance[k]) << "patch " << e;
    }
  }
  ASSERT_FALSE(r->lights.lights.empty());
  EXPECT_TRUE(r->lights.lights[0].emitter);
  EXPECT_EQ(r->lights.lights[0].material, kLamp);
  EXPECT_TRUE(r->reflectance.converged);
  test::reportMeasured("patches", r->observed.patches.size());
}

// ---------------------------------------------------------------------------------------------
// Hard cases

TEST(Radiometry, NoVisibleLightSourceGivesANoteAndNoNaN) {
  const RoomSpec spec;
  const RoomMesh room = makeRoom(spec);
  const ProbePose pose = centredProbe();
  const RadiometryOptions options = smallOptions();
  Rendered exact = renderExact(room, pose, options, 256);
  ASSERT_FALSE(exact.radiosity.empty());
  // The map is black where the lamp is: the light comes from something the probe did not see.
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 256; ++x) {
      const glm::vec3 dir = latlong::directionFromPixel(x, y, 256, 128);
      const RayHit hit = exact.observed.scene.intersect(glm::vec3(pose.centre_in_world), dir);
      if (hit.hit() &&
          exact.observed.patches.patches[static_cast<size_t>(hit.id)].material == kLamp) {
        exact.map.radiance.at(x, y) = glm::vec3(0.0f);
      }
    }
  }
  dvec3 lo, hi;
  boundsOf(spec, &lo, &hi);
  Expected<Radiometry> r = estimateRadiometry(room, exact.map, pose, lo, hi, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  expectAllFinite(*r);
  // Either nothing is bright enough to be an emitter ("no emitter was seen"), or the walls
  // nearest the dark lamp are taken for light sources; either way the reflectances that come
  // out above 1 say that a hidden lamp reaches them.
  EXPECT_TRUE(hasNote(*r, "no emitter") || hasNote(*r, "hidden lamp")) << allNotes(*r);
  EXPECT_TRUE(hasNote(*r, "exceeds 1")) << allNotes(*r);
  // Walls lit by nothing the model holds look brighter than they reflect: said, not hidden.
  for (const MaterialReflectance& mr : r->reflectance.materials) {
    for (int k = 0; k < 3; ++k) EXPECT_GE(mr.reflectance[k], 0.0);
  }
}

TEST(Radiometry, GrazingPatchesDoNotVoteAndGiveNoNaN) {
  const RoomSpec spec;
  const RoomMesh room = makeRoom(spec);
  const ProbePose pose = centredProbe(2.45);  // 5 cm under the ceiling
  const RadiometryOptions options = smallOptions();
  const Rendered exact = renderExact(room, pose, options, 256);
  ASSERT_FALSE(exact.radiosity.empty());
  dvec3 lo, hi;
  boundsOf(spec, &lo, &hi);
  Expected<Radiometry> r = estimateRadiometry(room, exact.map, pose, lo, hi, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  expectAllFinite(*r);
  int grazing = 0;
  for (int i = 0; i < r->observed.patches.size(); ++i) {
    const PatchObservation& o = r->observed.observation.patches[static_cast<size_t>(i)];
    if (o.seen() && o.view_cos < options.reflectance.min_vote_view_cos) {
      ++grazing;
      EXPECT_FALSE(r->reflectance.patches[static_cast<size_t>(i)].voted) << "patch " << i;
    }
  }
  EXPECT_GT(grazing, 0);
  // 5 cm under it, the probe sees every ceiling patch at a grazing angle: the ceiling is not
  // estimated, and says so; the floor and walls, seen steeply, still come back right.
  const MaterialReflectance& ceiling = r->reflectance.materials[kCeiling];
  EXPECT_FALSE(ceiling.estimated);
  EXPECT_TRUE(hasNote(*r, "material 1 has no patch")) << allNotes(*r);
  for (int m : {kFloor, kWallX, kWallY}) {
    const MaterialReflectance& mr = r->reflectance.materials[static_cast<size_t>(m)];
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(mr.reflectance[k], kAlbedo[static_cast<size_t>(m)][k], 0.02) << m;
    }
  }
}

TEST(Radiometry, MaterialWithNoVisiblePatchIsNotEstimatedAndSaysSo) {
  RoomSpec spec;
  spec.cupboard = true;  // its top (1.6 m) is above the probe (1.2 m)
  const RoomMesh room = makeRoom(spec);
  const ProbePose pose = centredProbe();
  const RadiometryOptions options = smallOptions();
  const Rendered exact = renderExact(room, pose, options, 256);
  ASSERT_FALSE(exact.radiosity.empty());
  dvec3 lo, hi;
  boundsOf(spec, &lo, &hi);
  Expected<Radiometry> r = estimateRadiometry(room, exact.map, pose, lo, hi, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  expectAllFinite(*r);
  const MaterialReflectance& top = r->reflectance.materials[kCupboardTop];
  EXPECT_FALSE(top.estimated);
  EXPECT_FALSE(top.note.empty());
  EXPECT_EQ(top.visible_area_m2, 0.0);
  EXPECT_TRUE(hasNote(*r, "material 5 has no patch")) << allNotes(*r);
  EXPECT_TRUE(hasNote(*r, "never seen")) << allNotes(*r);
  // Its patches are filled: hidden, B = rho E with the assumed reflectance.
  for (int i = 0; i < r->observed.patches.size(); ++i) {
    if (r->observed.patches.patches[static_cast<size_t>(i)].material != kCupboardTop) continue;
    const PatchRadiometry& p = r->reflectance.patches[static_cast<size_t>(i)];
    EXPECT_EQ(p.role, PatchRole::kHidden);
    EXPECT_GT(p.radiosity.g, 0.0);
  }
  // The others are still right (the hidden floor under the cupboard is filled, not voted).
  for (int m : {kFloor, kWallX, kWallY, kCeiling}) {
    const MaterialReflectance& mr = r->reflectance.materials[static_cast<size_t>(m)];
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(mr.reflectance[k], kAlbedo[static_cast<size_t>(m)][k], 0.02) << m;
    }
  }
}

TEST(Radiometry, EmitterCoveringHalfTheCeiling) {
  RoomSpec spec;
  spec.half_ceiling_lamp = true;
  const RoomMesh room = makeRoom(spec);
  const ProbePose pose = centredProbe();
  // The bright floor under so large a lamp passes the default explicit-source ratio (4x the
  // median) too, and with other sources than ours the ceiling, lit only indirectly, is off by the
  // 64 rays' noise (~0.03): a higher ratio keeps the sources to the lamp, as in our solution.
  RadiometryOptions options = smallOptions();
  options.explicit_source_ratio = 10.0;
  dvec3 lo, hi;
  boundsOf(spec, &lo, &hi);
  const Rendered exact = renderExact(room, pose, options, 256);
  ASSERT_FALSE(exact.radiosity.empty());
  Expected<Radiometry> r = estimateRadiometry(room, exact.map, pose, lo, hi, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(explicitSourcesOf(*r), exact.lamp_patches);
  expectAllFinite(*r);
  const MaterialReflectance& lamp = r->reflectance.materials[kLamp];
  EXPECT_EQ(lamp.emitter_patches, static_cast<int>(exact.lamp_patches.size()));
  EXPECT_EQ(r->reflectance.emitters, exact.lamp_patches);
  for (int m : {kFloor, kWallX, kWallY, kCeiling}) {
    const MaterialReflectance& mr = r->reflectance.materials[static_cast<size_t>(m)];
    EXPECT_TRUE(mr.estimated) << m;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(mr.reflectance[k], kAlbedo[static_cast<size_t>(m)][k], 1e-3) << m;
    }
  }
  for (int e : r->reflectance.emitters) {
    const dvec3 le = r->reflectance.patches[static_cast<size_t>(e)].emitted_radiance;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(le[k], kLampRadiance[k], 0.01 * kLampRadiance[k]);
  }
  // The lamp, one adjacent cluster, carries the light.
  ASSERT_FALSE(r->lights.lights.empty());
  EXPECT_TRUE(r->lights.lights[0].emitter);
  EXPECT_NEAR(r->lights.lights[0].area_m2, 0.5 * spec.w * spec.d, 1e-9);
}

TEST(Radiometry, OpenMeshWarnsOfEscapingRays) {
  RoomSpec spec;
  spec.missing_wall = true;
  const RoomMesh room = makeRoom(spec);
  const ProbePose pose = centredProbe();
  const RadiometryOptions options = smallOptions();
  const Rendered exact = renderExact(room, pose, options, 256);  // black where rays escape
  ASSERT_FALSE(exact.radiosity.empty());
  dvec3 lo, hi;
  boundsOf(spec, &lo, &hi);
  Expected<Radiometry> r = estimateRadiometry(room, exact.map, pose, lo, hi, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  expectAllFinite(*r);
  EXPECT_TRUE(hasNote(*r, "hits no face")) << allNotes(*r);
  EXPECT_TRUE(hasNote(*r, "escape")) << allNotes(*r);
  // Light leaving through the hole is lost in the model as in the "photograph": still right.
  for (int m : {kFloor, kWallX, kWallY, kCeiling}) {
    const MaterialReflectance& mr = r->reflectance.materials[static_cast<size_t>(m)];
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(mr.reflectance[k], kAlbedo[static_cast<size_t>(m)][k], 0.02) << m;
    }
  }
}

TEST(Radiometry, ProbeOutsideTheRoomIsAnErrorNamingTheStep) {
  const RoomSpec spec;
  const RoomMesh room = makeRoom(spec);
  EnvironmentMap map;
  map.radiance = Image(64, 32, glm::vec3(1.0f));
  map.confidence = ScalarImage(64, 32, 1.0f);
  ProbePose pose;
  pose.centre_in_world = dvec3(5.0, 1.5, 1.2);  // beyond the wall x = 3
  dvec3 lo, hi;
  boundsOf(spec, &lo, &hi);
  Expected<Radiometry> r = estimateRadiometry(room, map, pose, lo, hi, smallOptions());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind("patches: ", 0), 0u) << r.error().message;
  EXPECT_NE(r.error().message.find("not inside the room"), std::string::npos) << r.error().message;
}

// ---------------------------------------------------------------------------------------------
// Cancel and progress

TEST(Radiometry, ProgressIsMonotoneEndsAtOneAndCancelStops) {
  const RoomSpec spec;
  const RoomMesh room = makeRoom(spec);
  EnvironmentMap map;
  map.radiance = Image(128, 64, glm::vec3(0.5f));
  map.confidence = ScalarImage(128, 64, 1.0f);
  for (int x = 50; x < 70; ++x) map.radiance.at(x, 2) = glm::vec3(50.0f);  // something bright
  RadiometryOptions options = smallOptions();
  options.compute_volume = true;
  options.volume.resolution_x = options.volume.resolution_y = options.volume.resolution_z = 3;
  options.volume.rays_per_point = 16;
  dvec3 lo, hi;
  boundsOf(spec, &lo, &hi);
  std::vector<double> fractions;
  Expected<Radiometry> r =
      estimateRadiometry(room, map, centredProbe(), lo, hi, options, [&](double f, auto) {
        fractions.push_back(f);
        return true;
      });
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_GE(fractions.size(), 3u);
  for (size_t i = 1; i < fractions.size(); ++i) {
    EXPECT_GE(fractions[i], fractions[i - 1]) << "call " << i;
  }
  EXPECT_GE(fractions.front(), 0.0);
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);

  // Cancel at several points of the run: each gives kCancelledMessage, not a half result.
  for (size_t stop :
       {size_t{0}, fractions.size() / 3, fractions.size() / 2, fractions.size() - 1}) {
    size_t calls = 0;
    Expected<Radiometry> c = estimateRadiometry(room, map, centredProbe(), lo, hi, options,
                                                [&](double, auto) { return calls++ < stop; });
    ASSERT_FALSE(c.ok()) << "stop at " << stop;
    EXPECT_EQ(c.error().message, kCancelledMessage) << "stop at " << stop;
  }
}

// ---------------------------------------------------------------------------------------------
// The room of a project

TEST(Radiometry, ImportedMeshProjectTakesItsPoseFromTheRoomMesh) {
  const std::filesystem::path dir = test::outputDir();
  const RoomMesh room = makeRoom({});
  const std::filesystem::path obj = dir / "room.obj";
  ASSERT_TRUE(writeRoomMesh(room, obj));
  Project project;
  ProjectRoomMesh imported;
  imported.path = obj;
  imported.probe_centre_m = dvec3(1.1, 1.7, 1.3);
  imported.probe_yaw_deg = 30.0;
  imported.probe_pitch_deg = 5.0;
  project.room_mesh = imported;
  Expected<ProjectRoom> built = buildProjectRoom(project);
  ASSERT_TRUE(built.ok()) << built.error().message;
  EXPECT_EQ(built->pose.centre_in_world, imported.probe_centre_m);
  const glm::dmat3 want = imported.worldFromProbe();
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(built->pose.world_from_probe[c][k], want[c][k], 1e-12);
  }
  EXPECT_FALSE(built->solution.has_value());
  EXPECT_EQ(built->mesh.mesh.n_faces(), room.mesh.n_faces());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(built->bounds_min[k], 0.0, 1e-9);
    EXPECT_NEAR(built->bounds_max[k], dvec3(3.0, 3.0, 2.5)[k], 1e-9);
  }
  // A room_mesh path that does not exist: an error naming the file.
  project.room_mesh->path = dir / "missing.obj";
  Expected<ProjectRoom> missing = buildProjectRoom(project);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("missing.obj"), std::string::npos)
      << missing.error().message;
}

TEST(Radiometry, ModelledProjectTakesItsPoseFromTheSolve) {
  synthetic::SyntheticOptions so;
  so.noise_px = 0.0;
  const Project project = synthetic::syntheticProject(so);
  Expected<ProjectRoom> built = buildProjectRoom(project);
  ASSERT_TRUE(built.ok()) << built.error().message;
  ASSERT_TRUE(built->solution.has_value());
  Expected<RoomSolution> solution = solveRoom(project.roomInputs());
  ASSERT_TRUE(solution.ok());
  const dvec3 want = probeCentre(*solution);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(built->pose.centre_in_world[k], want[k], 1e-9);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(built->pose.world_from_probe[c][k], solution->world_from_probe[c][k], 1e-12);
    }
  }
  EXPECT_GT(built->mesh.mesh.n_faces(), 6u);
  for (int k = 0; k < 3; ++k) EXPECT_LT(built->bounds_min[k], built->bounds_max[k]);
}

TEST(Radiometry, ProjectWithNoRoomIsAClearError) {
  const Project project;
  Expected<ProjectRoom> built = buildProjectRoom(project);
  ASSERT_FALSE(built.ok());
  EXPECT_NE(built.error().message.find("no room"), std::string::npos) << built.error().message;
}

// ---------------------------------------------------------------------------------------------
// The report

TEST(Radiometry, ReportIsJsonWithTheDocumentedFields) {
  const RoomSpec spec;
  const RoomMesh room = makeRoom(spec);
  const ProbePose pose = centredProbe();
  RadiometryOptions options = smallOptions();
  const Rendered exact = renderExact(room, pose, options, 256);
  options.compute_volume = true;
  options.volume.resolution_x = options.volume.resolution_y = options.volume.resolution_z = 2;
  options.volume.rays_per_point = 16;
  dvec3 lo, hi;
  boundsOf(spec, &lo, &hi);
  Expected<Radiometry> r = estimateRadiometry(room, exact.map, pose, lo, hi, options);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const nlohmann::json report =
      nlohmann::json::parse(radiometryReportJson(*r, room.materials));  // throws if malformed
  for (const char* field : {"format", "counts", "materials", "hole_filling", "emitters",
                            "important_lights", "timings", "notes", "irradiance_volume"}) {
    EXPECT_TRUE(report.contains(field)) << field;
  }
  EXPECT_EQ(report["format"], "relume-estimate-report");
  ASSERT_EQ(report["materials"].size(), room.materials.size());
  for (size_t m = 0; m < room.materials.size(); ++m) {
    EXPECT_EQ(report["materials"][m]["name"], room.materials[m].name);
    EXPECT_EQ(report["materials"][m]["reflectance"].size(), 3u);
  }
  EXPECT_EQ(report["counts"]["patches"].get<int>(), r->observed.patches.size());
  EXPECT_EQ(report["emitters"].size(), r->reflectance.emitters.size());
  EXPECT_EQ(report["hole_filling"]["iterations"].size(), r->reflectance.iterations.size());
  EXPECT_EQ(report["irradiance_volume"]["resolution"][0].get<int>(), 2);
  EXPECT_TRUE(report["notes"].is_array());
  // The material with no face at all (cupboard_top here) is in the report with its note.
  EXPECT_FALSE(report["materials"][kCupboardTop]["estimated"].get<bool>());
  EXPECT_TRUE(report["materials"][kCupboardTop].contains("note"));
}

}  // namespace
}  // namespace relume
