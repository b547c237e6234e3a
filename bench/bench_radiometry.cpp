// Radiometry: time and reflectance error against patch size, rays per patch and hole-filling
// iterations, and the irradiance volume's time against its error (issue 4, "Speed against
// error"; DESIGN.md section 5). Ground truth: the Blender test room (tests/fixtures/blender/
// radiometry_room, rendered by Cycles from tools/blender/make_radiometry_room.py), with the
// exact mesh imported, as tests/reconstruct/radiometry/radiometry_blender_test.cpp loads it.
//
// The peer in the same run is the paper's own method (section 3.2, Table 1) on the same probe and
// mesh: patches by area threshold only (no refinement), every form factor from hemisphere rays
// (no explicit area sampling of the lamps), a plain average of every seen patch's B/E per
// material, and two iterations of hole filling. Cycles is a second reference: the fixture records
// how long it took to render the probe this estimate inverts.
//
// The volume has no analytic truth here, so its error is measured against a reference volume of
// the same grid gathered with 16x the rays per point (its own Monte Carlo error is a quarter of
// the 1024-ray volume's, so the measured error overstates the true one by about 3%).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_report.h"
#include "benchmarks.h"
#include "reconstruct/io/hdr_io.h"
#include "reconstruct/model/mesh_import.h"
#include "reconstruct/radiometry/radiometry.h"

