#include "ui/estimate/estimate_overlay.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "ui/overlay_projection.h"

namespace relume {

const char* estimateOverlayModeName(EstimateOverlayMode mode) {
  switch (mode) {
    case EstimateOverlayMode::kOff:
      return "off";
    case EstimateOverlayMode::kReflectance:
      return "reflectance";
    case EstimateOverlayMode::kRadiance:
      return "radiance";
    case EstimateOverlayMode::kVisibility:
      return "visibility";
    case EstimateOverlayMode::kHidden:
      return "hidden patches";
  }
  return "?";
}

namespace {

int toByte(double v) {
  if (!std::isfinite(v)) return 0;
  return static_cast<int>(std::clamp(v, 0.0, 1.0) * 255.0 + 0.5);
}

int clampAlpha(int alpha) { return std::clamp(alpha, 0, 255); }

double finiteOrZero(double v) { return std::isfinite(v) ? v : 0.0; }

// view_from_world for points: view = M * (p - centre).
struct ViewTransform {
  glm::dmat3 view_from_world;
  glm::dvec3 centre;
  double focal;
  int width, height;

  ViewTransform(const ViewCamera& camera, int w, int h, const ProbePose& pose)
      : view_from_world(glm::transpose(glm::dmat3(camera.probeFromView())) *
                        glm::transpose(pose.world_from_probe)),
        centre(pose.centre_in_world),
        focal(camera.focalPixels(h)),
        width(w),
        height(h) {}

