// The radiometry cache (reconstruct/radiometry/radiometry_cache.h): the key follows every input and
// nothing else; a saved estimate reads back bit for bit; damaged files (truncated, wrong magic,
// wrong key, flipped bytes) are clear errors naming the file and never a crash or an inconsistent
// result; estimateRadiometryCached reads its own cache, survives a folder it cannot write, and
// prunes.
#include "reconstruct/radiometry/radiometry_cache.h"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/radiometry_rooms.h"
#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;
using glm::dvec3;
using test::lampBoxRoom;

EnvironmentMap makeMap() {
  EnvironmentMap map;
  map.radiance = Image(64, 32, glm::vec3(0.4f, 0.35f, 0.3f));
  map.confidence = ScalarImage(64, 32, 1.0f);
  for (int x = 40; x < 48; ++x) {
    for (int y = 0; y < 4; ++y) map.radiance.at(x, y) = glm::vec3(30.0f);
  }
  return map;
}

ProbePose makePose() {
  ProbePose pose;
  pose.centre_in_world = dvec3(0.9, 0.8, 1.1);
  return pose;
}

RadiometryOptions smallOptions() {
  RadiometryOptions o;
  o.patches.max_area_m2 = 0.4;
  o.patches.max_refine_levels = 1;
  o.form_factors.rays_per_patch = 16;
  o.compute_volume = true;
  o.volume.resolution_x = o.volume.resolution_y = o.volume.resolution_z = 2;
  o.volume.rays_per_point = 16;
  return o;
}

const dvec3 kLo(0.0), kHi(2.0);

uint64_t keyOf(const RoomMesh& mesh, const EnvironmentMap& map, const ProbePose& pose,
               const RadiometryOptions& o) {
  return radiometryInputKey(mesh, map, pose, kLo, kHi, o);
}

