// Important lights (reconstruct/radiometry/important_lights.h) on a room by hand: three ceiling
// lamps of 2 x 2 patches each and a floor of four receivers, with form factors chosen so that each
// lamp's share of the direct irradiance is known in closed form.
#include "reconstruct/radiometry/important_lights.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "reconstruct/probe/probe_mapping.h"

namespace relume {
namespace {

double luminance(glm::dvec3 c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

Patch squarePatch(glm::dvec3 centre, double side, int material, glm::dvec3 normal) {
  Patch p;
  const double h = 0.5 * side;
  p.corners = {centre + glm::dvec3(-h, -h, 0), centre + glm::dvec3(h, -h, 0),
               centre + glm::dvec3(h, h, 0), centre + glm::dvec3(-h, h, 0)};
  p.centre = centre;
  p.normal = normal;
  p.area_m2 = side * side;
  p.material = material;
  return p;
}

struct LampRoom {
  PatchSet patches;
  ReflectanceResult reflectance;
  FormFactors form_factors;
  std::vector<glm::dvec3> lamp_b;  // per lamp
  std::vector<glm::dvec3> lamp_centre;
  std::vector<std::vector<int>> lamp_patches;
  std::vector<double> lamp_reach;  // F from each floor patch to each of the lamp's patches
};

// Lamps 0, 1, 2 (patches 0-3, 4-7, 8-11, material 1, 2 x 2 patches of 0.5 m, 2 m apart), floor
// patches 12-15 (material 0, 1 m^2 each). Each floor patch sees each patch of lamp k with
// F = reach[k]; nothing else sees anything, so sum_e A_e F(e, s) = 4 reach[k] for lamp k.
LampRoom lampRoom(std::vector<double> reach = {0.04, 0.04, 0.04}) {
  LampRoom room;
  room.lamp_b = {{20.0, 20.0, 20.0}, {40.0, 60.0, 80.0}, {100.0, 100.0, 100.0}};
  room.lamp_reach = reach;
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 centre(2.0 * k, 0.0, 3.0);
    room.lamp_centre.push_back(centre);
    room.lamp_patches.emplace_back();
    for (int j = 0; j < 4; ++j) {
      const glm::dvec3 offset((j % 2 == 0 ? -0.25 : 0.25), (j / 2 == 0 ? -0.25 : 0.25), 0.0);
      room.lamp_patches.back().push_back(room.patches.size());
      room.patches.patches.push_back(squarePatch(centre + offset, 0.5, 1, {0, 0, -1}));
    }
  }
  for (int j = 0; j < 4; ++j) {
    room.patches.patches.push_back(
        squarePatch(glm::dvec3(j % 2 + 0.5, j / 2 + 0.5, 0.0), 1.0, 0, {0, 0, 1}));
  }
  const int n = room.patches.size();
  room.reflectance.patches.assign(static_cast<size_t>(n), PatchRadiometry{});
  for (int k = 0; k < 3; ++k) {
    for (int p : room.lamp_patches[static_cast<size_t>(k)]) {
      room.reflectance.patches[static_cast<size_t>(p)].role = PatchRole::kEmitter;
      room.reflectance.patches[static_cast<size_t>(p)].radiosity =
          room.lamp_b[static_cast<size_t>(k)];
      room.reflectance.emitters.push_back(p);
    }
  }
  for (int e = 12; e < 16; ++e) {
    room.reflectance.patches[static_cast<size_t>(e)].role = PatchRole::kSeen;
    room.reflectance.patches[static_cast<size_t>(e)].radiosity = glm::dvec3(1.0);
  }
  SparseRows& f = room.form_factors.matrix;
  f.rows = f.columns = n;
  for (int e = 0; e < n; ++e) {
    if (e >= 12) {
      for (int s = 0; s < 12; ++s) {
        f.column.push_back(s);
        f.value.push_back(static_cast<float>(reach[static_cast<size_t>(s / 4)]));
      }
    }
    f.row_start.push_back(static_cast<int64_t>(f.column.size()));
  }
  return room;
}

// The lamps' shares in closed form: lum(B_k) 4 patches * 4 receivers * 1 m^2 * reach_k.
std::vector<double> expectedShares(const LampRoom& room) {
  std::vector<double> power;
  double total = 0.0;
  for (size_t k = 0; k < 3; ++k) {
    power.push_back(luminance(room.lamp_b[k]) * 16.0 *
                    static_cast<double>(static_cast<float>(room.lamp_reach[k])));
    total += power.back();
  }
  for (double& p : power) p /= total;
  return power;
}

bool hasNote(const ImportantLights& r, const std::string& text) {
  return std::any_of(r.notes.begin(), r.notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

TEST(ImportantLights, ThreeLampsInOrderWithTheirFlux) {
  const LampRoom room = lampRoom();
  const ImportantLights r = findImportantLights(room.patches, room.reflectance, room.form_factors);
  const std::vector<double> share = expectedShares(room);
  ASSERT_EQ(r.candidates, 3);
  ASSERT_EQ(r.lights.size(), 3u);  // 0.9 of the total needs all three (see below)
  const int order[3] = {2, 1, 0};  // by decreasing luminance
  double cumulative = 0.0;
  for (int i = 0; i < 3; ++i) {
    const ImportantLight& light = r.lights[static_cast<size_t>(i)];
    const size_t k = static_cast<size_t>(order[i]);
    std::vector<int> patches = light.patches;
    std::sort(patches.begin(), patches.end());
    EXPECT_EQ(patches, room.lamp_patches[k]);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(light.flux[c], room.lamp_b[k][c] * 1.0, 1e-12);
    EXPECT_NEAR(light.area_m2, 1.0, 1e-12);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(light.centroid[c], room.lamp_centre[k][c], 1e-12);
    EXPECT_NEAR(light.normal.z, -1.0, 1e-12);
    EXPECT_EQ(light.material, 1);
    EXPECT_TRUE(light.emitter);
    EXPECT_NEAR(light.share, share[k], 1e-12);
    cumulative += share[k];
    EXPECT_NEAR(light.cumulative_share, cumulative, 1e-12);
  }
  EXPECT_NEAR(r.carried_share, 1.0, 1e-12);
  EXPECT_TRUE(r.notes.empty());
  for (int p = 0; p < 16; ++p) EXPECT_EQ(r.patch_is_important[static_cast<size_t>(p)], p < 12);
}

TEST(ImportantLights, CountAndAutomaticN) {
  const LampRoom room = lampRoom();
  const std::vector<double> share = expectedShares(room);  // lamps 2, 1, 0 in decreasing order
  LightOptions options;
  options.count = 2;
  ImportantLights r =
      findImportantLights(room.patches, room.reflectance, room.form_factors, options);
  ASSERT_EQ(r.lights.size(), 2u);
  EXPECT_EQ(r.candidates, 3);
  EXPECT_NEAR(r.carried_share, share[2] + share[1], 1e-12);
  EXPECT_EQ(r.patch_is_important[0], 0);  // lamp 0 is not chosen
  EXPECT_EQ(r.patch_is_important[8], 1);

  options.count = 10;  // clamped to the candidates
  r = findImportantLights(room.patches, room.reflectance, room.form_factors, options);
  EXPECT_EQ(r.lights.size(), 3u);

  // Automatic: the smallest N whose cumulative share reaches the fraction.
  options.count = 0;
  for (double fraction : {0.3, share[2] + 0.5 * share[1], share[2] + share[1] + 0.01, 1.0}) {
    options.flux_fraction = fraction;
    int expected = 0;
    double c = 0.0;
    for (int k : {2, 1, 0}) {
      if (c >= fraction) break;
      c += share[static_cast<size_t>(k)];
      ++expected;
    }
    r = findImportantLights(room.patches, room.reflectance, room.form_factors, options);
    EXPECT_EQ(static_cast<int>(r.lights.size()), expected) << fraction;
    EXPECT_GE(r.carried_share, fraction - 1e-9);
  }
  EXPECT_EQ(r.lights.size(), 3u);  // fraction 1 needs all three

  // The cap stops the automatic choice short, with a note.
  options.flux_fraction = 0.9;
  options.max_count = 1;
  r = findImportantLights(room.patches, room.reflectance, room.form_factors, options);
  ASSERT_EQ(r.lights.size(), 1u);
  EXPECT_NEAR(r.carried_share, share[2], 1e-12);
  EXPECT_TRUE(hasNote(r, "the cap of 1"));
}

TEST(ImportantLights, ShareFollowsDeliveredPowerNotFluxAlone) {
  // Lamp 2 (the brightest) reaches the floor with a tenth of the others' form factor.
  const LampRoom room = lampRoom({0.04, 0.04, 0.004});
  const ImportantLights r = findImportantLights(room.patches, room.reflectance, room.form_factors);
  const std::vector<double> share = expectedShares(room);
  ASSERT_EQ(r.lights.size(), 3u);
  EXPECT_EQ(r.lights[0].patches.front() / 4, 1);
  EXPECT_EQ(r.lights[1].patches.front() / 4, 0);
  EXPECT_EQ(r.lights[2].patches.front() / 4, 2);
  EXPECT_NEAR(r.lights[0].share, share[1], 1e-12);
}

TEST(ImportantLights, ClusteringRespectsMaterialAndCanBeOff) {
  LampRoom room = lampRoom();
  // Patch 3 (lamp 0) becomes another material: it shares corners with patches 0-2 but not a
  // material, so lamp 0 splits into two lights.
  room.patches.patches[3].material = 2;
  ImportantLights r = findImportantLights(room.patches, room.reflectance, room.form_factors);
  EXPECT_EQ(r.candidates, 4);
  LightOptions options;
  options.cluster = false;
  options.count = 20;
  r = findImportantLights(room.patches, room.reflectance, room.form_factors, options);
  EXPECT_EQ(r.candidates, 12);
  EXPECT_EQ(r.lights.size(), 12u);
  for (size_t i = 0; i < r.lights.size(); ++i) EXPECT_EQ(r.lights[i].patches.size(), 1u);
  EXPECT_NEAR(r.carried_share, 1.0, 1e-12);
}

TEST(ImportantLights, NoEmitterUsesBrightestPatches) {
  LampRoom room = lampRoom();
  room.reflectance.emitters.clear();
  for (PatchRadiometry& p : room.reflectance.patches) {
    if (p.role == PatchRole::kEmitter) p.role = PatchRole::kSeen;
  }
  // The floor (B = 1) has no form factor towards it, so it delivers nothing and is a candidate
  // of share 0.
  LightOptions options;
  options.count = 4;
  const ImportantLights r =
      findImportantLights(room.patches, room.reflectance, room.form_factors, options);
  EXPECT_TRUE(hasNote(r, "no emitter was found: lights are the brightest patches"));
  EXPECT_EQ(r.candidates, 4);  // three lamps and the floor (its four patches share corners)
  ASSERT_EQ(r.lights.size(), 4u);
  EXPECT_EQ(r.lights[0].patches.front() / 4, 2);
  EXPECT_FALSE(r.lights[0].emitter);
  EXPECT_EQ(r.lights[3].material, 0);
  EXPECT_EQ(r.lights[3].patches.size(), 4u);
  EXPECT_NEAR(r.lights[3].share, 0.0, 1e-15);
}

TEST(ImportantLights, DarkRoomAndBadInput) {
  LampRoom room = lampRoom();
  room.reflectance.emitters.clear();
  for (PatchRadiometry& p : room.reflectance.patches) p.radiosity = glm::dvec3(0.0);
  const ImportantLights r = findImportantLights(room.patches, room.reflectance, room.form_factors);
  EXPECT_TRUE(r.lights.empty());
  EXPECT_EQ(r.candidates, 0);
  EXPECT_EQ(r.carried_share, 0.0);
  EXPECT_TRUE(hasNote(r, "no patch has any radiosity"));

  // Empty form factors: ranked by flux B A instead, with a note.
  LampRoom open = lampRoom();
  SparseRows& f = open.form_factors.matrix;
  f.column.clear();
  f.value.clear();
  std::fill(f.row_start.begin(), f.row_start.end(), 0);
  const ImportantLights by_flux =
      findImportantLights(open.patches, open.reflectance, open.form_factors);
  EXPECT_TRUE(hasNote(by_flux, "ranked by flux"));
  ASSERT_FALSE(by_flux.lights.empty());
  EXPECT_EQ(by_flux.lights[0].patches.front() / 4, 2);
  for (const ImportantLight& light : by_flux.lights) EXPECT_TRUE(std::isfinite(light.share));

  LightOptions bad;
  bad.flux_fraction = 1.5;
  EXPECT_FALSE(bad.check());
  EXPECT_THROW(findImportantLights(room.patches, room.reflectance, room.form_factors, bad),
               PreconditionError);
  EXPECT_TRUE(LightOptions{}.check());
  ReflectanceResult short_result = room.reflectance;
  short_result.patches.pop_back();
  EXPECT_THROW(findImportantLights(room.patches, short_result, room.form_factors),
               PreconditionError);
}

// Lights are named by where they are, seen from the probe (issue 10: they were listed as
// "walls (emitter)").
TEST(ImportantLights, NamedByWhereTheyAreSeenFromTheProbe) {
  ProbePose pose;
  pose.centre_in_world = {0.0, 0.0, 1.2};
  ImportantLight lamp;
  lamp.centroid = {-1.5, 1.5, 2.6};  // ahead left, on the ceiling
  lamp.normal = {0.0, 0.0, -1.0};
  EXPECT_EQ(lightPlace(lamp, pose), "ceiling, ahead left, 2.1 m away, 1.4 m above the probe");
  ImportantLight window;
  window.centroid = {2.0, 0.1, 1.0};  // right, on a wall
  window.normal = {-1.0, 0.0, 0.0};
  EXPECT_EQ(lightPlace(window, pose), "wall, right, 2.0 m away, 0.2 m below the probe");
  // The probe turned 90 degrees right: what was right is now ahead.
  pose.world_from_probe = rotationFromYawPitchRoll(90.0, 0.0, 0.0);
  EXPECT_EQ(lightPlace(window, pose), "wall, ahead, 2.0 m away, 0.2 m below the probe");
  ImportantLight above;
  above.centroid = {0.05, 0.0, 2.6};
  above.normal = {0.0, 0.0, -1.0};
  EXPECT_EQ(lightPlace(above, pose), "ceiling, straight above, 1.4 m");
}

}  // namespace
}  // namespace relume
