// The radiometry cache (radiometry_cache.h): a flat little-endian binary of the estimate, and the
// hash of its inputs.
#include "reconstruct/radiometry/radiometry_cache.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "reconstruct/base/file_io.h"
#include "reconstruct/base/finite.h"

namespace relume {

namespace {

namespace fs = std::filesystem;

constexpr char kMagic[8] = {'R', 'L', 'M', 'R', 'A', 'D', 'C', '1'};

// ---------------------------------------------------------------------------------------------
// The key: FNV-1a over the inputs, field by field (never whole structs: padding bytes would make
// the hash depend on garbage).

class Hasher {
 public:
  void bytes(const void* data, size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) {
      hash_ ^= p[i];
      hash_ *= 1099511628211ull;
    }
  }
  template <class T>
  void add(const T& value) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    bytes(&value, sizeof value);
  }
  void add(const glm::dvec3& v) {
    add(v.x);
    add(v.y);
    add(v.z);
  }
  void add(const std::string& s) {
    add(s.size());
    bytes(s.data(), s.size());
  }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 14695981039346656037ull;
};

// ---------------------------------------------------------------------------------------------
// Writing and reading

class Writer {
 public:
  template <class T>
  void pod(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&value);
    out_.insert(out_.end(), p, p + sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<uint64_t>(values.size()));
    const auto* p = reinterpret_cast<const char*>(values.data());
    out_.insert(out_.end(), p, p + values.size() * sizeof(T));
  }
  void str(const std::string& s) {
    pod(static_cast<uint64_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
  }
  void strings(const std::vector<std::string>& list) {
    pod(static_cast<uint64_t>(list.size()));
    for (const std::string& s : list) str(s);
  }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

/// Bounds-checked reads: a short or malformed file sets `failed` and yields zeros, never reads
/// past the end, never allocates more than the file could hold.
class Reader {
 public:
  explicit Reader(const std::string& data) : data_(data) {}
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value{};
    if (failed || data_.size() - pos_ < sizeof(T)) {
      failed = true;
      return value;
    }
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  /// A bool is stored as one byte, 0 or 1; any other value is malformed (and loading it as a bool
  /// would be undefined behaviour).
  bool boolean() {
    const uint8_t b = pod<uint8_t>();
    if (b > 1) failed = true;
    return b == 1;
  }
  template <class T>
  std::vector<T> vec() {
    const uint64_t n = pod<uint64_t>();
    std::vector<T> values;
    if (failed || n > (data_.size() - pos_) / sizeof(T)) {
      failed = true;
      return values;
    }
    values.resize(static_cast<size_t>(n));
    // (An empty vector's data() may be null, and memcpy from or to null is undefined even for
    // zero bytes: found by fuzzing.)
    if (n > 0) std::memcpy(values.data(), data_.data() + pos_, static_cast<size_t>(n) * sizeof(T));
    pos_ += static_cast<size_t>(n) * sizeof(T);
    return values;
  }
  std::string str() {
    const uint64_t n = pod<uint64_t>();
    if (failed || n > data_.size() - pos_) {
      failed = true;
      return {};
    }
    std::string s = data_.substr(pos_, static_cast<size_t>(n));
    pos_ += static_cast<size_t>(n);
    return s;
  }
  std::vector<std::string> strings() {
    const uint64_t n = pod<uint64_t>();
    std::vector<std::string> list;
    if (failed || n > data_.size() - pos_) {  // each string takes at least its 8-byte length
      failed = true;
      return list;
    }
    for (uint64_t i = 0; i < n && !failed; ++i) list.push_back(str());
    return list;
  }
  bool atEnd() const { return pos_ == data_.size(); }
  bool failed = false;

 private:
  const std::string& data_;
  size_t pos_ = 0;
};

void writeRadiometry(Writer& w, const Radiometry& r) {
  const PatchSet& ps = r.observed.patches;
  w.vec(ps.patches);
  w.pod(ps.total_area_m2);
  w.pod(ps.refined);
  w.strings(ps.warnings);

  const Observation& ob = r.observed.observation;
  w.vec(ob.patches);
  w.pod(ob.missed_solid_angle_sr);
  w.pod(ob.unused_solid_angle_sr);
  w.strings(ob.warnings);

  const FormFactors& ff = r.form_factors;
  w.pod(ff.matrix.rows);
  w.pod(ff.matrix.columns);
  w.vec(ff.matrix.row_start);
  w.vec(ff.matrix.column);
  w.vec(ff.matrix.value);
  w.vec(ff.escaped);
  w.vec(ff.explicit_source);
  w.pod(ff.rays_per_patch);
  w.pod(ff.rays_cast);
  w.pod(ff.milliseconds);
  w.strings(ff.warnings);

  const ReflectanceResult& rf = r.reflectance;
  w.vec(rf.patches);
  w.pod(static_cast<uint64_t>(rf.materials.size()));
  for (const MaterialReflectance& m : rf.materials) {
    w.pod(m.reflectance);
    w.pod(m.spread);
    w.pod(m.standard_error);
    w.pod(m.voters);
    w.pod(m.voting_area_m2);
    w.pod(m.visible_area_m2);
    w.pod(m.total_area_m2);
    w.pod(m.emitter_patches);
    w.pod(m.estimated);
    w.str(m.note);
  }
  w.pod(static_cast<uint64_t>(rf.iterations.size()));
  for (const HoleFillIteration& it : rf.iterations) {
    w.vec(it.reflectance);
    w.pod(it.max_change);
  }
  w.pod(rf.converged);
  w.pod(rf.final_change);
  w.vec(rf.emitters);
  w.strings(rf.notes);
  w.pod(rf.milliseconds);

  const ImportantLights& lights = r.lights;
  w.pod(static_cast<uint64_t>(lights.lights.size()));
  for (const ImportantLight& l : lights.lights) {
    w.vec(l.patches);
    w.pod(l.flux);
    w.pod(l.centroid);
    w.pod(l.normal);
    w.pod(l.area_m2);
    w.pod(l.material);
    w.pod(l.emitter);
    w.pod(l.share);
    w.pod(l.cumulative_share);
  }
  w.vec(lights.patch_is_important);
  w.pod(lights.carried_share);
  w.pod(lights.candidates);
  w.strings(lights.notes);

  w.pod(r.volume.has_value());
  if (r.volume) {
    const IrradianceVolume& v = *r.volume;
    w.pod(v.origin);
    w.pod(v.spacing);
    w.pod(v.nx);
    w.pod(v.ny);
    w.pod(v.nz);
    w.vec(v.all);
    w.vec(v.unimportant);
    w.vec(v.invalid);
    w.pod(v.rays_cast);
    w.pod(v.milliseconds);
    w.strings(v.warnings);
  }
  w.pod(r.timings);
  w.strings(r.notes);
}

bool readRadiometry(Reader& in, Radiometry& r) {
  PatchSet& ps = r.observed.patches;
  ps.patches = in.vec<Patch>();
  ps.total_area_m2 = in.pod<double>();
  ps.refined = in.pod<int>();
  ps.warnings = in.strings();

  Observation& ob = r.observed.observation;
  ob.patches = in.vec<PatchObservation>();
  ob.missed_solid_angle_sr = in.pod<double>();
  ob.unused_solid_angle_sr = in.pod<double>();
  ob.warnings = in.strings();

  FormFactors& ff = r.form_factors;
  ff.matrix.rows = in.pod<int>();
  ff.matrix.columns = in.pod<int>();
  ff.matrix.row_start = in.vec<int64_t>();
  ff.matrix.column = in.vec<int>();
  ff.matrix.value = in.vec<float>();
  ff.escaped = in.vec<float>();
  ff.explicit_source = in.vec<uint8_t>();
  ff.rays_per_patch = in.pod<int>();
  ff.rays_cast = in.pod<int64_t>();
  ff.milliseconds = in.pod<double>();
  ff.warnings = in.strings();

  ReflectanceResult& rf = r.reflectance;
  rf.patches = in.vec<PatchRadiometry>();
  const uint64_t materials = in.pod<uint64_t>();
  for (uint64_t i = 0; i < materials && !in.failed; ++i) {
    MaterialReflectance m;
    m.reflectance = in.pod<glm::dvec3>();
    m.spread = in.pod<glm::dvec3>();
    m.standard_error = in.pod<glm::dvec3>();
    m.voters = in.pod<int>();
    m.voting_area_m2 = in.pod<double>();
    m.visible_area_m2 = in.pod<double>();
    m.total_area_m2 = in.pod<double>();
    m.emitter_patches = in.pod<int>();
    m.estimated = in.boolean();
    m.note = in.str();
    rf.materials.push_back(std::move(m));
  }
  const uint64_t iterations = in.pod<uint64_t>();
  for (uint64_t i = 0; i < iterations && !in.failed; ++i) {
    HoleFillIteration it;
    it.reflectance = in.vec<glm::dvec3>();
    it.max_change = in.pod<double>();
    rf.iterations.push_back(std::move(it));
  }
  rf.converged = in.boolean();
  rf.final_change = in.pod<double>();
  rf.emitters = in.vec<int>();
  rf.notes = in.strings();
  rf.milliseconds = in.pod<double>();

  ImportantLights& lights = r.lights;
  const uint64_t count = in.pod<uint64_t>();
  for (uint64_t i = 0; i < count && !in.failed; ++i) {
    ImportantLight l;
    l.patches = in.vec<int>();
    l.flux = in.pod<glm::dvec3>();
    l.centroid = in.pod<glm::dvec3>();
    l.normal = in.pod<glm::dvec3>();
    l.area_m2 = in.pod<double>();
    l.material = in.pod<int>();
    l.emitter = in.boolean();
    l.share = in.pod<double>();
    l.cumulative_share = in.pod<double>();
    lights.lights.push_back(std::move(l));
  }
  lights.patch_is_important = in.vec<uint8_t>();
  lights.carried_share = in.pod<double>();
  lights.candidates = in.pod<int>();
  lights.notes = in.strings();

  if (in.boolean()) {
    IrradianceVolume v;
    v.origin = in.pod<glm::dvec3>();
    v.spacing = in.pod<glm::dvec3>();
    v.nx = in.pod<int>();
    v.ny = in.pod<int>();
    v.nz = in.pod<int>();
    v.all = in.vec<IrradianceSH>();
    v.unimportant = in.vec<IrradianceSH>();
    v.invalid = in.vec<uint8_t>();
    v.rays_cast = in.pod<int64_t>();
    v.milliseconds = in.pod<double>();
    v.warnings = in.strings();
    r.volume = std::move(v);
  }
  r.timings = in.pod<RadiometryTimings>();
  r.notes = in.strings();
  return !in.failed;
}

/// What must hold for the arrays to index each other safely.
bool consistent(const Radiometry& r) {
  const size_t n = r.observed.patches.patches.size();
  const FormFactors& ff = r.form_factors;
  if (r.observed.observation.patches.size() != n || r.reflectance.patches.size() != n ||
      ff.escaped.size() != n || ff.explicit_source.size() != n ||
      static_cast<size_t>(ff.matrix.rows) != n || static_cast<size_t>(ff.matrix.columns) != n ||
      ff.matrix.row_start.size() != n + 1 || ff.matrix.column.size() != ff.matrix.value.size() ||
      ff.matrix.row_start.front() != 0 ||
      ff.matrix.row_start.back() != static_cast<int64_t>(ff.matrix.column.size())) {
    return false;
  }
  for (size_t i = 0; i < n; ++i) {
    if (ff.matrix.row_start[i] > ff.matrix.row_start[i + 1]) return false;
  }
  for (int c : ff.matrix.column) {
    if (c < 0 || static_cast<size_t>(c) >= n) return false;
  }
  if (!r.lights.patch_is_important.empty() && r.lights.patch_is_important.size() != n) {
    return false;
  }
  for (const ImportantLight& l : r.lights.lights) {
    for (int p : l.patches) {
      if (p < 0 || static_cast<size_t>(p) >= n) return false;
    }
  }
  for (int e : r.reflectance.emitters) {
    if (e < 0 || static_cast<size_t>(e) >= n) return false;
  }
  // Fields later code uses as indices or switches on: a patch's corner count and material, its
  // role, the bool inside the patch record (read as a byte: any value but 0 or 1 is malformed),
  // every iteration's table and every light's material.
  const size_t materials = r.reflectance.materials.size();
  for (const Patch& p : r.observed.patches.patches) {
    if ((p.corner_count != 3 && p.corner_count != 4) || p.material < 0 ||
        static_cast<size_t>(p.material) >= materials) {
      return false;
    }
    // The geometry the ray scene is rebuilt from: a damaged coordinate would reach Embree.
    for (int c = 0; c < p.corner_count; ++c) {
      if (!isFinite(p.corners[static_cast<size_t>(c)])) return false;
    }
    if (!isFinite(p.centre) || !isFinite(p.normal) || !std::isfinite(p.area_m2)) return false;
  }
  for (const PatchRadiometry& p : r.reflectance.patches) {
    uint8_t voted = 0;
    static_assert(sizeof(p.voted) == 1);
    std::memcpy(&voted, &p.voted, 1);
    if (voted > 1 || (p.role != PatchRole::kSeen && p.role != PatchRole::kHidden &&
                      p.role != PatchRole::kEmitter)) {
      return false;
    }
  }
  for (const HoleFillIteration& it : r.reflectance.iterations) {
    if (it.reflectance.size() != materials) return false;
  }
  for (const ImportantLight& l : r.lights.lights) {
    if (l.material < -1 || l.material >= static_cast<int>(materials)) return false;
  }
  if (r.volume) {
    const IrradianceVolume& v = *r.volume;
    // Each side in range before the product, which would overflow for damaged sides (found by
    // fuzzing); 2^16 per side is far beyond any volume (the settings allow up to a few hundred).
    constexpr int kMaxSide = 1 << 16;
    for (const int side : {v.nx, v.ny, v.nz}) {
      if (side < 1 || side > kMaxSide) return false;
    }
    // The grid's frame, which every lookup turns into indices.
    if (!isFinite(v.origin) || !isFinite(v.spacing) || !(v.spacing.x > 0.0) ||
        !(v.spacing.y > 0.0) || !(v.spacing.z > 0.0)) {
      return false;
    }
    const int64_t points = int64_t(v.nx) * v.ny * v.nz;
    if (static_cast<int64_t>(v.all.size()) != points || v.unimportant.size() != v.all.size() ||
        v.invalid.size() != v.all.size()) {
      return false;
    }
  }
  return true;
}

std::string hex(uint64_t key) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(key));
  return text;
}