// One estimate shared by the tests (small: ~60 patches, a 2^3 volume).
const Radiometry& estimate() {
  static const Radiometry r = [] {
    const RoomMesh room = lampBoxRoom();
    Expected<Radiometry> e =
        estimateRadiometry(room, makeMap(), makePose(), kLo, kHi, smallOptions());
    EXPECT_TRUE(e.ok()) << (e.ok() ? "" : e.error().message);
    return e.ok() ? std::move(e.value()) : Radiometry{};
  }();
  return r;
}

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool sameBytes(const dvec3& a, const dvec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expectIdentical(const Radiometry& a, const Radiometry& b) {
  ASSERT_EQ(a.observed.patches.size(), b.observed.patches.size());
  ASSERT_EQ(a.reflectance.materials.size(), b.reflectance.materials.size());
  for (size_t m = 0; m < a.reflectance.materials.size(); ++m) {
    const MaterialReflectance &x = a.reflectance.materials[m], &y = b.reflectance.materials[m];
    EXPECT_TRUE(sameBytes(x.reflectance, y.reflectance)) << m;
    EXPECT_TRUE(sameBytes(x.spread, y.spread)) << m;
    EXPECT_EQ(x.estimated, y.estimated);
    EXPECT_EQ(x.voters, y.voters);
    EXPECT_EQ(x.note, y.note);
  }
  for (size_t i = 0; i < a.reflectance.patches.size(); ++i) {
    EXPECT_TRUE(sameBytes(a.reflectance.patches[i].radiosity, b.reflectance.patches[i].radiosity));
    EXPECT_EQ(a.reflectance.patches[i].role, b.reflectance.patches[i].role);
  }
  EXPECT_TRUE(sameBytes(a.form_factors.matrix.row_start, b.form_factors.matrix.row_start));
  EXPECT_TRUE(sameBytes(a.form_factors.matrix.column, b.form_factors.matrix.column));
  EXPECT_TRUE(sameBytes(a.form_factors.matrix.value, b.form_factors.matrix.value));
  EXPECT_EQ(a.reflectance.emitters, b.reflectance.emitters);
  EXPECT_EQ(a.reflectance.iterations.size(), b.reflectance.iterations.size());
  EXPECT_EQ(a.lights.lights.size(), b.lights.lights.size());
  EXPECT_EQ(a.lights.patch_is_important, b.lights.patch_is_important);
  EXPECT_EQ(a.notes, b.notes);
  ASSERT_EQ(a.volume.has_value(), b.volume.has_value());
  if (a.volume) {
    EXPECT_EQ(a.volume->nx, b.volume->nx);
    EXPECT_TRUE(sameBytes(a.volume->all, b.volume->all));
    EXPECT_TRUE(sameBytes(a.volume->unimportant, b.volume->unimportant));
    EXPECT_EQ(a.volume->invalid, b.volume->invalid);
  }
  // The ray scene is rebuilt from the patches: it hits the same patch.
  ASSERT_FALSE(b.observed.scene.empty());
  const RayHit ha = a.observed.scene.intersect({0.9f, 0.8f, 1.1f}, {0.3f, 0.2f, -1.0f});
  const RayHit hb = b.observed.scene.intersect({0.9f, 0.8f, 1.1f}, {0.3f, 0.2f, -1.0f});
  EXPECT_EQ(ha.id, hb.id);
}

// What a loaded estimate must satisfy for later code to index it safely.
void expectStructurallySound(const Radiometry& r) {
  const size_t n = r.observed.patches.patches.size();
  const size_t materials = r.reflectance.materials.size();
  ASSERT_EQ(r.observed.observation.patches.size(), n);
  ASSERT_EQ(r.reflectance.patches.size(), n);
  for (const Patch& p : r.observed.patches.patches) {
    ASSERT_TRUE(p.corner_count == 3 || p.corner_count == 4) << p.corner_count;
    ASSERT_TRUE(p.material >= 0 && static_cast<size_t>(p.material) < materials) << p.material;
  }
  for (const PatchRadiometry& p : r.reflectance.patches) {
    ASSERT_TRUE(p.role == PatchRole::kSeen || p.role == PatchRole::kHidden ||
                p.role == PatchRole::kEmitter);
  }
  for (const HoleFillIteration& it : r.reflectance.iterations) {
    ASSERT_EQ(it.reflectance.size(), materials);
  }
  for (const ImportantLight& l : r.lights.lights) {
    ASSERT_TRUE(l.material >= -1 && l.material < static_cast<int>(materials));
    for (int p : l.patches) ASSERT_TRUE(p >= 0 && static_cast<size_t>(p) < n);
  }
  for (int c : r.form_factors.matrix.column) ASSERT_TRUE(c >= 0 && static_cast<size_t>(c) < n);
}

// ---------------------------------------------------------------------------------------------
// The key

TEST(RadiometryCache, KeyChangesWithEveryInputAndNothingElse) {
  const RoomMesh room = lampBoxRoom();
  const EnvironmentMap map = makeMap();
  const ProbePose pose = makePose();
  const RadiometryOptions options = smallOptions();
  const uint64_t key = keyOf(room, map, pose, options);

  // The same inputs, built again: the same key.
  EXPECT_EQ(keyOf(lampBoxRoom(), makeMap(), makePose(), smallOptions()), key);

  // A mesh vertex.
  EXPECT_NE(keyOf(lampBoxRoom(2.0 + 1e-9), map, pose, options), key);
  // A material's name.
  {
    RoomMesh renamed = lampBoxRoom();
    renamed.materials[2].name = "wall";
    EXPECT_NE(keyOf(renamed, map, pose, options), key);
  }
  // The map: one pixel, one confidence value.
  {
    EnvironmentMap m = makeMap();
    m.radiance.at(10, 10).g += 1e-6f;
    EXPECT_NE(keyOf(room, m, pose, options), key);
    EnvironmentMap c = makeMap();
    c.confidence.at(3, 3) = 0.9f;
    EXPECT_NE(keyOf(room, c, pose, options), key);
  }
  // The pose: where, and how turned.
  {
    ProbePose p = makePose();
    p.centre_in_world.z += 1e-9;
    EXPECT_NE(keyOf(room, map, p, options), key);
    ProbePose q = makePose();
    q.world_from_probe[0][1] = 1e-9;
    EXPECT_NE(keyOf(room, map, q, options), key);
  }
  // The volume's bounds.
  EXPECT_NE(radiometryInputKey(room, map, pose, kLo, dvec3(2.0, 2.0, 2.1), options), key);
  // Options.
  {
    RadiometryOptions o = smallOptions();
    o.form_factors.rays_per_patch = 17;
    EXPECT_NE(keyOf(room, map, pose, o), key);
    o = smallOptions();
    o.volume.resolution_y = 3;
    EXPECT_NE(keyOf(room, map, pose, o), key);
    o = smallOptions();
    o.patches.max_area_m2 = 0.3;
    EXPECT_NE(keyOf(room, map, pose, o), key);
    o = smallOptions();
    o.reflectance.max_iterations = 3;
    EXPECT_NE(keyOf(room, map, pose, o), key);
    o = smallOptions();
    o.lights.count = 2;
    EXPECT_NE(keyOf(room, map, pose, o), key);
    o = smallOptions();
    o.form_factors.seed = 2;
    EXPECT_NE(keyOf(room, map, pose, o), key);
    o = smallOptions();
    o.compute_volume = false;
    const uint64_t no_volume = keyOf(room, map, pose, o);
    EXPECT_NE(no_volume, key);
    // Without a volume its settings do not matter.
    o.volume.resolution_x = 9;
    o.volume.rays_per_point = 99;
    EXPECT_EQ(keyOf(room, map, pose, o), no_volume);
  }
}

TEST(RadiometryCache, CachePathIsBesideTheProject) {
  EXPECT_EQ(radiometryCachePath("/a/b/room.relume.json", 0x1234),
            fs::path("/a/b/room.cache/radiometry-0000000000001234.bin"));
  EXPECT_EQ(radiometryCachePath("/a/b/hotel.json", 0xffffffffffffffffull),
            fs::path("/a/b/hotel.cache/radiometry-ffffffffffffffff.bin"));
}

// ---------------------------------------------------------------------------------------------
// Save and load

TEST(RadiometryCache, SaveThenLoadIsBitExact) {
  const Radiometry& r = estimate();
  ASSERT_GT(r.observed.patches.size(), 0);
  ASSERT_TRUE(r.volume.has_value());
  const fs::path file = test::outputDir() / "c.cache" / "radiometry-1.bin";
  const Status saved = saveRadiometryCache(r, 42, file);
  ASSERT_TRUE(saved) << saved.message();
  Expected<Radiometry> loaded = loadRadiometryCache(file, 42);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  expectIdentical(r, *loaded);
}

TEST(RadiometryCache, DamagedFilesAreClearErrorsNamingTheFile) {
  const Radiometry& r = estimate();
  const fs::path dir = test::outputDir();
  const fs::path good = dir / "radiometry-good.bin";
  ASSERT_TRUE(saveRadiometryCache(r, 7, good));
  const std::string bytes = test::readBytes(good);
  ASSERT_GT(bytes.size(), 1000u);
  const fs::path bad = dir / "radiometry-bad.bin";
  const auto expectError = [&](const std::string& content, const std::string& what,
                               uint64_t key = 7) -> std::string {
    test::writeBytes(bad, content);
    Expected<Radiometry> loaded = loadRadiometryCache(bad, key);
    EXPECT_FALSE(loaded.ok()) << what;
    if (loaded.ok()) return {};
    EXPECT_NE(loaded.error().message.find(bad.string()), std::string::npos)
        << what << ": " << loaded.error().message;
    return loaded.error().message;
  };
  // Missing.
  {
    Expected<Radiometry> missing = loadRadiometryCache(dir / "nothing.bin", 7);
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().message.find("nothing.bin"), std::string::npos);
  }
  // Truncated: at the header, in the middle, one byte short; and empty.
  for (size_t size : {size_t{0}, size_t{5}, size_t{20}, bytes.size() / 2, bytes.size() - 1}) {
    expectError(bytes.substr(0, size), "truncated to " + std::to_string(size));
  }
  // One byte too many.
  EXPECT_NE(expectError(bytes + "x", "a byte appended").find("malformed"), std::string::npos);
  // Wrong magic.
  {
    std::string b = bytes;
    b[0] = 'X';
    EXPECT_NE(expectError(b, "magic").find("not a Relume radiometry cache"), std::string::npos);
  }
  // Another version.
  {
    std::string b = bytes;
    b[8] = static_cast<char>(b[8] + 1);
    EXPECT_NE(expectError(b, "version").find("cache format"), std::string::npos);
  }
  // The wrong key.
  EXPECT_NE(expectError(bytes, "key", 8).find("other inputs"), std::string::npos);
}