  glm::dvec3 view(const glm::dvec3& p) const { return view_from_world * (p - centre); }
  glm::vec2 pixel(const glm::dvec3& v) const {
    // View frame looks along -Z (reconstruct/probe/view_camera.h): depth is -z, > 0 after clipping.
    const double depth = -v.z;
    return glm::vec2(static_cast<float>(0.5 * width + focal * v.x / depth),
                     static_cast<float>(0.5 * height - focal * v.y / depth));
  }
};

// Sutherland-Hodgman against the plane depth = near; then projection. Off-screen polygons (all
// corners beyond one side of the window) are dropped (count 0).
OverlayPolygon clipAndProject(const ViewTransform& t, const Patch& patch, double near) {
  OverlayPolygon out;
  const int n = std::clamp(patch.corner_count, 3, 4);
  std::array<glm::dvec3, 4> v{};
  for (int i = 0; i < n; ++i) v[i] = t.view(patch.corners[i]);
  std::array<glm::dvec3, kMaxOverlayPolygonPoints> clipped{};
  int count = 0;
  for (int i = 0; i < n; ++i) {
    const glm::dvec3& a = v[i];
    const glm::dvec3& b = v[(i + 1) % n];
    const double da = -a.z - near, db = -b.z - near;
    if (da >= 0.0 && count < kMaxOverlayPolygonPoints) clipped[count++] = a;
    if ((da >= 0.0) != (db >= 0.0) && count < kMaxOverlayPolygonPoints) {
      const double s = da / (da - db);
      clipped[count++] = a + (b - a) * s;
    }
  }
  if (count < 3) return out;
  bool left = true, right = true, above = true, below = true;
  for (int i = 0; i < count; ++i) {
    const glm::vec2 p = t.pixel(clipped[i]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return OverlayPolygon{};
    out.points[i] = p;
    left = left && p.x < 0.0f;
    right = right && p.x > static_cast<float>(t.width);
    above = above && p.y < 0.0f;
    below = below && p.y > static_cast<float>(t.height);
  }
  if (left || right || above || below) return out;
  out.count = count;
  return out;
}

// A patch's edges that no other patch of the same light shares: the light's outline. Corners
// are matched on a 0.1 mm grid (neighbouring patches share their corners exactly; a split patch
// beside an unsplit one leaves a T-junction, whose inner edges are then drawn too).
std::vector<std::pair<glm::dvec3, glm::dvec3>> outlineEdges(const PatchSet& patches,
                                                            const std::vector<int>& members) {
  using Key = std::tuple<long long, long long, long long>;
  auto key = [](const glm::dvec3& p) {
    return Key{std::llround(p.x * 1e4), std::llround(p.y * 1e4), std::llround(p.z * 1e4)};
  };
  std::map<std::pair<Key, Key>, int> uses;
  std::vector<std::pair<glm::dvec3, glm::dvec3>> edges;
  std::vector<std::pair<Key, Key>> keys;
  for (int index : members) {
    if (index < 0 || index >= patches.size()) continue;
    const Patch& p = patches.patches[index];
    const int n = std::clamp(p.corner_count, 3, 4);
    for (int i = 0; i < n; ++i) {
      const glm::dvec3& a = p.corners[i];
      const glm::dvec3& b = p.corners[(i + 1) % n];
      Key ka = key(a), kb = key(b);
      if (kb < ka) std::swap(ka, kb);
      ++uses[{ka, kb}];
      edges.push_back({a, b});
      keys.push_back({ka, kb});
    }
  }
  std::vector<std::pair<glm::dvec3, glm::dvec3>> outline;
  for (size_t i = 0; i < edges.size(); ++i) {
    if (uses[keys[i]] == 1) outline.push_back(edges[i]);
  }
  return outline;
}

uint32_t withAlpha(uint32_t colour, int alpha) {
  return (colour & 0x00ffffffu) | (static_cast<uint32_t>(clampAlpha(alpha)) << 24);
}

}  // namespace

uint32_t reflectanceColour(const glm::dvec3& reflectance, int alpha) {
  // An albedo on screen is its sRGB encoding (a reflectance of 0.18 is middle grey).
  ToneMap tone;
  auto channel = [&](double v) {
    v = finiteOrZero(v);
    return toByte(toneMapChannel(static_cast<float>(std::clamp(v, 0.0, 1.0)), tone));
  };
  return rgba(channel(reflectance.r), channel(reflectance.g), channel(reflectance.b),
              clampAlpha(alpha));
}

uint32_t radianceColour(const glm::dvec3& radiance, const ToneMap& tone, int alpha) {
  auto channel = [&](double v) {
    v = std::max(0.0, finiteOrZero(v));
    return toByte(toneMapChannel(static_cast<float>(std::min(v, 1e30)), tone));
  };
  return rgba(channel(radiance.r), channel(radiance.g), channel(radiance.b), clampAlpha(alpha));
}

uint32_t visibilityColour(double visible_fraction, int alpha) {
  // Five stops of viridis (perceptually even, readable by the colour-blind): 0 dark blue-purple,
  // 1 yellow.
  static constexpr double kStops[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  const double f = std::clamp(finiteOrZero(visible_fraction), 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(f));
  const double s = f - i;
  int c[3];
  for (int k = 0; k < 3; ++k) {
    c[k] = static_cast<int>(std::lround(kStops[i][k] + s * (kStops[i + 1][k] - kStops[i][k])));
  }
  return rgba(c[0], c[1], c[2], clampAlpha(alpha));
}

OverlayPolygon projectPatchPolygon(const ViewCamera& camera, int width, int height,
                                   const ProbePose& pose, const Patch& patch, double near) {
  if (width <= 0 || height <= 0) return {};
  return clipAndProject(ViewTransform(camera, width, height, pose), patch, near);
}

EstimateOverlay buildEstimateOverlay(const EstimateOverlayInput& in) {
  EstimateOverlay out;
  if (in.width <= 0 || in.height <= 0 || !in.patches || !in.observation || !in.reflectance) {
    return out;
  }
  const PatchSet& patches = *in.patches;
  const size_t n = patches.patches.size();
  if (in.observation->patches.size() != n || in.reflectance->patches.size() != n) return out;
  const ViewTransform t(in.camera, in.width, in.height, in.pose);
  const EstimateOverlayOptions& o = in.options;
  const int alpha = static_cast<int>(std::lround(std::clamp(o.opacity, 0.0f, 1.0f) * 255.0f));

  // Step 1: which patches the mode fills, with their colour; far ones first.
  if (o.mode != EstimateOverlayMode::kOff && alpha > 0) {
    struct Candidate {
      double distance;
      int index;
      uint32_t colour;
    };
    std::vector<Candidate> candidates;
    candidates.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      const Patch& p = patches.patches[i];
      const glm::dvec3 to_probe = in.pose.centre_in_world - p.centre;
      if (glm::dot(p.normal, to_probe) <= 0.0) continue;  // faces away from the view
      const PatchObservation& seen = in.observation->patches[i];
      const PatchRadiometry& r = in.reflectance->patches[i];
      uint32_t colour = 0;
      switch (o.mode) {
        case EstimateOverlayMode::kReflectance: {
          if (seen.visible_fraction <= 0.0) continue;
          if (r.role == PatchRole::kEmitter) {
            colour = withAlpha(kEmitterPatchColour, alpha);
            break;
          }
          glm::dvec3 rho = r.reflectance;
          const int m = p.material;
          if (o.per_material && m >= 0 && m < static_cast<int>(in.reflectance->materials.size())) {
            rho = in.reflectance->materials[m].reflectance;
          }
          colour = reflectanceColour(rho, alpha);
          break;
        }
        case EstimateOverlayMode::kRadiance:
          if (seen.visible_fraction <= 0.0) continue;
          // B = pi L (DESIGN.md section 4): the radiance estimate, photographed or filled.
          colour = radianceColour(r.radiosity / std::numbers::pi, in.tone, alpha);
          break;
        case EstimateOverlayMode::kVisibility:
          colour = visibilityColour(seen.visible_fraction, alpha);
          break;
        case EstimateOverlayMode::kHidden:
          if (r.role == PatchRole::kHidden) {
            colour = withAlpha(kHiddenPatchColour, alpha);
          } else if (r.role == PatchRole::kEmitter) {
            colour = withAlpha(kEmitterPatchColour, alpha);
          } else {
            continue;
          }
          break;
        case EstimateOverlayMode::kOff:
          continue;
      }
      candidates.push_back({glm::length(to_probe), static_cast<int>(i), colour});
    }
    out.patches_considered = static_cast<int>(candidates.size());
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
      return a.distance > b.distance || (a.distance == b.distance && a.index < b.index);
    });
    out.fills.reserve(candidates.size());
    for (const Candidate& c : candidates) {
      OverlayPolygon poly = clipAndProject(t, patches.patches[c.index], 0.02);
      if (poly.count == 0) continue;
      poly.colour = c.colour;
      out.fills.push_back(poly);
    }
  }