/// Keeps the newest `keep` radiometry caches in `folder` besides `current`.
void pruneCaches(const fs::path& folder, const fs::path& current, int keep) {
  std::error_code ec;
  std::vector<std::pair<fs::file_time_type, fs::path>> others;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (e.path() == current || name.rfind("radiometry-", 0) != 0 || e.path().extension() != ".bin")
      continue;
    others.emplace_back(e.last_write_time(ec), e.path());
  }
  std::sort(others.begin(), others.end(), std::greater<>());
  for (size_t i = static_cast<size_t>(std::max(keep, 0)); i < others.size(); ++i) {
    fs::remove(others[i].second, ec);
  }
}

}  // namespace

uint64_t radiometryInputKey(const RoomMesh& mesh, const EnvironmentMap& map, const ProbePose& pose,
                            const glm::dvec3& bounds_min, const glm::dvec3& bounds_max,
                            const RadiometryOptions& o) {
  Hasher h;
  h.add(kRadiometryCacheVersion);
  // The mesh: every face's material, primitive and points in order.
  h.add(mesh.mesh.n_faces());
  for (const auto& f : mesh.mesh.faces()) {
    h.add(mesh.mesh.property(mesh.material, f));
    h.add(mesh.mesh.property(mesh.primitive, f));
    for (const auto& v : mesh.mesh.fv_range(f)) {
      const auto& p = mesh.mesh.point(v);
      h.add(glm::dvec3(p[0], p[1], p[2]));
    }
    h.add(-1);  // face separator
  }
  h.add(mesh.materials.size());
  for (const MaterialGroup& m : mesh.materials) h.add(m.name);
  // The probe: where, how turned, and every pixel it saw.
  h.add(pose.centre_in_world);
  for (int c = 0; c < 3; ++c) h.add(pose.world_from_probe[c]);
  h.add(map.radiance.width);
  h.add(map.radiance.height);
  h.bytes(map.radiance.pixels.data(), map.radiance.pixels.size() * sizeof(glm::vec3));
  h.add(map.confidence.width);
  h.add(map.confidence.height);
  h.bytes(map.confidence.values.data(), map.confidence.values.size() * sizeof(float));
  h.add(bounds_min);
  h.add(bounds_max);
  // Every option (add new fields here: a field left out would let a stale cache be read).
  h.add(o.patches.max_area_m2);
  h.add(o.patches.min_area_m2);
  h.add(o.patches.refine_contrast);
  h.add(o.patches.refine_min_pixels);
  h.add(o.patches.max_refine_levels);
  h.add(o.patches.max_patches);
  h.add(o.observe.visibility_samples);
  h.add(o.observe.min_confidence);
  h.add(o.observe.pixel_supersampling);
  h.add(o.form_factors.rays_per_patch);
  h.add(o.form_factors.source_samples);
  h.add(o.form_factors.seed);
  h.add(o.explicit_source_ratio);
  const ReflectanceOptions& rf = o.reflectance;
  h.add(rf.min_observed_fraction);
  h.add(rf.min_vote_fraction);
  h.add(rf.min_vote_view_cos);
  h.add(rf.min_vote_irradiance);
  h.add(rf.emitter_reflectance);
  h.add(rf.huber_k);
  h.add(rf.tolerance);
  h.add(rf.max_iterations);
  h.add(rf.unknown_reflectance);
  h.add(o.lights.count);
  h.add(o.lights.flux_fraction);
  h.add(o.lights.max_count);
  h.add(o.lights.cluster);
  h.add(o.compute_volume);
  if (o.compute_volume) {
    h.add(o.volume.resolution_x);
    h.add(o.volume.resolution_y);
    h.add(o.volume.resolution_z);
    h.add(o.volume.rays_per_point);
    h.add(o.volume.inset_m);
    h.add(o.volume.important_samples);
    h.add(o.volume.seed);
  }
  return h.value();
}