TEST(RadiometryCache, FlippedBytesNeverCrashOrGiveAnUnsoundEstimate) {
  const Radiometry& r = estimate();
  const fs::path dir = test::outputDir();
  const fs::path good = dir / "radiometry-good.bin";
  ASSERT_TRUE(saveRadiometryCache(r, 7, good));
  const std::string bytes = test::readBytes(good);
  // The structural fields at known places: the patch count (offset 20, after the magic, the
  // version and the key), and the first patch's corner count, face and material.
  constexpr size_t kHeader = 8 + 4 + 8, kFirstPatch = kHeader + 8;
  std::set<size_t> positions = {kHeader,
                                kHeader + 3,
                                kFirstPatch + offsetof(Patch, corner_count),
                                kFirstPatch + offsetof(Patch, material),
                                kFirstPatch + sizeof(Patch) + offsetof(Patch, corner_count),
                                kFirstPatch + sizeof(Patch) + offsetof(Patch, material)};
  // And a sweep over the whole file (every field type is hit somewhere).
  const size_t stride = std::max<size_t>(1, bytes.size() / 300);
  for (size_t p = 0; p < bytes.size(); p += stride) positions.insert(p);
  for (size_t p = bytes.size() - 64; p < bytes.size(); ++p) positions.insert(p);  // the tail
  const fs::path bad = dir / "radiometry-bad.bin";
  int errors = 0, loaded_ok = 0;
  for (size_t pos : positions) {
    std::string b = bytes;
    b[pos] = static_cast<char>(b[pos] ^ 0xff);
    test::writeBytes(bad, b);
    Expected<Radiometry> loaded = loadRadiometryCache(bad, 7);
    if (!loaded.ok()) {
      ++errors;
      EXPECT_NE(loaded.error().message.find(bad.string()), std::string::npos)
          << "byte " << pos << ": " << loaded.error().message;
      continue;
    }
    ++loaded_ok;  // a flip inside a float or a note: values change, the structure must not
    SCOPED_TRACE("byte " + std::to_string(pos));
    expectStructurallySound(*loaded);
  }
  // The structural positions listed first are all errors.
  for (size_t pos : {kHeader, kFirstPatch + offsetof(Patch, corner_count),
                     kFirstPatch + offsetof(Patch, material)}) {
    std::string b = bytes;
    b[pos] = static_cast<char>(b[pos] ^ 0xff);
    test::writeBytes(bad, b);
    EXPECT_FALSE(loadRadiometryCache(bad, 7).ok()) << "byte " << pos;
  }
  EXPECT_GT(errors, 0);
  EXPECT_GT(loaded_ok, 0);
  test::reportMeasured("flipped_positions", static_cast<double>(positions.size()));
  test::reportMeasured("flips_rejected", errors);
}