  // Step 2: the important lights, outlined (the highlighted one also filled), with their rank.
  if (o.show_lights && in.lights) {
    const std::vector<ImportantLight>& lights = in.lights->lights;
    for (size_t k = 0; k < lights.size(); ++k) {
      const ImportantLight& light = lights[k];
      const bool highlighted = static_cast<int>(k) == o.highlighted_light;
      if (highlighted) {
        for (int index : light.patches) {
          if (index < 0 || index >= static_cast<int>(n)) continue;
          OverlayPolygon poly = clipAndProject(t, patches.patches[index], 0.02);
          if (poly.count == 0) continue;
          poly.colour = rgba(255, 200, 40, 150);
          out.fills.push_back(poly);
        }
      }
      for (const auto& [a, b] : outlineEdges(patches, light.patches)) {
        const glm::dvec3 pa =
            probeFromWorldPoint(in.pose.world_from_probe, in.pose.centre_in_world, a);
        const glm::dvec3 pb =
            probeFromWorldPoint(in.pose.world_from_probe, in.pose.centre_in_world, b);
        const std::optional<ScreenSegment> s =
            projectEdge(in.camera, in.width, in.height, pa, pb, 0.02);
        if (!s) continue;
        if (highlighted) {
          out.outlines.push_back(
              {OverlayShape::Kind::kSegment, s->a, s->b, 0.0f, 5.0f, rgba(0, 0, 0, 200)});
        }
        out.outlines.push_back({OverlayShape::Kind::kSegment, s->a, s->b, 0.0f,
                                highlighted ? 3.0f : 2.5f,
                                highlighted ? kLightHighlightColour : kLightOutlineColour});
      }
      const glm::dvec3 c = t.view(light.centroid);
      if (-c.z > 0.02) {
        const glm::vec2 at = t.pixel(c);
        if (std::isfinite(at.x) && std::isfinite(at.y) && at.x > -50.0f &&
            at.x < in.width + 50.0f && at.y > -50.0f && at.y < in.height + 50.0f) {
          out.labels.push_back({at, std::to_string(k + 1),
                                highlighted ? kLightHighlightColour : kLightOutlineColour,
                                highlighted});
        }
      }
    }
  }
  return out;
}

int DrawEstimateOverlay(ImDrawList* list, const EstimateOverlay& overlay) {
  if (!list) return 0;
  // Adjacent patches share edges exactly: without anti-aliased fill their seams do not show as
  // doubly blended lines.
  const ImDrawListFlags flags = list->Flags;
  list->Flags &= ~ImDrawListFlags_AntiAliasedFill;
  for (const OverlayPolygon& poly : overlay.fills) {
    ImVec2 points[kMaxOverlayPolygonPoints];
    for (int i = 0; i < poly.count; ++i) points[i] = ImVec2(poly.points[i].x, poly.points[i].y);
    list->AddConvexPolyFilled(points, poly.count, poly.colour);
  }
  list->Flags = flags;
  for (const OverlayShape& s : overlay.outlines) {
    list->AddLine(ImVec2(s.a.x, s.a.y), ImVec2(s.b.x, s.b.y), s.colour, s.thickness);
  }
  for (const OverlayLabel& label : overlay.labels) {
    const ImVec2 size = ImGui::CalcTextSize(label.text.c_str());
    const float r = 0.5f * std::max(size.x, size.y) + 4.0f;
    const ImVec2 c(label.at.x, label.at.y);
    list->AddCircleFilled(c, r, label.highlighted ? rgba(255, 255, 255) : rgba(0, 0, 0, 200), 20);
    list->AddCircle(c, r, label.colour, 20, 2.0f);
    list->AddText(ImVec2(c.x - 0.5f * size.x, c.y - 0.5f * size.y),
                  label.highlighted ? rgba(0, 0, 0) : label.colour, label.text.c_str());
  }
  return static_cast<int>(overlay.fills.size());
}

}  // namespace relume