fs::path radiometryCachePath(const fs::path& project_file, uint64_t key) {
  std::string name = project_file.filename().string();
  for (const char* suffix : {".relume.json", ".json"}) {
    const std::string s = suffix;
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
      name.resize(name.size() - s.size());
      break;
    }
  }
  return project_file.parent_path() / (name + ".cache") / ("radiometry-" + hex(key) + ".bin");
}

Status saveRadiometryCache(const Radiometry& radiometry, uint64_t key, const fs::path& file,
                           int keep) {
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) {
    return Error{file.parent_path().string() + ": cannot create the cache folder (" + ec.message() +
                 ")"};
  }
  Writer w;
  for (char c : kMagic) w.pod(c);
  w.pod(kRadiometryCacheVersion);
  w.pod(key);
  writeRadiometry(w, radiometry);
  Status s = writeFileAtomically(file, w.bytes());
  if (s) pruneCaches(file.parent_path(), file, keep);
  return s;
}

Expected<Radiometry> loadRadiometryCache(const fs::path& file, uint64_t key) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{file.string() + ": no such cache"};
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Reader reader(data);
  for (char c : kMagic) {
    if (reader.pod<char>() != c) return Error{file.string() + ": not a Relume radiometry cache"};
  }
  const uint32_t version = reader.pod<uint32_t>();
  if (reader.failed || version != kRadiometryCacheVersion) {
    return Error{file.string() + ": cache format " + std::to_string(version) +
                 ", this build reads " + std::to_string(kRadiometryCacheVersion)};
  }
  if (reader.pod<uint64_t>() != key) {
    return Error{file.string() + ": the cache is for other inputs"};
  }
  Radiometry r;
  if (!readRadiometry(reader, r) || !reader.atEnd()) {
    return Error{file.string() + ": the cache is truncated or malformed"};
  }
  if (!consistent(r)) {
    return Error{file.string() +
                 ": the cache's arrays do not agree, or hold values no estimate writes"};
  }
  Expected<RayScene> scene = buildPatchScene(r.observed.patches);
  if (!scene) return Error{file.string() + ": " + scene.error().message};
  r.observed.scene = std::move(scene.value());
  return r;
}