// ---------------------------------------------------------------------------------------------
// estimateRadiometryCached

TEST(RadiometryCache, SecondCallReadsTheCacheAndGivesTheSameResult) {
  const fs::path project = test::outputDir() / "room.relume.json";
  const RoomMesh room = lampBoxRoom();
  const EnvironmentMap map = makeMap();
  bool from_cache = true;
  std::string note = "x";
  Expected<Radiometry> first = estimateRadiometryCached(
      room, map, makePose(), kLo, kHi, smallOptions(), project, {}, &from_cache, &note);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_FALSE(from_cache);
  EXPECT_EQ(note, "");
  const fs::path file = radiometryCachePath(project, keyOf(room, map, makePose(), smallOptions()));
  EXPECT_TRUE(fs::exists(file)) << file;

  std::vector<double> fractions;
  Expected<Radiometry> second = estimateRadiometryCached(
      room, map, makePose(), kLo, kHi, smallOptions(), project,
      [&](double f, auto) {
        fractions.push_back(f);
        return true;
      },
      &from_cache, &note);
  ASSERT_TRUE(second.ok()) << second.error().message;
  EXPECT_TRUE(from_cache);
  EXPECT_EQ(note, "");
  ASSERT_FALSE(fractions.empty());
  EXPECT_EQ(fractions.back(), 1.0);
  expectIdentical(*first, *second);

  // A damaged cache is reported and estimated again (and rewritten).
  std::string bytes = test::readBytes(file);
  test::writeBytes(file, bytes.substr(0, bytes.size() / 2));
  Expected<Radiometry> third = estimateRadiometryCached(
      room, map, makePose(), kLo, kHi, smallOptions(), project, {}, &from_cache, &note);
  ASSERT_TRUE(third.ok()) << third.error().message;
  EXPECT_FALSE(from_cache);
  EXPECT_NE(note.find("estimating again"), std::string::npos) << note;
  EXPECT_EQ(test::readBytes(file).size(), bytes.size());
  expectIdentical(*first, *third);

  // Another input: not read from this cache.
  RadiometryOptions other = smallOptions();
  other.form_factors.rays_per_patch = 25;
  Expected<Radiometry> fourth = estimateRadiometryCached(room, map, makePose(), kLo, kHi, other,
                                                         project, {}, &from_cache, &note);
  ASSERT_TRUE(fourth.ok());
  EXPECT_FALSE(from_cache);
}