namespace relume::bench {
namespace {

using json = nlohmann::json;

constexpr double kTargetSeconds = 5.0;  // issue 4: estimate, and volume, each under 5 s
constexpr double kTolSeen = 0.02, kTolHidden = 0.05;

glm::dvec3 vec3(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

/// The Blender room, loaded once.
struct BlenderRoom {
  RoomMesh mesh;
  EnvironmentMap map;
  ProbePose pose;
  glm::dvec3 lo{1e9}, hi{-1e9};
  json truth;
};

BlenderRoom loadRoom(const std::filesystem::path& dir) {
  BlenderRoom room;
  {
    std::ifstream in(dir / "truth.json");
    if (!in) throw std::runtime_error("cannot read " + (dir / "truth.json").string());
    room.truth = json::parse(in);
  }
  Expected<RoomMesh> mesh = importRoomMesh(dir / "room.obj");
  if (!mesh) throw std::runtime_error(mesh.error().message);
  room.mesh = std::move(*mesh);
  const json& probe = room.truth["probes"][0];
  Expected<LoadedImage> read = readImage(dir / probe["file"].get<std::string>());
  if (!read) throw std::runtime_error(read.error().message);
  room.map.radiance = std::move(read->image);
  room.map.confidence = ScalarImage(room.map.radiance.width, room.map.radiance.height, 1.0f);
  room.pose.centre_in_world = vec3(probe["position"]);
  for (const auto& v : room.mesh.mesh.vertices()) {
    const auto& p = room.mesh.mesh.point(v);
    room.lo = glm::min(room.lo, glm::dvec3(p[0], p[1], p[2]));
    room.hi = glm::max(room.hi, glm::dvec3(p[0], p[1], p[2]));
  }
  return room;
}

/// The material group of that name, or -1.
int groupIndex(const RoomMesh& mesh, const std::string& name) {
  for (size_t i = 0; i < mesh.materials.size(); ++i)
    if (mesh.materials[i].name == name) return static_cast<int>(i);
  return -1;
}

struct Errors {
  double worst_seen = 0.0;    // worst absolute per-channel error, mostly seen materials
  double worst_hidden = 0.0;  // ... mostly hidden ones (probe sees under half their area)
  double mean = 0.0;          // mean absolute per-channel error over every non-emitter
  std::string worst_seen_name, worst_hidden_name;
  bool finite = true;
  bool emitters_found = true;  // every emitter material has emitter patches

  bool meetsTarget() const {
    return finite && emitters_found && worst_seen <= kTolSeen && worst_hidden <= kTolHidden;
  }
};

/// `reflectance` per material group (of room.mesh.materials) against the truth, by name.
Errors compareReflectance(const BlenderRoom& room, const std::vector<glm::dvec3>& reflectance,
                          const std::vector<MaterialReflectance>* materials) {
  Errors e;
  const json& visible = room.truth["probes"][0]["visible_area_fraction"];
  double sum = 0.0;
  int count = 0;
  for (const json& m : room.truth["materials"]) {
    const std::string name = m["name"];
    const int g = groupIndex(room.mesh, name);
    if (g < 0) throw std::runtime_error("radiometry bench: material " + name + " not in room.obj");
    if (m["emitter"].get<bool>()) {
      if (materials && (*materials)[g].emitter_patches == 0) e.emitters_found = false;
      continue;
    }
    const glm::dvec3 albedo = vec3(m["albedo"]);
    const bool seen = visible.contains(name) && visible[name].get<double>() >= 0.5;
    for (int k = 0; k < 3; ++k) {
      const double err = std::abs(reflectance[g][k] - albedo[k]);
      if (!std::isfinite(err)) {
        e.finite = false;
        continue;
      }
      double& worst = seen ? e.worst_seen : e.worst_hidden;
      if (err > worst) (seen ? e.worst_seen_name : e.worst_hidden_name) = name;
      worst = std::max(worst, err);
      sum += err;
      ++count;
    }
  }
  e.mean = count > 0 ? sum / count : 0.0;
  return e;
}

std::vector<glm::dvec3> finalReflectance(const Radiometry& r) {
  std::vector<glm::dvec3> out;
  for (const MaterialReflectance& m : r.reflectance.materials) out.push_back(m.reflectance);
  return out;
}

struct Run {
  double seconds = 0.0;  // median wall time of estimateRadiometry
  Errors errors;
  int patches = 0;
  int refined = 0;
  int iterations = 0;
  int rays_per_patch = 0;
  std::optional<Radiometry> result;  // the last run's
};

Run runEstimate(const BlenderRoom& room, RadiometryOptions options, int repeats) {
  options.compute_volume = false;
  Run run;
  std::string failure;
  run.seconds = medianSeconds(
      [&] {
        Expected<Radiometry> r =
            estimateRadiometry(room.mesh, room.map, room.pose, room.lo, room.hi, options);
        if (!r) {
          failure = r.error().message;
          return;
        }
        run.result = std::move(*r);
      },
      repeats, false);
  if (!failure.empty()) throw std::runtime_error("radiometry bench: " + failure);
  const Radiometry& r = *run.result;
  run.errors = compareReflectance(room, finalReflectance(r), &r.reflectance.materials);
  run.patches = r.observed.patches.size();
  run.refined = r.observed.patches.refined;
  run.iterations = static_cast<int>(r.reflectance.iterations.size());
  run.rays_per_patch = r.form_factors.rays_per_patch;
  return run;
}

/// The paper's method as closely as the options allow (section 3.2, 3.3).
RadiometryOptions paperOptions() {
  RadiometryOptions o;
  o.patches.max_refine_levels = 0;        // "subdivide ... based on an area threshold" only
  o.explicit_source_ratio = 1e30;         // every form factor from hemisphere rays
  o.reflectance.huber_k = 1e30;           // no robust down-weighting: a plain (area) average
  o.reflectance.min_vote_fraction = 0.0;  // every seen patch votes ...
  o.reflectance.min_vote_view_cos = 0.0;  // ... however grazing
  o.reflectance.max_iterations = 2;       // Table 1: two iterations
  o.reflectance.tolerance = 0.0;
  return o;
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  if (!(in >> a >> b >> c)) return "unknown";
  return a + " / " + b + " / " + c;
}

std::string yesNo(bool v) { return v ? "yes" : "no"; }

std::string errCell(const Errors& e) {
  return format(e.worst_seen, 4) + " (" + e.worst_seen_name + ") / " + format(e.worst_hidden, 4) +
         " (" + e.worst_hidden_name + ") / " + format(e.mean, 4);
}

/// Relative RMS difference of two volumes' irradiance (every channel) over the grid points valid
/// in both and the six axis normals.
double volumeRelativeRms(const IrradianceVolume& v, const IrradianceVolume& ref,
                         bool unimportant_only = false) {
  const std::vector<IrradianceSH>& a_set = unimportant_only ? v.unimportant : v.all;
  const std::vector<IrradianceSH>& b_set = unimportant_only ? ref.unimportant : ref.all;
  static const glm::dvec3 normals[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                        {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i < b_set.size() && i < a_set.size(); ++i) {
    if (v.invalid[i] || ref.invalid[i]) continue;
    for (const glm::dvec3& n : normals) {
      const glm::vec3 a = evaluateIrradianceSH(a_set[i], n), b = evaluateIrradianceSH(b_set[i], n);
      for (int k = 0; k < 3; ++k) {
        num += (double(a[k]) - b[k]) * (double(a[k]) - b[k]);
        den += double(b[k]) * b[k];
      }
    }
  }
  return den > 0.0 ? std::sqrt(num / den) : 0.0;
}

struct VolumeRun {
  double seconds = 0.0;
  IrradianceVolume volume;
};

// `area_lights`: the important lights' share of the all-light set by area sampling (the
// pipeline's way); false: sphere rays only, the baseline.
VolumeRun runVolume(const BlenderRoom& room, const Radiometry& r, int resolution, int rays,
                    uint64_t seed, int repeats, bool area_lights = true, int light_samples = 4) {
  std::vector<glm::dvec3> radiosity(r.reflectance.patches.size());
  for (size_t i = 0; i < radiosity.size(); ++i) radiosity[i] = r.reflectance.patches[i].radiosity;
  IrradianceVolumeOptions options;
  options.resolution_x = options.resolution_y = options.resolution_z = resolution;
  options.rays_per_point = rays;
  options.seed = seed;
  options.important_samples = light_samples;
  VolumeRun run;
  std::string failure;
  run.seconds = medianSeconds(
      [&] {
        Expected<IrradianceVolume> v = computeIrradianceVolume(
            r.observed.scene, radiosity, r.lights.patch_is_important, room.lo, room.hi, options, {},
            area_lights ? &r.observed.patches.patches : nullptr);
        if (!v) {
          failure = v.error().message;
          return;
        }
        run.volume = std::move(*v);
      },
      repeats, false);
  if (!failure.empty()) throw std::runtime_error("radiometry bench, volume: " + failure);
  return run;
}

}  // namespace

std::string benchRadiometry(const BenchContext& context) {
  const int repeats = context.quick ? 1 : 3;
  const std::string load_before = loadAverage();
  const BlenderRoom room =
      loadRoom(context.source_dir / "tests" / "fixtures" / "blender" / "radiometry_room");

  // One warm-up run (page faults, Embree's and TBB's first use), not counted.
  (void)runEstimate(room, RadiometryOptions{}, 1);

  // Every point of every sweep, memoised by its settings (the default appears in all three).
  std::map<std::tuple<double, int, int>, Run> runs;
  const auto point = [&](double area, int rays, int iterations) -> Run& {
    const auto key = std::make_tuple(area, rays, iterations);
    auto it = runs.find(key);
    if (it != runs.end()) return it->second;
    RadiometryOptions o;
    o.patches.max_area_m2 = area;
    o.form_factors.rays_per_patch = rays;
    o.reflectance.max_iterations = iterations;
    return runs.emplace(key, runEstimate(room, o, repeats)).first->second;
  };
  const RadiometryOptions defaults;
  const double d_area = defaults.patches.max_area_m2;
  const int d_rays = defaults.form_factors.rays_per_patch;
  const int d_iter = defaults.reflectance.max_iterations;

  const std::vector<double> areas = {0.2, 0.1, 0.05, 0.025};
  const std::vector<int> rays_sweep = {16, 64, 256, 1024};
  const std::vector<int> iteration_sweep = {1, 2, 3, 5, 20};

  Table sweep({"sweep", "max patch area (m^2)", "rays per patch", "max iterations",
               "patches (refined)", "iterations run", "time (s)",
               "worst seen / worst hidden / mean error", "meets 0.02 / 0.05",
               "time ratio to the paper's method"});
  Series s_area{"patch size, 256 rays", {}, {}}, s_rays{"rays, 0.05 sq m", {}, {}};

  Series m_area = s_area, m_rays = s_rays;  // the same runs, mean error
  Run paper = runEstimate(room, paperOptions(), repeats);
  const auto addRow = [&](const std::string& name, Run& r, double area, int iterations) {
    sweep.addRow({name, format(area, 3), std::to_string(r.rays_per_patch),
                  std::to_string(iterations),
                  std::to_string(r.patches) + " (" + std::to_string(r.refined) + ")",
                  std::to_string(r.iterations), format(r.seconds, 2), errCell(r.errors),
                  yesNo(r.errors.meetsTarget()), format(r.seconds / paper.seconds, 2)});
  };
  for (double a : areas) {
    Run& r = point(a, d_rays, d_iter);
    addRow("patch size", r, a, d_iter);
    s_area.seconds.push_back(r.seconds);
    s_area.errors.push_back(std::max(r.errors.worst_seen, 1e-4));
    m_area.seconds.push_back(r.seconds);
    m_area.errors.push_back(std::max(r.errors.mean, 1e-4));
  }
  for (int n : rays_sweep) {
    Run& r = point(d_area, n, d_iter);
    addRow("rays per patch", r, d_area, d_iter);
    s_rays.seconds.push_back(r.seconds);
    s_rays.errors.push_back(std::max(r.errors.worst_seen, 1e-4));
    m_rays.seconds.push_back(r.seconds);
    m_rays.errors.push_back(std::max(r.errors.mean, 1e-4));
  }
  for (int n : iteration_sweep) {
    Run& r = point(d_area, d_rays, n);
    addRow("hole-filling iterations", r, d_area, n);
  }
  addRow("the paper's method", paper, d_area, 2);
  Series s_paper{"the paper's method", {paper.seconds}, {std::max(paper.errors.worst_seen, 1e-4)}};
  Series m_paper{"the paper's method", {paper.seconds}, {std::max(paper.errors.mean, 1e-4)}};

  Run& relume = point(d_area, d_rays, d_iter);
  const Radiometry& rd = *relume.result;

  // Relume against the paper's method, material by material.
  Table versus({"", "time (s)", "worst seen error", "worst hidden error", "mean error", "patches",
                "iterations"});
  versus.addRow({"Relume defaults", format(relume.seconds, 2), format(relume.errors.worst_seen, 4),
                 format(relume.errors.worst_hidden, 4), format(relume.errors.mean, 4),
                 std::to_string(relume.patches), std::to_string(relume.iterations)});
  versus.addRow({"the paper's method (same probe, same mesh)", format(paper.seconds, 2),
                 format(paper.errors.worst_seen, 4), format(paper.errors.worst_hidden, 4),
                 format(paper.errors.mean, 4), std::to_string(paper.patches),
                 std::to_string(paper.iterations)});
  const auto ratio = [](double a, double b) { return b > 0.0 ? format(a / b, 2) : "-"; };
  versus.addRow({"ratio Relume / paper", ratio(relume.seconds, paper.seconds),
                 ratio(relume.errors.worst_seen, paper.errors.worst_seen),
                 ratio(relume.errors.worst_hidden, paper.errors.worst_hidden),
                 ratio(relume.errors.mean, paper.errors.mean), "-", "-"});

  // The paper's Table 1 beside ours. The paper's "real" is one grey value per material.
  struct PaperRow {
    const char* paper_name;
    const char* our_name;
    double first[3], second[3], real;
  };
  const PaperRow paper_table[] = {
      {"Wall", "wall", {0.98, 0.95, 0.94}, {0.91, 0.88, 0.86}, 0.79},
      {"Door", "door", {0.52, 0.49, 0.45}, {0.51, 0.49, 0.44}, 0.49},
      {"Cupboard", "cupboard", {0.53, 0.32, 0.19}, {0.53, 0.32, 0.19}, 0.37},
      {"Floor", "floor", {0.46, 0.31, 0.17}, {0.46, 0.31, 0.16}, 0.38},
      {"Table", "table", {0.57, 0.43, 0.28}, {0.53, 0.39, 0.25}, 0.38},
      {"Box", "box", {0.64, 0.48, 0.29}, {0.64, 0.48, 0.29}, 0.29},
  };
  const auto rgb = [](const double* v) {
    return format(v[0], 2) + " " + format(v[1], 2) + " " + format(v[2], 2);
  };
  const auto rgb3 = [](const glm::dvec3& v) {
    return format(v.r, 3) + " " + format(v.g, 3) + " " + format(v.b, 3);
  };
  Table table1({"material", "paper: 1st iteration", "paper: 2nd iteration", "paper: real",
                "paper: max error", "Relume: 1st iteration", "Relume: last iteration",
                "truth (Cycles albedo)", "Relume: max error", "paper's method here: 2nd iteration",
                "its max error"});
  double paper_worst = 0.0, paper_worst_mean = 0.0, ours_worst = 0.0, base_worst = 0.0;
  std::string paper_worst_name, paper_worst_mean_name;
  const json& materials = room.truth["materials"];
  for (const PaperRow& row : paper_table) {
    double perr = 0.0, mean = 0.0;
    for (int k = 0; k < 3; ++k) {
      perr = std::max(perr, std::abs(row.second[k] - row.real));
      mean += row.second[k] / 3.0;
    }
    if (perr > paper_worst) paper_worst = perr, paper_worst_name = row.paper_name;
    if (std::abs(mean - row.real) > paper_worst_mean)
      paper_worst_mean = std::abs(mean - row.real), paper_worst_mean_name = row.paper_name;
    const int g = groupIndex(room.mesh, row.our_name);
    glm::dvec3 albedo(0.0);
    for (const json& m : materials)
      if (m["name"] == row.our_name) albedo = vec3(m["albedo"]);
    const glm::dvec3 first = rd.reflectance.iterations.front().reflectance[g];
    const glm::dvec3 last = rd.reflectance.materials[g].reflectance;
    const glm::dvec3 base = paper.result->reflectance.materials[g].reflectance;
    double oerr = 0.0, berr = 0.0;
    for (int k = 0; k < 3; ++k) {
      oerr = std::max(oerr, std::abs(last[k] - albedo[k]));
      berr = std::max(berr, std::abs(base[k] - albedo[k]));
    }
    ours_worst = std::max(ours_worst, oerr);
    base_worst = std::max(base_worst, berr);
    table1.addRow({std::string(row.paper_name) + " / " + row.our_name, rgb(row.first),
                   rgb(row.second), format(row.real, 2), format(perr, 2), rgb3(first), rgb3(last),
                   rgb3(albedo), format(oerr, 3), rgb3(base), format(berr, 3)});
  }

  // The irradiance volume, from the default estimate's radiosities and important lights.
  const int volume_repeats = context.quick ? 1 : 3;
  const int reference_rays = context.quick ? 8192 : 16384;
  struct VolumeRow {
    int resolution, rays;
    bool area_lights;
    double seconds;
    double error, error_unimportant;  // < 0: not measured
  };
  std::vector<VolumeRow> volume_rows;
  std::map<int, VolumeRun> references;
  const auto reference = [&](int resolution) -> const IrradianceVolume& {
    auto it = references.find(resolution);
    if (it == references.end())
      it = references
               .emplace(resolution, runVolume(room, rd, resolution, reference_rays, 7, 1, true, 64))
               .first;
    return it->second.volume;
  };
  struct VolumePoint {
    int resolution, rays;
    bool area_lights;
  };
  std::vector<VolumePoint> volume_points = {
      {8, 1024, true}, {16, 256, true}, {16, 1024, true}, {16, 1024, false}};
  if (!context.quick)
    volume_points.insert(volume_points.end(), {{16, 4096, true}, {32, 1024, true}});
  for (const auto& [res, rays, area] : volume_points) {
    const VolumeRun v = runVolume(room, rd, res, rays, 1, res >= 32 ? 1 : volume_repeats, area);
    const double err = res <= 16 ? volumeRelativeRms(v.volume, reference(res)) : -1.0;
    const double err_u =
        res <= 16 ? volumeRelativeRms(v.volume, reference(res), /*unimportant_only=*/true) : -1.0;
    volume_rows.push_back({res, rays, area, v.seconds, err, err_u});
  }
  double volume16 = 0.0, volume16_err = 0.0, volume16_err_u = 0.0;
  Table vtable({"grid", "rays per point", "important lights", "time (s)",
                "relative RMS error, all light (vs " + std::to_string(reference_rays) + " rays)",
                "the same, all but the important lights", "reference time (s)", "under 5 s"});
  for (const VolumeRow& v : volume_rows) {
    if (v.resolution == 16 && v.rays == 1024 && v.area_lights)
      volume16 = v.seconds, volume16_err = v.error, volume16_err_u = v.error_unimportant;
    const auto ref = references.find(v.resolution);
    vtable.addRow({std::to_string(v.resolution) + "^3", std::to_string(v.rays),
                   v.area_lights ? "by area (4 samples a patch)" : "sphere rays only (baseline)",
                   format(v.seconds, 2), v.error >= 0.0 ? format(v.error, 4) : "-",
                   v.error_unimportant >= 0.0 ? format(v.error_unimportant, 4) : "-",
                   ref != references.end() ? format(ref->second.seconds, 2) : "-",
                   yesNo(v.seconds < kTargetSeconds)});
  }

  writeTimeErrorPlot(context.source_dir / "docs/images/bench_radiometry.png",
                     "Blender room: reflectance error against estimate time",
                     "worst per-channel error, mostly seen materials", {s_area, s_rays, s_paper});
  writeTimeErrorPlot(context.source_dir / "docs/images/bench_radiometry_mean.png",
                     "Blender room: mean reflectance error against estimate time",
                     "mean per-channel error, non-emitters", {m_area, m_rays, m_paper});

  const json& render = room.truth["render"];
  const double cycles_seconds = render["seconds"]["probe"].get<double>();
  const int cycles_samples = render["samples"]["probe"].get<int>();
  const json& threads = render["threads"];
  const int cycles_threads = threads.is_object() ? threads["probe"].get<int>() : threads.get<int>();

  std::ostringstream md;
  md << "### Radiometry: reflectance error against patch size, rays and iterations\n\n"
     << "The Blender test room (`tests/fixtures/blender/radiometry_room`: a closed "
     << "room of " << room.truth["mesh"]["faces"].get<int>() << " faces, " << materials.size()
     << " materials, two lamps and a window, the probe a " << room.map.radiance.width << "x"
     << room.map.radiance.height << " equirect Cycles render at "
     << format(room.pose.centre_in_world.z, 2) << " m), estimated with the exact mesh imported "
     << "(`estimateRadiometry`, no volume). Errors are absolute, per channel, against the "
     << "albedos Cycles rendered: the worst over the materials the probe mostly sees (at least "
     << "half their area), the worst over the mostly hidden ones (here the crate, 15% seen), "
     << "and the mean over every non-emitter channel. Targets (issue 4): 0.02 seen, 0.05 hidden, "
     << "in under " << kTargetSeconds << " s. Times: median of " << repeats
     << " wall-clock runs on " << std::thread::hardware_concurrency() << " cores (load average "
     << load_before
     << " at the start: other jobs share this machine). Each sweep varies one setting from the "
     << "defaults (" << format(d_area, 2) << " m^2, " << d_rays << " rays, up to " << d_iter
     << " iterations, tolerance " << defaults.reflectance.tolerance << ").\n\n"
     << "The peer, in the same run: the paper's method (section 3.2) on the same probe and mesh: "
     << "patches by the area threshold only (no refinement at shadow edges and lamps), every form "
     << "factor from hemisphere rays (no area sampling of the small bright lamps), a plain "
     << "area-weighted average of every seen patch's B/E however grazing or partly hidden, two "
     << "iterations of hole filling.\n\n"
     << sweep.markdown() << "\n"
     << versus.markdown() << "\n"
     << "Cycles took " << format(cycles_seconds, 1) << " s (" << cycles_samples
     << " samples per pixel, " << cycles_threads
     << " threads) to render the probe this estimate inverts: a figure from the fixture's "
     << "generation run (`truth.json`, render.seconds), not from this run; it is "
     << format(cycles_seconds / relume.seconds, 0) << " times Relume's estimate time here.\n\n"
     << "![worst reflectance error against estimate time](images/bench_radiometry.png)\n"
     << "![mean reflectance error against estimate time](images/bench_radiometry_mean.png)\n\n"
     << "#### The paper's Table 1 beside ours\n\n"
     << "The paper's room is not ours: its rows are matched to our materials of the same name. "
     << "Its \"real\" column is one grey value per material (measured radiance over irradiance); "
     << "its error is the largest gap of a channel of the second iteration from it: "
     << format(paper_worst, 2) << " (" << paper_worst_name << "), or "
     << format(paper_worst_mean, 2) << " (" << paper_worst_mean_name
     << ") for the channels' mean against the grey value (the issue quotes 0.16). Ours is "
     << "against the rendered albedo per channel: " << format(ours_worst, 3)
     << " at worst over these six, and the paper's method on our room gives "
     << format(base_worst, 3) << ".\n\n"
     << table1.markdown() << "\n"
     << "#### Irradiance volume\n\n"
     << "`computeIrradianceVolume` over the room's bounds from the default estimate's "
     << "radiosities (both sets: all light, and all but the important lights; SH order 2). No "
     << "analytic truth here: the error is the relative RMS difference of the irradiance (every "
     << "channel, six axis normals, every grid point outside the furniture) from a reference "
     << "volume of the same grid with " << reference_rays
     << " rays per point and another seed, for both sets: the second, without the "
     << rd.lights.lights.size() << " important lights ("
     << std::count(rd.lights.patch_is_important.begin(), rd.lights.patch_is_important.end(), 1)
     << " patches, " << format(100.0 * rd.lights.carried_share, 0)
     << "% of the direct irradiance), is what the accurate mode reads, adding those lights "
     << "exactly with shadows (the reference's own noise "
        "adds about "
     << format(100.0 * (std::sqrt(1.0 + 1024.0 / reference_rays) - 1.0), 0)
     << "% to the 1024-ray figure). The important lights' share of the first set is integrated "
     << "over their area with shadow rays, as the pipeline does; the baseline row leaves it to the "
     << "sphere rays, which catch only a few rays of a small lamp. The reference samples the "
        "lights "
     << "with 64 points a patch. The 32^3 grid has the same rays per point as 16^3, so the "
     << "same per-point error; its reference would cost minutes and is not run.\n\n"
     << vtable.markdown() << "\n"
     << "#### Targets\n\n"
     << "- Estimate of the Blender room to 0.02 seen / 0.05 hidden in under 5 s: "
     << (relume.errors.meetsTarget() && relume.seconds < kTargetSeconds ? "**met**" : "**not met**")
     << " (" << format(relume.seconds, 2) << " s, errors " << format(relume.errors.worst_seen, 4)
     << " / " << format(relume.errors.worst_hidden, 4)
     << "); the paper's method: " << format(paper.seconds, 2) << " s, "
     << format(paper.errors.worst_seen, 4) << " / " << format(paper.errors.worst_hidden, 4) << ".\n"
     << "- Irradiance volume of 16^3 points (1024 rays per point) in under 5 s more: "
     << (volume16 > 0.0 && volume16 < kTargetSeconds ? "**met**" : "**not met**") << " ("
     << format(volume16, 2) << " s, relative RMS error " << format(volume16_err, 4)
     << " with all light, " << format(volume16_err_u, 4)
     << " without the important lights); the estimate and the volume together: "
     << format(relume.seconds + volume16, 2) << " s.\n";
  return md.str();
}

}  // namespace relume::bench