Expected<Radiometry> estimateRadiometryCached(
    const RoomMesh& mesh, const EnvironmentMap& map, const ProbePose& pose,
    const glm::dvec3& bounds_min, const glm::dvec3& bounds_max, const RadiometryOptions& options,
    const fs::path& project_file, const ProgressFn& progress, bool* from_cache, std::string* note) {
  if (from_cache) *from_cache = false;
  if (note) note->clear();
  const uint64_t key = radiometryInputKey(mesh, map, pose, bounds_min, bounds_max, options);
  const fs::path file = radiometryCachePath(project_file, key);
  std::error_code ec;
  if (fs::exists(file, ec)) {
    Expected<Radiometry> cached = loadRadiometryCache(file, key);
    if (cached) {
      if (from_cache) *from_cache = true;
      reportProgress(progress, 1.0, "read from the cache");
      return cached;
    }
    if (note) *note = cached.error().message + "; estimating again";
  }
  Expected<Radiometry> computed =
      estimateRadiometry(mesh, map, pose, bounds_min, bounds_max, options, progress);
  if (!computed) return computed;
  if (Status s = saveRadiometryCache(*computed, key, file); !s && note) {
    *note += (note->empty() ? "" : "; ") + ("not cached: " + s.message());
  }
  return computed;
}

}  // namespace relume