TEST(RadiometryCache, UnwritableCacheFolderStillGivesTheResultWithANote) {
  const fs::path dir = test::outputDir();
  const fs::path project = dir / "room.relume.json";
  // A file where the cache folder would go: the folder cannot be made (whoever runs the test).
  test::writeBytes(dir / "room.cache", "in the way");
  bool from_cache = true;
  std::string note;
  Expected<Radiometry> r =
      estimateRadiometryCached(lampBoxRoom(), makeMap(), makePose(), kLo, kHi, smallOptions(),
                               project, {}, &from_cache, &note);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(from_cache);
  EXPECT_NE(note.find("not cached"), std::string::npos) << note;
  EXPECT_NE(note.find("room.cache"), std::string::npos) << note;
  expectIdentical(estimate(), *r);
}

TEST(RadiometryCache, OldCachesArePrunedToKeep) {
  const Radiometry& r = estimate();
  const fs::path folder = test::outputDir() / "room.cache";
  const auto name = [&](uint64_t key) {
    return radiometryCachePath(folder.parent_path() / "room.relume.json", key);
  };
  const fs::file_time_type t0 = fs::file_time_type::clock::now() - std::chrono::hours(1);
  for (uint64_t key = 1; key <= 4; ++key) {
    ASSERT_TRUE(saveRadiometryCache(r, key, name(key), 10));
    fs::last_write_time(name(key), t0 + std::chrono::minutes(key));  // 1 oldest, 4 newest
  }
  test::writeBytes(folder / "other.txt", "not a cache");  // left alone
  ASSERT_TRUE(saveRadiometryCache(r, 5, name(5), 2));
  EXPECT_TRUE(fs::exists(name(5)));
  EXPECT_TRUE(fs::exists(name(4)));
  EXPECT_TRUE(fs::exists(name(3)));
  EXPECT_FALSE(fs::exists(name(2)));
  EXPECT_FALSE(fs::exists(name(1)));
  EXPECT_TRUE(fs::exists(folder / "other.txt"));
}

}  // namespace
}  // namespace relume
