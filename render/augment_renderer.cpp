#include "render/augment_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <epoxy/gl.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include "render/gl_context.h"
#include "render/gl_util.h"

namespace relume {
namespace {

constexpr float kPiF = 3.14159265358979f;
// A light frustum's corners (AugmentRenderer::LightFrustum): its near and far octagons.
constexpr size_t kFrustumCorners = 16;
using FrustumCorners = std::array<glm::vec3, kFrustumCorners>;
// The shadow layer's stencil bits: a light's pass marks its pixels with kLightStencil; the
// coarse pass marks the objects' pixels with kObjectStencil, which the lights' passes skip.
constexpr GLuint kLightStencil = 0x01, kObjectStencil = 0x80;

// What the object and shadow shaders share: the lights, their real (room) and virtual (object)
// visibility, and the irradiance volume. Binding points and uniform locations 20.. are fixed.
constexpr const char* kCommonGlsl = R"glsl(
struct Light { vec4 centre_area; vec4 normal; vec4 radiance; };
layout(std430, binding = 0) readonly buffer Lights { Light lights[]; };
// Per shadowed light: the objects' map. params: x near, y tan(half fov), z disk radius, w far;
// eye: xyz the map's eye, w its reach (the objects' outer penumbra lies up to w times the map's
// half width from its axis; the map's texels beyond it read as empty).
struct ShadowMap { mat4 clip_from_world; vec4 params; vec4 eye; };
layout(std430, binding = 1) readonly buffer ShadowMaps { ShadowMap shadow_maps[]; };
layout(binding = 1) uniform samplerCubeArray real_shadows;
layout(binding = 2) uniform sampler2DArray object_shadows;  // depth: 0 at near, 1 at far
layout(binding = 3) uniform sampler3D volume;
layout(location = 20) uniform int light_count;   // lights evaluated
layout(location = 21) uniform int shadow_count;  // the first lights, with the objects' maps
layout(location = 22) uniform ivec3 volume_size;
layout(location = 23) uniform vec3 volume_origin;
layout(location = 24) uniform vec3 volume_spacing;
// The objects as occluders of the room's indirect light: their spheres (render_scene.h
// ObjectGpuMesh::occluders; xyz centre, w radius), each object's consecutive. Uniform blocks,
// not storage buffers: llvmpipe reads a storage buffer's element per pixel even where every
// pixel reads the same one, a uniform block's once (the shadow layer's indirect loss took 2.7
// times as long from storage buffers at 1280x720).
layout(std140, binding = 2) uniform Occluders { vec4 occluders[256]; };  // kMaxOccluderSpheres
// Per occluding object (its layer in object_views): its middle, where object_views sees the room
// from; its bounding sphere; the one sphere that stands for all of its spheres from afar (their
// r^2-weighted centre, the radius of their summed r^2); its spheres' first index and count.
struct OccludingObject { vec4 eye; vec4 bound; vec4 far_sphere; ivec4 spheres; };
layout(std140, binding = 3) uniform OccludingObjects {
  OccludingObject occluding[16];  // kMaxOccludingObjects
};
// Seen from each object's middle, by direction: r the room's distance, gba the indirect radiance
// the object hides from the room that way (kHiddenFragment).
layout(binding = 7) uniform samplerCubeArray object_views;
layout(location = 25) uniform int occluding_count;
layout(location = 26) uniform int hard_shadows;  // each light a point at its centre
// Which shadowed lights can shadow each 16x16 tile of the view (AugmentRenderer::lightTiles): a
// bit per light, tile_grid.y words a tile, tile_grid.x tiles a row.
layout(std430, binding = 4) readonly buffer LightTiles { uint light_tiles[]; };
layout(location = 27) uniform vec2 tile_from_pixel;  // of the pass's pixels (gl_FragCoord)
layout(location = 28) uniform ivec2 tile_grid;

const float kPi = 3.14159265358979;
const float kLightLift = 0.01;  // render_scene.cpp

// 16 points of a Poisson disk in the unit disk.
const vec2 kDisk[16] = vec2[](
  vec2(-0.94201624, -0.39906216), vec2(0.94558609, -0.76890725), vec2(-0.09418410, -0.92938870),
  vec2(0.34495938, 0.29387760), vec2(-0.91588581, 0.45771432), vec2(-0.81544232, -0.87912464),
  vec2(-0.38277543, 0.27676845), vec2(0.97484398, 0.75648379), vec2(0.44323325, -0.97511554),
  vec2(0.53742981, -0.47373420), vec2(-0.26496911, -0.41893023), vec2(0.79197514, 0.19090188),
  vec2(-0.24188840, 0.99706507), vec2(-0.81409955, 0.91437590), vec2(0.19984126, 0.78641367),
  vec2(0.14383161, -0.14100790));

// A per-pixel rotation of the disk (interleaved gradient noise): banding becomes fine noise.
mat2 diskRotation() {
  float a = 6.2831853 * fract(52.9829189 * fract(dot(gl_FragCoord.xy, vec2(0.06711056, 0.00583715))));
  float c = cos(a), s = sin(a);
  return mat2(c, s, -s, c);
}

// render_scene.h diskLightIrradiance.
vec3 diskIrradiance(Light light, vec3 p, vec3 n) {
  vec3 to_light = light.centre_area.xyz - p;
  float d2 = dot(to_light, to_light);
  if (!(d2 > 0.0)) return vec3(0.0);
  float d = sqrt(d2);
  float area = light.centre_area.w;
  float cos_r = max(dot(n, to_light) / d, 0.0);
  float cos_l = max(-dot(light.normal.xyz, to_light) / d, 0.0);
  return light.radiance.rgb * (area * cos_r * cos_l / (d2 + area / kPi));
}
vec3 lightIrradiance(int i, vec3 p, vec3 n) { return diskIrradiance(lights[i], p, n); }

// How much of light i reaches p (normal n) past the real room: the distance cube map, 5 taps
// across a small cone (about the light's angular radius, at least 0.5 degrees). The bias grows
// with the receiver's slope to the light: off its centre, a tap meets the receiver's own plane
// nearer the light by about the tap's angle times the distance times tan(slope).
float roomVisibility(Light light, float layer, vec3 p, vec3 n) {
  vec3 eye = light.centre_area.xyz + kLightLift * light.normal.xyz;
  vec3 d = p - eye;
  float dist = length(d);
  if (!(dist > 0.0)) return 1.0;
  vec3 w = d / dist;
  vec3 a = normalize(abs(w.x) < 0.9 ? cross(w, vec3(1, 0, 0)) : cross(w, vec3(0, 1, 0)));
  vec3 b = cross(w, a);
  float radius = sqrt(light.centre_area.w / kPi);
  float spread = clamp(radius / dist, 0.009, 0.2);
  float texel = 2.0 / float(textureSize(real_shadows, 0).x);
  float c = clamp(-dot(n, w), 0.1, 1.0);
  float bias = 0.02 + 0.01 * dist + dist * (0.5 * spread + texel) * sqrt(1.0 - c * c) / c;
  float lit = 0.0;
  vec2 taps[5] = vec2[](vec2(0.0), vec2(1, 0), vec2(-1, 0), vec2(0, 1), vec2(0, -1));
  for (int k = 0; k < 5; ++k) {
    vec3 dir = w + spread * 0.5 * (taps[k].x * a + taps[k].y * b);
    float stored = texture(real_shadows, vec4(dir, layer)).r;
    lit += dist < stored + bias ? 1.0 : 0.0;
  }
  return lit / 5.0;
}
float realVisibility(int i, vec3 p, vec3 n) { return roomVisibility(lights[i], float(i), p, n); }

// The region the objects can shadow, as the lights' passes cover it (AugmentRenderer::
// LightFrustum): the map's square widened by its reach, cut to the octagon around its inscribed
// circle (the cone of the objects' outer penumbra).
bool inMapOctagon(ShadowMap map, vec2 ndc) {
  vec2 a = abs(ndc) / map.eye.w;
  return all(lessThanEqual(a, vec2(1.0))) && a.x + a.y <= 1.41421356;
}

// Where p lies in a light's object map: uv, the depth along the light's axis, and 1 when inside
// the map's reach (else 0).
vec4 mapCoordinate(ShadowMap map, vec3 p) {
  vec4 clip = map.clip_from_world * vec4(p, 1.0);
  vec2 ndc = clip.xy / max(clip.w, 1e-6);
  bool inside = clip.w > 1e-6 && inMapOctagon(map, ndc);
  return vec4(ndc * 0.5 + 0.5, clip.w, inside ? 1.0 : 0.0);
}

// A map's stored depth (its perspective's window depth: 0 at the near plane, 1 at the far) as
// the distance along the light's axis, and that distance as the stored depth.
float axisFromMapDepth(ShadowMap map, float d) {
  float n = map.params.x, f = map.params.w;
  return n * f / (f - d * (f - n));
}
float mapDepthFromAxis(ShadowMap map, float z) {
  float n = map.params.x, f = map.params.w;
  return f * (z - n) / (z * (f - n));
}

// The fraction of a light (normal light_normal, its map in layer `layer`) the virtual objects
// block at p: percentage-closer soft shadows in the light's object map. `bias` in metres along
// the light's view axis.
float mapOcclusion(ShadowMap map, vec3 light_normal, float layer, vec3 p, float bias) {
  vec4 clip = map.clip_from_world * vec4(p, 1.0);
  if (clip.w <= 1e-6) return 0.0;
  vec2 ndc = clip.xy / clip.w;
  if (!inMapOctagon(map, ndc)) return 0.0;
  vec2 uv = ndc * 0.5 + 0.5;
  float z_r = clip.w;  // depth along the light's axis
  float near = map.params.x;
  // A tap blocks where the map's depth is below the receiver's less the bias (in the map's
  // depth, compared directly): nothing blocks a receiver that near to the near plane, and the
  // cleared texels (1) never block one beyond the far plane.
  float lifted = z_r - bias;
  float limit = lifted > near ? min(mapDepthFromAxis(map, lifted), 1.0) : 0.0;
  float tan_half = map.params.y;
  // The light's disk as the receiver sees it: foreshortened by the angle between the light's
  // normal and the receiver (the circle of its projected area).
  vec3 from_light = p - map.eye.xyz;
  float cos_l = dot(light_normal, from_light) * inversesqrt(max(dot(from_light, from_light), 1e-12));
  float radius = map.params.z * sqrt(clamp(cos_l, 0.05, 1.0));
  // Hard: the light a point at its centre, one tap (the straightforward method's shadows).
  if (hard_shadows != 0) {
    return textureLod(object_shadows, vec3(uv, layer), 0.0).r < limit ? 1.0 : 0.0;
  }
  mat2 rot = diskRotation();
  // Blocker search: the receiver's cone to the light's disk, as wide as it is at the near plane.
  float search = clamp(radius * (z_r - near) / (z_r * near * 2.0 * tan_half), 0.0, 0.25);
  vec2 texel = 1.0 / vec2(textureSize(object_shadows, 0).xy);
  search = max(search, 2.0 * texel.x);
  // The farthest blocker sizes the penumbra: the mean of a curved blocker's depths (a sphere's
  // front cap) lies nearer the light than its silhouette and made penumbrae too wide (Cycles).
  // First 4 taps spread over the disk: where all are blocked the receiver is taken as in the
  // umbra, the others search on with 12 more. (A loop whose count differs per pixel ends where
  // every pixel of a block has ended it, so llvmpipe skips the taps there. Taking the receivers
  // no first tap finds blocked as lit, too, made the armchair's shadow error 6 % worse.)
  float blockers = 0.0, blocker_depth = 0.0;
  for (int k = 0; k < 4; ++k) {
    float z = textureLod(object_shadows, vec3(uv + search * (rot * kDisk[k]), layer), 0.0).r;
    if (z < limit) { blockers += 1.0; blocker_depth = max(blocker_depth, z); }
  }
  int searched = blockers == 4.0 ? 4 : 16;
  for (int k = 4; k < searched; ++k) {
    float z = textureLod(object_shadows, vec3(uv + search * (rot * kDisk[k]), layer), 0.0).r;
    if (z < limit) { blockers += 1.0; blocker_depth = max(blocker_depth, z); }
  }
  if (blockers == 0.0) return 0.0;
  // Every tap of the (wider) search blocked: the umbra, without the filter's taps.
  if (blockers == float(searched)) return 1.0;
  // The penumbra the disk gives at that blocker depth, in the map's uv at the blockers.
  blocker_depth = axisFromMapDepth(map, blocker_depth);
  float filter_radius = radius * (z_r - blocker_depth) /
                        (z_r * max(blocker_depth, 1e-4) * 2.0 * tan_half);
  filter_radius = clamp(filter_radius, 1.5 * texel.x, 0.25);
  float blocked = 0.0;
  int filter_taps = blockers > 0.0 && blockers < float(searched) ? 16 : 0;  // (as above)
  for (int k = 0; k < filter_taps; ++k) {
    float z = textureLod(object_shadows, vec3(uv + filter_radius * (rot * kDisk[k]), layer), 0.0).r;
    blocked += z < limit ? 1.0 : 0.0;
  }
  return blocked / 16.0;
}

// The same for light i of the scene's (0 for a light without a map; llvmpipe reads its map all
// the same: it skips neither side of an if, nor the first run of a loop's body).
float objectOcclusion(int i, vec3 p, float bias) {
  if (i >= shadow_count) return 0.0;
  return mapOcclusion(shadow_maps[i], lights[i].normal.xyz, float(i), p, bias);
}

// Where p falls in the volume texture's first slab (clamped to the grid's box, so trilinear
// filtering never mixes two slabs; render_scene.cpp: 18 slabs along z).
vec3 volumeCoordinate(vec3 p) {
  vec3 size = vec3(volume_size);
  vec3 g = clamp((p - volume_origin) / volume_spacing, vec3(0.0), size - 1.0);
  return (g + 0.5) / vec3(size.x, size.y, size.z * 18.0);
}

// The volume's irradiance for normal n at p: set 0 all light, set 1 all but the important
// lights (render_scene.cpp: 18 slabs along z).
float[9] shBasis(vec3 n) {
  return float[](0.282095, 0.488603 * n.y, 0.488603 * n.z, 0.488603 * n.x,
                 1.092548 * n.x * n.y, 1.092548 * n.y * n.z, 0.315392 * (3.0 * n.z * n.z - 1.0),
                 1.092548 * n.x * n.z, 0.546274 * (n.x * n.x - n.y * n.y));
}

// An irradiance from its 9 coefficients (not clamped).
vec3 irradianceSH(vec4 sh[9], vec3 n) {
  float y[9] = shBasis(n);
  vec3 e = vec3(0.0);
  for (int k = 0; k < 9; ++k) e += y[k] * sh[k].rgb;
  return e;
}

vec3 volumeIrradiance(vec3 p, vec3 n, int set) {
  vec3 t = volumeCoordinate(p);
  float slab = 1.0 / 18.0;
  float y[9] = shBasis(n);
  vec3 e = vec3(0.0);
  for (int k = 0; k < 9; ++k) {
    e += y[k] * textureLod(volume, vec3(t.xy, t.z + float(set * 9 + k) * slab), 0.0).rgb;
  }
  return max(e, vec3(0.0));
}
)glsl";

constexpr const char* kSceneVertex = R"glsl(#version 450 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 attribute2;  // room: reflectance; object: uv in xy
layout(location = 0) uniform mat4 clip_from_world;
layout(location = 1) uniform mat4 world_from_model;
out vec3 world;
out vec3 world_normal;
out vec3 extra;
void main() {
  vec4 w = world_from_model * vec4(position, 1.0);
  world = w.xyz;
  world_normal = mat3(world_from_model) * normal;  // uniform scale: no inverse transpose
  extra = attribute2;
  gl_Position = clip_from_world * w;
}
)glsl";

// The objects' surfaces, deferred: a software rasterizer shades every pixel of every 4x4 block a
// small triangle touches, so the objects' thousands of small triangles write only what shading
// needs here, and the shading runs once per pixel afterwards.
constexpr const char* kSurfaceFragment = R"glsl(#version 450 core
layout(location = 2) uniform vec3 diffuse;
layout(location = 3) uniform vec3 specular;
layout(location = 4) uniform float roughness;
layout(location = 5) uniform int textured;
layout(location = 7) uniform vec3 eye;
layout(location = 9) uniform float self_bias;
layout(binding = 4) uniform sampler2D albedo_map;
in vec3 world;
in vec3 world_normal;
in vec3 extra;
layout(location = 0) out vec4 surface_position;  // xyz world, w 1 where an object is
layout(location = 1) out vec4 surface_normal;    // xyz towards the eye, w roughness
layout(location = 2) out vec4 surface_albedo;    // rgb, w the self-shadow bias
layout(location = 3) out vec4 surface_specular;  // rgb
void main() {
  vec3 n = normalize(world_normal);
  if (dot(n, eye - world) < 0.0) n = -n;  // open meshes and the inside of an object: both sides
  vec3 albedo = diffuse;
  // A texture replaces the MTL's Kd (object_mesh.h), as the furniture's own program shows it.
  // (Optional work in an if, not a loop: llvmpipe runs an if's both sides for every block of
  // pixels, but a loop's body once more than the most any of its pixels needs, at least once;
  // a loop saves work only where most blocks need none of its several turns.)
  if (textured != 0) albedo = texture(albedo_map, vec2(extra.x, 1.0 - extra.y)).rgb;
  surface_position = vec4(world, 1.0);
  surface_normal = vec4(n, roughness);
  surface_albedo = vec4(albedo, self_bias);
  surface_specular = vec4(specular, 0.0);
}
)glsl";

// The objects' coverage of each pixel's samples (resolved: the overlay's alpha).
constexpr const char* kCoverageFragment = R"glsl(#version 450 core
layout(location = 0) out vec4 colour;
void main() { colour = vec4(1.0); }
)glsl";

// The objects' colour, once per pixel of their box: diffuse from the volume (fast) or the volume
// without the important lights plus every light with its visibility (accurate), glossy from the
// photograph; times the pixel's coverage. A pixel its objects cover only off centre (an edge)
// takes a covered neighbour's surface. A program for each mode (kFastShading, kAccurateShading):
// llvmpipe runs a loop's body at least once even where its count is 0 for every pixel, and the
// accurate mode's loop over the lights had cost the fast mode a tenth of its frame at 1280x720.
constexpr const char* kShadeFragmentHead = R"glsl(#version 450 core
layout(location = 7) uniform vec3 eye;
layout(location = 8) uniform mat3 probe_from_world;
layout(binding = 0) uniform sampler2D latlong;
layout(binding = 9) uniform sampler2D surface_position;
layout(binding = 10) uniform sampler2D surface_normal;
layout(binding = 11) uniform sampler2D surface_albedo;
layout(binding = 12) uniform sampler2D surface_specular;
layout(binding = 13) uniform sampler2D coverage;
layout(location = 0) out vec4 colour;
)glsl";

constexpr const char* kFastShading = "#define ACCURATE 0\n";
constexpr const char* kAccurateShading = "#define ACCURATE 1\n";
// With the photograph's glossy reflection, for objects with a specular colour; without it
// (llvmpipe would look the reflection up for every pixel, the diffuse ones too).
constexpr const char* kWithSpecular = "#define SPECULAR 1\n";
constexpr const char* kWithoutSpecular = "#define SPECULAR 0\n";

constexpr const char* kShadeFragmentMain = R"glsl(
vec3 environment(vec3 dir_world, float lod) {
  vec3 d = probe_from_world * dir_world;
  float h = length(d.xy);
  vec2 uv = vec2(h > 0.0 ? atan(d.x, d.y) / (2.0 * kPi) + 0.5 : 0.5, 0.5 - atan(d.z, h) / kPi);
  return textureLod(latlong, uv, lod).rgb;
}

void main() {
  ivec2 q = ivec2(gl_FragCoord.xy);
  float covered = texelFetch(coverage, q, 0).r;
  ivec2 at = q;
  vec4 position = texelFetch(surface_position, q, 0);
  const ivec2 kNeighbours[4] = ivec2[](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
  ivec2 last = textureSize(surface_position, 0) - 1;
  // (A loop, of which most blocks need no turn: see kSurfaceFragment.)
  for (int k = 0; k < (position.w == 0.0 && covered > 0.0 ? 4 : 0); ++k) {
    ivec2 next = clamp(q + kNeighbours[k], ivec2(0), last);
    vec4 p = texelFetch(surface_position, next, 0);
    if (position.w == 0.0 && p.w > 0.0) {
      position = p;
      at = next;
    }
  }
  colour = vec4(0.0);
  if (position.w > 0.0 && covered > 0.0) {
    vec3 world = position.xyz;
    vec4 nr = texelFetch(surface_normal, at, 0);
    vec4 ab = texelFetch(surface_albedo, at, 0);
    vec3 specular = texelFetch(surface_specular, at, 0).rgb;
    vec3 n = normalize(nr.xyz);
    vec3 v = normalize(eye - world);
    // Fast: all the volume's light. Accurate: the volume without the important lights, and each
    // of them with its visibility.
#if ACCURATE
    vec3 e = volumeIrradiance(world, n, 1);
    vec3 p = world + ab.w * n;
    // The lights with maps, then the others, without a map to read (llvmpipe would read it for
    // them too); loops tested at their ends (see lostIndirect).
    int i = 0, mapped = min(shadow_count, light_count);
    do {
      if (i >= mapped) break;
      vec3 ei = lightIrradiance(i, world, n);
      if (ei == vec3(0.0)) continue;
      float blocked = mapOcclusion(shadow_maps[i], lights[i].normal.xyz, float(i), p, ab.w);
      e += ei * realVisibility(i, p, n) * (1.0 - blocked);
    } while (++i < mapped);
    do {
      if (i >= light_count) break;
      e += lightIrradiance(i, world, n) * realVisibility(i, p, n);
    } while (++i < light_count);
#else
    vec3 e = volumeIrradiance(world, n, 0);
#endif
    vec3 c = ab.rgb / kPi * e;
#if SPECULAR
    if (any(greaterThan(specular, vec3(0.0)))) {
      float levels = float(textureQueryLevels(latlong));
      c += specular * environment(reflect(-v, n), nr.w * (levels - 1.0));
    }
#endif
    colour = vec4(c * covered, covered);
  }
}
)glsl";

// The light the objects take away from the real surfaces (see the header), at the shadow layer's
// pixels: rgb, and the surface's distance from the eye in alpha (0: no room surface there) for
// the upsampling below.
constexpr const char* kShadowFragmentHead = R"glsl(#version 450 core
in vec3 world;
in vec3 world_normal;
in vec3 extra;
layout(location = 0) out vec4 colour;
layout(location = 7) uniform vec3 eye;
)glsl";

constexpr const char* kLostLightGlsl = R"glsl(
// sin^2 cos of a sphere (xyz centre, w radius) seen from a receiver; 0 behind it or under 0.1 % of
// the sky.
float sphereWeight(vec4 sphere, vec3 p, vec3 n) {
  vec3 dc = sphere.xyz - p;
  float d2 = dot(dc, dc);
  if (!(d2 > 0.0)) return 0.0;
  float cos_r = dot(n, dc) * inversesqrt(d2);
  float sin2 = min(sphere.w * sphere.w / d2, 1.0);
  return cos_r > 0.0 && sin2 >= 1e-3 ? sin2 * cos_r : 0.0;
}

// The irradiance the objects take away from the important lights at a real surface point,
// normal n (p: the point lifted off its surface).
vec3 lostDirect(vec3 at, vec3 p, vec3 n) {
  vec3 lost = vec3(0.0);
  // Only the lights whose map's frustum reaches this pixel's tile: most of the pixels of a
  // view lie in the shadow cone of a few of them.
  ivec2 tile = ivec2(gl_FragCoord.xy * tile_from_pixel);
  int first_word = (tile.y * tile_grid.x + tile.x) * tile_grid.y;
  for (int word = 0; word < tile_grid.y; ++word) {
    uint mask = light_tiles[first_word + word];
    while (mask != 0u) {
      int i = 32 * word + findLSB(mask);
      mask &= mask - 1u;
      vec3 ei = lightIrradiance(i, at, n);
      if (ei == vec3(0.0)) continue;
      float blocked = objectOcclusion(i, p, 0.01);
      if (blocked == 0.0) continue;
      lost += ei * blocked * realVisibility(i, p, n);
    }
  }
  return lost;
}

// The indirect irradiance the objects take away at a real surface point, normal n (p lifted).
vec3 lostIndirect(vec3 at, vec3 p, vec3 n) {
  vec3 lost = vec3(0.0);
  // The indirect light the objects hide, as spheres (uniform radiance over each: E = L pi
  // sin^2(alpha) cos), less the indirect light they send back; only from objects that see the
  // receiver. Beyond about 30 radii a sphere hides under 0.1 % of the sky: left out. Beyond
  // three of its bounding radii an object's spheres are summed as one (their sum's error there
  // is second order in the object's size over the distance). A loop tested at its end: llvmpipe
  // runs a loop's body once more than its count, where every pixel leaves it at its head.
  int o = 0;
  do {
    if (o >= occluding_count) break;
    vec3 db = occluding[o].bound.xyz - at;
    bool near = dot(db, db) < 9.0 * occluding[o].bound.w * occluding[o].bound.w;
    float weight = 0.0;  // sum of sin^2 cos over what the object hides
    // Near: every sphere, in a loop the far pixels do not enter.
    int first = occluding[o].spheres.x;
    int last = near ? first + occluding[o].spheres.y : first;
    for (int j = first; j < last; ++j) weight += sphereWeight(occluders[j], at, n);
    if (!near) weight = sphereWeight(occluding[o].far_sphere, at, n);
    // Whether the object sees the receiver, and what it hides there.
    if (weight > 0.0) {
      vec3 from_object = p - occluding[o].eye.xyz;
      float dist = length(from_object);
      vec4 seen = texture(object_views, vec4(from_object, float(o)));
      if (dist > 0.0 && dist <= seen.r + 0.03 + 0.02 * dist) lost += seen.gba * kPi * weight;
    }
  } while (++o < occluding_count);
  return lost;
}

// The light the objects take away at a real surface point of reflectance rho, normal n.
vec3 lostLight(vec3 at, vec3 n, vec3 rho) {
  vec3 p = at + 0.005 * n;
  bool any_loss = rho != vec3(0.0) && (shadow_count > 0 || occluding_count > 0);
  return any_loss ? rho / kPi * (lostDirect(at, p, n) + lostIndirect(at, p, n)) : vec3(0.0);
}
)glsl";

// The shadow layer's surfaces: the room's position, normal and reflectance at its pixels, without
// the objects (for the lights' passes, kLightLossFragmentMain, and the indirect light lost,
// kIndirectLossFragmentMain). Drawn when the view changes; kept while it stays (an object moves).
constexpr const char* kRoomSurfaceFragment = R"glsl(#version 450 core
in vec3 world;
in vec3 world_normal;
in vec3 extra;
layout(location = 0) out vec4 surface_position;  // xyz world, w 1 where the room is
layout(location = 1) out vec4 surface_normal;
layout(location = 2) out vec4 surface_albedo;
void main() {
  surface_position = vec4(world, 1.0);
  surface_normal = vec4(normalize(world_normal), 0.0);
  surface_albedo = vec4(extra, 0.0);
}
)glsl";

// The room's surfaces at the shadow layer's pixels (kRoomSurfaceFragment's), as the passes over
// that layer read them.
constexpr const char* kCoarseSurfacesGlsl = R"glsl(
layout(binding = 14) uniform sampler2D surface_position;
layout(binding = 15) uniform sampler2D surface_normal;
layout(binding = 16) uniform sampler2D surface_albedo;
)glsl";

// The shadow layer's start, at the room's pixels the objects leave (the stencil): the indirect
// light the objects take away there, and the surface's distance from the eye (0 where no room
// surface is) for the upsampling; the lights' passes add theirs to it.
constexpr const char* kIndirectLossFragmentMain = R"glsl(
layout(early_fragment_tests) in;
layout(location = 7) uniform vec3 eye;
layout(location = 0) out vec4 colour;
void main() {
  ivec2 q = ivec2(gl_FragCoord.xy);
  vec4 at = texelFetch(surface_position, q, 0);
  if (at.w == 0.0) discard;  // no surface: the clear
  vec3 n = texelFetch(surface_normal, q, 0).xyz;
  vec3 rho = texelFetch(surface_albedo, q, 0).rgb;
  bool any_loss = rho != vec3(0.0) && occluding_count > 0;
  vec3 lost = any_loss ? rho / kPi * lostIndirect(at.xyz, at.xyz + 0.005 * n, n) : vec3(0.0);
  colour = vec4(lost, max(distance(at.xyz, eye), 1e-6));
}
)glsl";

// Each shadowed light's loss where the objects block all of it, rho / pi E_i V_real,i (its
// visibility past the real room, roomVisibility), at the room's pixels of the shadow layer, a
// layer per light in full floats: kept with the room's surfaces while the view stays, so that the
// lights' passes read it instead of the reflectance, the disk's irradiance and the visibility's 5
// cube-map taps (their costliest part after the objects' own shadow); the passes then only
// scale it by the fraction the objects block.
constexpr const char* kVisibilityFragmentMain = R"glsl(
layout(location = 29) uniform int light;
layout(location = 0) out vec4 visibility;
void main() {
  ivec2 q = ivec2(gl_FragCoord.xy);
  vec4 at = texelFetch(surface_position, q, 0);
  vec3 n = texelFetch(surface_normal, q, 0).xyz;
  vec3 rho = texelFetch(surface_albedo, q, 0).rgb;
  vec3 k = rho / kPi * diskIrradiance(lights[light], at.xyz, n) *
           realVisibility(light, at.xyz + 0.005 * n, n);
  visibility = at.w == 0.0 ? vec4(0.0) : vec4(k, 0.0);
}
)glsl";

// One important light's lost light, added to the shadow layer's (a pass per light, over the room
// pixels inside its map's frustum): rho / pi E_i V_real,i B_virt,i at each of them.
// The stencil test comes first (early_fragment_tests): a shader that may discard while the
// stencil is written is otherwise tested after it, and llvmpipe then runs it at every pixel the
// frustum's faces cover, marked or not. (It skips no work for discarded pixels, nor for either
// side of an if, only for the pixels a test before the shader leaves out.)
constexpr const char* kLightLossFragmentHead = R"glsl(
layout(early_fragment_tests) in;
layout(location = 29) uniform int light;
layout(location = 0) out vec4 colour;
)glsl";

constexpr const char* kLightLossFragmentMain = R"glsl(
// The pass's light and its map, as plain uniforms: llvmpipe reads a buffer's element per pixel
// even when its index is the same for all of them (the light's data from the buffers had cost
// as much as its shadow's taps).
uniform Light pass_light;
uniform ShadowMap pass_map;
// The light's loss at a room pixel where the objects block all of it, rho / pi E_i, and the
// light's visibility past the room there: kept, the whole loss from kVisibilityFragmentMain (its
// visibility in it), else computed.
#if KEPT_VISIBILITY
layout(binding = 17) uniform sampler2DArray kept_visibility;
vec3 passLoss(ivec2 q, vec3 at, vec3 n) { return texelFetch(kept_visibility, ivec3(q, light), 0).rgb; }
float passVisibility(vec3 p, vec3 n) { return 1.0; }
#else
vec3 passLoss(ivec2 q, vec3 at, vec3 n) {
  return texelFetch(surface_albedo, q, 0).rgb / kPi * diskIrradiance(pass_light, at, n);
}
float passVisibility(vec3 p, vec3 n) { return roomVisibility(pass_light, float(light), p, n); }
#endif
void main() {
  ivec2 q = ivec2(gl_FragCoord.xy);
  vec4 at = texelFetch(surface_position, q, 0);
  if (at.w == 0.0) discard;
  vec3 n = texelFetch(surface_normal, q, 0).xyz;
  vec3 loss = passLoss(q, at.xyz, n);
  if (loss == vec3(0.0)) discard;
  vec3 p = at.xyz + 0.005 * n;
  if (mapCoordinate(pass_map, p).w == 0.0) discard;
  float blocked = mapOcclusion(pass_map, pass_light.normal.xyz, float(light), p, 0.01);
  if (blocked == 0.0) discard;
  colour = vec4(loss * blocked * passVisibility(p, n), 0.0);
}
)glsl";

// The shadow layer at the view's pixels from the one `scale` times coarser (the light lost in
// shadows varies slowly over a surface): the 2x2 nearest of its pixels, bilinearly weighted and
// each by how near its surface's distance from the eye is to this pixel's (a pixel of the desk's
// top takes nothing from the floor beyond its edge). Where none of them lies on this pixel's
// surface (an edge in the room, or beside an object that hides the surface there) it discards,
// and a second pass computes the pixel's own lost light (kExactFragmentMain), only there: in
// this pass, the rarely taken path cost every pixel of a block that took it.
constexpr const char* kUpsampleFragmentMain = R"glsl(
layout(location = 10) uniform vec2 to_coarse;  // the coarse layer's size over the view's
layout(binding = 8) uniform sampler2D coarse;
void main() {
  float z = distance(world, eye);
  vec2 f = gl_FragCoord.xy * to_coarse - 0.5;
  ivec2 base = ivec2(floor(f));
  vec2 t = f - vec2(base);
  ivec2 last = textureSize(coarse, 0) - 1;
  vec3 sum = vec3(0.0);
  float weights = 0.0, best = 0.0;
  for (int k = 0; k < 4; ++k) {
    ivec2 o = ivec2(k & 1, k >> 1);
    vec4 c = texelFetch(coarse, clamp(base + o, ivec2(0), last), 0);
    float r = (c.a - z) / (0.05 * z);  // 5 % of the distance: a grazing floor's next pixels
    float same = c.a > 0.0 ? exp(-r * r) : 0.0;
    float w = (o.x == 1 ? t.x : 1.0 - t.x) * (o.y == 1 ? t.y : 1.0 - t.y) * same + 1e-6 * same;
    sum += w * c.rgb;
    weights += w;
    best = max(best, same);
  }
  if (best < 0.3) discard;  // for the exact pass
  colour = vec4(weights > 0.0 ? sum / weights : vec3(0.0), z);
}
)glsl";

// The shadow layer's pixels the upsampling left (marked 0 in the stencil): their own lost light.
constexpr const char* kExactFragmentMain = R"glsl(
void main() {
  colour = vec4(lostLight(world, normalize(world_normal), extra), max(distance(world, eye), 1e-6));
}
)glsl";

// A light's map frustum, as faces in world metres: what the lights' passes draw. The far
// octagon (w 0; it lies beyond the room, always turned away from the eye) is drawn at the far
// plane's depth: behind every room surface, also where the room's depth was pushed back by its
// slope's polygon offset (at a grazing floor in a coarse layer, by more than the octagon lies
// beyond the room; a light straight above an object then lost its shadow on the floor).
constexpr const char* kVolumeVertex = R"glsl(#version 450 core
layout(location = 0) in vec4 position;
layout(location = 0) uniform mat4 clip_from_world;
void main() {
  gl_Position = clip_from_world * vec4(position.xyz, 1.0);
  if (position.w == 0.0) gl_Position.z = 0.99998 * gl_Position.w;
}
)glsl";

// The six faces of an object's cube at once for kHiddenFragment (its LAYERED variant): instance i
// is face i, drawn into layer i of a view of the cube's six layers, its camera from the arrays.
constexpr const char* kLayeredHiddenVertex = R"glsl(#version 450 core
#extension GL_ARB_shader_viewport_layer_array : require
layout(location = 40) uniform vec3 cube_right[6];
layout(location = 46) uniform vec3 cube_up[6];
layout(location = 52) uniform vec3 cube_forward[6];
flat out vec3 face_right;
flat out vec3 face_up;
flat out vec3 face_forward;
void main() {
  vec2 corner = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
  face_right = cube_right[gl_InstanceID];
  face_up = cube_up[gl_InstanceID];
  face_forward = cube_forward[gl_InstanceID];
  gl_Layer = gl_InstanceID;
}
)glsl";

// Depth only (the room in the overlay, the objects in the shadow layer and in their maps).
constexpr const char* kDepthFragment = R"glsl(#version 450 core
void main() {}
)glsl";

// The objects' shadow maps: depth only, read back as kCommonGlsl's axisFromMapDepth says.
constexpr const char* kMapVertex = R"glsl(#version 450 core
layout(location = 0) in vec3 position;
layout(location = 0) uniform mat4 clip_from_world;
layout(location = 1) uniform mat4 world_from_model;
void main() { gl_Position = clip_from_world * (world_from_model * vec4(position, 1.0)); }
)glsl";

// The same for every light at once, into the layers of one layered framebuffer: instance i is
// light i, drawn into layer i (ARB_shader_viewport_layer_array: where a driver lacks it, a draw
// per layer with kMapVertex instead).
constexpr const char* kLayeredMapVertex = R"glsl(#version 450 core
#extension GL_ARB_shader_viewport_layer_array : require
layout(location = 0) in vec3 position;
layout(location = 1) uniform mat4 world_from_model;
struct ShadowMap { mat4 clip_from_world; vec4 params; vec4 eye; };
layout(std430, binding = 1) readonly buffer ShadowMaps { ShadowMap shadow_maps[]; };
void main() {
  gl_Position = shadow_maps[gl_InstanceID].clip_from_world * (world_from_model * vec4(position, 1.0));
  gl_Layer = gl_InstanceID;
}
)glsl";

// What an object hides of the indirect light, by direction from its middle, into the gba of its
// room-distance cube (one face a draw, face_* its camera as RenderScene::renderRoomDistances
// draws it). The radiance arriving at a room point p from the object's middle is, along that ray,
// the radiance arriving at the middle from the same direction: the volume without the important
// lights read there once a frame (bands 0 and 1 of E_lm / A_l: band 2 rings once divided by
// pi / 4), less what the object sends back of it (its mean albedo / pi times the irradiance's 9
// coefficients; its bounce of the lights with maps is left out, as the paper leaves it out). On
// llvmpipe these 13 coefficients read per pixel of the shadow layer had cost half of it.
constexpr const char* kHiddenFragment = R"glsl(
#if LAYERED
flat in vec3 face_right;  // kLayeredHiddenVertex's
flat in vec3 face_up;
flat in vec3 face_forward;
#else
layout(location = 0) uniform vec3 face_right;
layout(location = 1) uniform vec3 face_up;
layout(location = 2) uniform vec3 face_forward;
#endif
layout(location = 3) uniform float face_size;  // texels
layout(location = 4) uniform vec4 radiance[4];
layout(location = 8) uniform vec4 own[9];
layout(location = 0) out vec4 colour;
void main() {
  vec2 ndc = gl_FragCoord.xy / face_size * 2.0 - 1.0;
  vec3 w = -normalize(face_forward + ndc.x * face_right + ndc.y * face_up);  // towards the middle
  vec3 l = radiance[0].rgb * 0.282095 +
           0.488603 * (radiance[1].rgb * w.y + radiance[2].rgb * w.z + radiance[3].rgb * w.x);
  colour = vec4(0.0, max(l, vec3(0.0)) - max(irradianceSH(own, -w), vec3(0.0)));
}
)glsl";

// The lat-long composite: the photograph's pixel (exact when the sizes agree), the layers from
// the six faces.
constexpr const char* kPanoramaFragment = R"glsl(#version 450 core
layout(location = 0) uniform ivec2 size;
layout(location = 1) uniform int exact;  // the panorama has the map's size: texelFetch
layout(location = 2) uniform float lod;
layout(location = 3) uniform float tan_half;  // of the faces
layout(location = 4) uniform int layers_on;
layout(location = 5) uniform mat3 face_from_probe[6];  // rows: right, up, forward
layout(binding = 0) uniform sampler2D latlong;
layout(binding = 5) uniform sampler2DArray face_overlay;
layout(binding = 6) uniform sampler2DArray face_shadow;
layout(location = 0) out vec4 colour;
const float kPi = 3.14159265358979;
void main() {
  int x = int(gl_FragCoord.x);
  int row = size.y - 1 - int(gl_FragCoord.y);  // Image row 0 is the top
  vec2 uv = vec2((float(x) + 0.5) / float(size.x), (float(row) + 0.5) / float(size.y));
  vec3 c = exact != 0 ? texelFetch(latlong, ivec2(x, row), 0).rgb : textureLod(latlong, uv, lod).rgb;
  if (layers_on != 0) {
    float phi = 2.0 * kPi * (uv.x - 0.5), theta = kPi * (0.5 - uv.y);
    vec3 d = vec3(cos(theta) * sin(phi), cos(theta) * cos(phi), sin(theta));
    vec3 a = abs(d);
    int face = a.x >= a.y && a.x >= a.z ? (d.x > 0.0 ? 0 : 1)
             : a.y >= a.z ? (d.y > 0.0 ? 2 : 3) : (d.z > 0.0 ? 4 : 5);
    vec3 v = face_from_probe[face] * d;
    vec2 f = (v.xy / v.z) / tan_half * 0.5 + 0.5;
    vec4 o = texture(face_overlay, vec3(f, float(face)));
    vec3 s = texture(face_shadow, vec3(f, float(face))).rgb;
    c = (1.0 - o.a) * (c - min(s, max(c, vec3(0.0)))) + o.rgb;
  }
  colour = vec4(c, 1.0);
}
)glsl";

std::string join(const char* a, const char* b, const char* c, const char* d = "",
                 const char* e = "") {
  return std::string(a) + b + c + d + e;
}

// The irradiance coefficients (order 2) of the important lights from `first` on, the ones without
// shadow maps, at `at`: each a small disk of its radiance, the solid angle it subtends there
// (as diskLightIrradiance), added to `sh`. The objects then hide those lights, and send them
// back, as they hide the volume's light.
void addUnshadowedLights(const RenderScene& scene, int first, const glm::vec3& at,
                         IrradianceSH* sh) {
  for (int i = std::max(first, 0); i < scene.lightCount(); ++i) {
    const RenderLight& light = scene.lights()[static_cast<size_t>(i)];
    const glm::vec3 to_light = light.centre - at;
    const float d2 = glm::dot(to_light, to_light);
    if (!(d2 > 0.0f)) continue;
    const glm::vec3 w = to_light / std::sqrt(d2);
    const float cos_l = -glm::dot(light.normal, w);
    if (!(cos_l > 0.0f)) continue;
    const float solid_angle = light.area_m2 * cos_l / (d2 + light.area_m2 / kPiF);
    addSmallSourceSH(glm::dvec3(w), glm::dvec3(light.radiance * solid_angle), sh);
  }
}

/// Whether any of the objects' materials has a specular colour.
bool anySpecular(const std::vector<AugmentObject>& objects) {
  for (const AugmentObject& o : objects) {
    if (o.mesh == nullptr) continue;
    for (const ObjectGpuMesh::Range& r : o.mesh->ranges()) {
      if (r.specular.x > 0.0f || r.specular.y > 0.0f || r.specular.z > 0.0f) return true;
    }
  }
  return false;
}

/// The lights that get shadow maps: the first `settings.lights` of the scene's (-1: all).
int shadowedLights(const AugmentSettings& settings, const RenderScene& scene) {
  return settings.lights < 0 ? scene.lightCount() : std::min(settings.lights, scene.lightCount());
}

/// Corner k (0-7; bit 0 x, bit 1 y, bit 2 z at the high side) of the box [lo, hi].
glm::vec3 boxCorner(const glm::vec3& lo, const glm::vec3& hi, int k) {
  return glm::vec3((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
}

/// A sphere around every object's (ObjectGpuMesh::boundingSphere), world metres: theirs merged
/// (the smallest sphere around the one so far and the next), or the sphere around all of their
/// boxes where that is smaller.
bool objectsSphere(const std::vector<AugmentObject>& objects, glm::vec3* centre, float* radius) {
  glm::vec3 lo(0.0f), hi(0.0f), c(0.0f);
  float r = 0.0f;
  bool any = false;
  for (const AugmentObject& o : objects) {
    if (o.mesh == nullptr) continue;
    const glm::vec3 a = o.mesh->boundsMin(), b = o.mesh->boundsMax();
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec3 w = glm::vec3(o.world_from_object * glm::vec4(boxCorner(a, b, corner), 1.0f));
      lo = any || corner > 0 ? glm::min(lo, w) : w;
      hi = any || corner > 0 ? glm::max(hi, w) : w;
    }
    const glm::vec4 own = o.mesh->boundingSphere();
    const glm::mat3 linear(o.world_from_object);
    const float scale =
        std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
    const glm::vec3 at = glm::vec3(o.world_from_object * glm::vec4(glm::vec3(own), 1.0f));
    const float own_r = own.w * scale;
    const float d = glm::distance(at, c);
    if (!any || d + r <= own_r) {
      c = at;
      r = own_r;
    } else if (d + own_r > r) {
      const float merged = 0.5f * (d + r + own_r);
      c += (merged - r) / d * (at - c);
      r = merged;
    }
    any = true;
  }
  if (!any) return false;
  const float box_r = 0.5f * glm::length(hi - lo);
  const bool boxes = box_r < r || !std::isfinite(r);
  *centre = boxes ? 0.5f * (lo + hi) : c;
  *radius = std::max(boxes ? box_r : r, 1e-3f);
  return true;
}

/// The pixels (x0, y0, x1, y1, GL's lower-left origin) the objects can cover in a view: their
/// boxes' corners projected, widened by a pixel for the multisampling; the whole view when a
/// corner lies behind the eye (the eye inside or beside an object).
glm::ivec4 objectsPixels(const std::vector<AugmentObject>& objects,
                         const glm::mat4& clip_from_world, int width, int height) {
  const glm::ivec4 whole(0, 0, width, height);
  glm::vec2 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const AugmentObject& o : objects) {
    if (o.mesh == nullptr) continue;
    const glm::vec3 a = o.mesh->boundsMin(), b = o.mesh->boundsMax();
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec4 clip =
          clip_from_world * (o.world_from_object * glm::vec4(boxCorner(a, b, corner), 1.0f));
      if (!(clip.w > 1e-3f)) return whole;
      const glm::vec2 ndc = glm::vec2(clip) / clip.w;
      lo = glm::min(lo, ndc);
      hi = glm::max(hi, ndc);
    }
  }
  if (lo.x > hi.x) return glm::ivec4(0);
  const auto pixel = [](float ndc, int size) {
    return static_cast<int>(std::clamp((ndc * 0.5f + 0.5f) * static_cast<float>(size), -1.0f,
                                       static_cast<float>(size) + 1.0f));
  };
  return glm::ivec4(std::max(pixel(lo.x, width) - 1, 0), std::max(pixel(lo.y, height) - 1, 0),
                    std::min(pixel(hi.x, width) + 2, width),
                    std::min(pixel(hi.y, height) + 2, height));
}

/// The NDC rectangle (x0, y0, x1, y1) a light's frustum covers in a view, given its corners
/// (LightFrustum: 0-7 its near octagon, 8-15 its far octagon in the same order): the corners in
/// front of the eye and the points where its 24 edges cross the eye's plane. Empty (x0 > x1)
/// when all of it lies behind the eye.
glm::vec4 ndcRectangle(const FrustumCorners& corners, const glm::mat4& clip_from_world) {
  constexpr float kInFront = 1e-4f;  // clip w
  glm::vec2 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  const auto add = [&](const glm::vec4& c) {
    const glm::vec2 ndc = glm::clamp(glm::vec2(c) / c.w, glm::vec2(-1.0f), glm::vec2(1.0f));
    lo = glm::min(lo, ndc);
    hi = glm::max(hi, ndc);
  };
  std::array<glm::vec4, kFrustumCorners> clip;
  for (size_t k = 0; k < clip.size(); ++k) {
    clip[k] = clip_from_world * glm::vec4(corners[k], 1.0f);
    if (clip[k].w >= kInFront) add(clip[k]);
  }
  // The edges: around the near octagon, around the far one, and the eight between them.
  constexpr size_t kSides = kFrustumCorners / 2;
  for (size_t e = 0; e < 3 * kSides; ++e) {
    const size_t ring = e / kSides, k = e % kSides;
    const size_t from = ring == 2 ? k : ring * kSides + k;
    const size_t to = ring == 2 ? k + kSides : ring * kSides + (k + 1) % kSides;
    const glm::vec4 ca = clip[from], cb = clip[to];
    if ((ca.w >= kInFront) == (cb.w >= kInFront)) continue;
    const float t = (kInFront - ca.w) / (cb.w - ca.w);  // the signs differ: cb.w != ca.w
    add(ca + t * (cb - ca));
  }
  return glm::vec4(lo, hi);
}

/// A frustum's faces (corners as ndcRectangle's) as triangles, those facing the eye and then the
/// others, appended to `triangles` (w 1, and 0 on the far octagon: kVolumeVertex); returns how
/// many vertices face the eye. A room point lies in the frustum where a facing face is in front
/// of it and a face turned away behind it (it is convex). 0, with nothing appended, when the eye
/// lies in the frustum or a corner lies behind or within the view's near distance, where the
/// faces would be clipped.
int appendFrustumFaces(const FrustumCorners& corners, const glm::vec3& eye,
                       const glm::mat4& clip_from_world, std::vector<glm::vec4>* triangles) {
  constexpr float kNearClip = 0.05f;  // clip w: beyond the view's near plane (0.01 m)
  for (const glm::vec3& c : corners) {
    if ((clip_from_world * glm::vec4(c, 1.0f)).w < kNearClip) return 0;
  }
  constexpr size_t kSides = kFrustumCorners / 2;
  glm::vec3 middle(0.0f);
  for (const glm::vec3& c : corners) middle += c / static_cast<float>(kFrustumCorners);
  std::vector<glm::vec4> facing, away;
  // Each face as a convex polygon (its corners in turn): the near and far octagons, then the
  // eight sides.
  const auto addFace = [&](const std::vector<glm::vec3>& q, float w) {
    glm::vec3 normal = glm::cross(q[1] - q[0], q[2] - q[0]);
    glm::vec3 centre(0.0f);
    for (const glm::vec3& c : q) centre += c / static_cast<float>(q.size());
    if (glm::dot(normal, centre - middle) < 0.0f) normal = -normal;  // outwards
    const float side = glm::dot(normal, eye - centre);
    if (side == 0.0f) return false;  // edge-on: too near to tell
    std::vector<glm::vec4>& out = side > 0.0f ? facing : away;
    for (size_t k = 1; k + 1 < q.size(); ++k) {
      out.insert(out.end(), {glm::vec4(q[0], w), glm::vec4(q[k], w), glm::vec4(q[k + 1], w)});
    }
    return true;
  };
  for (size_t ring = 0; ring < 2; ++ring) {
    std::vector<glm::vec3> q(kSides);
    for (size_t k = 0; k < kSides; ++k) q[k] = corners[ring * kSides + k];
    if (!addFace(q, ring == 0 ? 1.0f : 0.0f)) return 0;
  }
  for (size_t k = 0; k < kSides; ++k) {
    const size_t next = (k + 1) % kSides;
    if (!addFace({corners[k], corners[next], corners[next + kSides], corners[k + kSides]}, 1.0f)) {
      return 0;
    }
  }
  // The eye outside a convex body sees at least one of its faces.
  if (facing.empty()) return 0;
  triangles->insert(triangles->end(), facing.begin(), facing.end());
  triangles->insert(triangles->end(), away.begin(), away.end());
  return static_cast<int>(facing.size());
}

/// std430 layout of kCommonGlsl's ShadowMap.
struct GpuShadowMap {
  glm::mat4 clip_from_world{1.0f};
  glm::vec4 params{0.0f};
  glm::vec4 eye{0.0f};
};

glm::vec3 anyPerpendicular(const glm::vec3& w) {
  return glm::normalize(std::abs(w.z) < 0.9f ? glm::cross(w, glm::vec3(0, 0, 1))
                                             : glm::cross(w, glm::vec3(1, 0, 0)));
}

// Uniform locations shared by the scene programs.
constexpr GLint kClipFromWorld = 0, kWorldFromModel = 1, kDiffuse = 2, kSpecular = 3,
                kRoughness = 4, kTextured = 5, kEye = 7, kProbeFromWorld = 8, kSelfBias = 9,
                kToCoarse = 10, kLightCount = 20, kShadowCount = 21, kVolumeSize = 22,
                kVolumeOrigin = 23, kVolumeSpacing = 24, kOccludingCount = 25, kHardShadows = 26,
                kTileFromPixel = 27, kTileGrid = 28, kLight = 29;

/// The light tiles' size, view pixels (AugmentRenderer::lightTiles, kCommonGlsl's light_tiles).
constexpr int kLightTile = 16;

/// Every object's triangles with `program`, in use, its kWorldFromModel set per object.
void drawObjectTriangles(GLuint program, const std::vector<AugmentObject>& objects) {
  for (const AugmentObject& o : objects) {
    if (o.mesh == nullptr) continue;
    glProgramUniformMatrix4fv(program, kWorldFromModel, 1, GL_FALSE, &o.world_from_object[0][0]);
    glBindVertexArray(o.mesh->vao());
    glDrawArrays(GL_TRIANGLES, 0, 3 * o.mesh->triangleCount());
  }
  glBindVertexArray(0);
}

/// Every object's shadow proxy (ObjectGpuMesh::shadowVao) with `program`, in use, as
/// drawObjectTriangles: what the shadow maps draw.
// The objects' shadow proxies into the maps, `instances` maps at once (kLayeredMapVertex); the
// faces turned away from the lights culled for the objects `cull` marks (a closed proxy with
// every light outside it: its maps' depths are then the same, for about half the triangles, the
// maps' cost on llvmpipe).
void drawObjectShadowProxies(GLuint program, const std::vector<AugmentObject>& objects,
                             const std::vector<char>& cull, int instances) {
  for (size_t k = 0; k < objects.size(); ++k) {
    const AugmentObject& o = objects[k];
    if (o.mesh == nullptr) continue;
    if (k < cull.size() && cull[k] != 0) {
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
      // A mirroring transform turns the proxy's winding around.
      glFrontFace(glm::determinant(glm::mat3(o.world_from_object)) < 0.0f ? GL_CW : GL_CCW);
    } else {
      glDisable(GL_CULL_FACE);
    }
    glProgramUniformMatrix4fv(program, kWorldFromModel, 1, GL_FALSE, &o.world_from_object[0][0]);
    glBindVertexArray(o.mesh->shadowVao());
    glDrawElementsInstanced(GL_TRIANGLES, o.mesh->shadowIndexCount(), GL_UNSIGNED_INT, nullptr,
                            instances);
  }
  glDisable(GL_CULL_FACE);
  glFrontFace(GL_CCW);
  glBindVertexArray(0);
}

/// std430 layout of kCommonGlsl's Occluder.
/// std430 layout of kCommonGlsl's OccludingObject.
struct GpuOccludingObject {
  glm::vec4 eye{0.0f};
  glm::vec4 bound{0.0f};
  glm::vec4 far_sphere{0.0f};
  glm::ivec4 spheres{0};
};

/// kHiddenFragment's uniforms for one object.
struct HiddenLight {
  glm::vec4 radiance[4] = {};
  glm::vec4 own[9] = {};
};

/// Objects that block the indirect light (each with its room distance cube): the first ones.
constexpr int kMaxOccludingObjects = 16;
constexpr int kMaxOccluderSpheres = kMaxOccludingObjects * ObjectGpuMesh::kMaxOccluders;
static_assert(kMaxOccludingObjects == 16 && kMaxOccluderSpheres == 256,
              "kCommonGlsl's uniform blocks hold these many");
constexpr int kObjectViewResolution = 64;

}  // namespace

int resolvedShadowScale(int shadow_scale, double focal_pixels) {
  if (shadow_scale != 0) return std::clamp(shadow_scale, 1, 8);
  if (!(focal_pixels > 0.0)) return 1;
  const double pixels = std::min(focal_pixels * glm::radians(kAutoShadowPixelDeg), 4.0);
  return std::max(static_cast<int>(std::lround(pixels)), 1);
}

/// The render targets of one view size: the multisampled overlay, its resolve, the shadow layer.
struct AugmentRenderer::Targets {
  int width = 0, height = 0, samples = 0;
  GLuint msaa_fbo = 0, msaa_colour = 0, msaa_depth = 0;
  GLuint overlay_fbo = 0, overlay = 0;
  GLuint coverage_fbo = 0, coverage = 0;
  GLuint surface_fbo = 0, surfaces[4] = {0, 0, 0, 0}, surface_depth = 0;
  GLuint shadow_fbo = 0, shadow = 0, shadow_depth = 0;
  // The shadow layer at 1 / scale of the view's resolution (coarse_light_fbo: its colour and
  // depth), and the room's surfaces there without the objects (room_fbo: position, normal,
  // reflectance, and the room's depth), drawn for the view `room_key` and kept while it stays.
  int scale = 1, coarse_width = 0, coarse_height = 0;
  GLuint coarse = 0, coarse_depth = 0, coarse_surfaces[3] = {0, 0, 0};
  GLuint coarse_light_fbo = 0, room_fbo = 0, room_depth = 0;
  FaceKey room_key, last_key;  // the room's surfaces' view; the last frame's
  // Each shadowed light's loss where it is all blocked, rho / pi E_i V_real,i, at the room's pixels
  // (kVisibilityFragmentMain), a layer per light: kept for `visibility_key`'s view from the
  // second frame of a view on.
  GLuint visibility = 0, visibility_fbo = 0;
  int visibility_layers = 0, visibility_lights = 0;
  FaceKey visibility_key;

  Targets(int w, int h, int s, int shadow_scale)
      : width(w), height(h), samples(s), scale(shadow_scale) {
    glCreateRenderbuffers(1, &msaa_colour);
    glCreateRenderbuffers(1, &msaa_depth);
    // The coverage alone, one channel (quarters exact in half floats): a quarter of the memory
    // to clear, write and resolve that four channels took.
    glNamedRenderbufferStorageMultisample(msaa_colour, s, GL_R16F, w, h);
    glNamedRenderbufferStorageMultisample(msaa_depth, s, GL_DEPTH24_STENCIL8, w, h);
    glCreateFramebuffers(1, &msaa_fbo);
    glNamedFramebufferRenderbuffer(msaa_fbo, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_colour);
    glNamedFramebufferRenderbuffer(msaa_fbo, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER,
                                   msaa_depth);
    overlay = texture(w, h);
    glCreateFramebuffers(1, &overlay_fbo);
    glNamedFramebufferTexture(overlay_fbo, GL_COLOR_ATTACHMENT0, overlay, 0);
    coverage = texture(w, h, GL_R16F);
    glCreateFramebuffers(1, &coverage_fbo);
    glNamedFramebufferTexture(coverage_fbo, GL_COLOR_ATTACHMENT0, coverage, 0);
    // Position and normal in full floats; albedo and specular colour in half floats.
    const GLenum object_formats[4] = {GL_RGBA32F, GL_RGBA32F, GL_RGBA16F, GL_RGBA16F};
    withSurfaces(w, h, 4, object_formats, surfaces, &surface_fbo, &surface_depth);
    shadow = texture(w, h);
    withDepth(shadow, w, h, &shadow_fbo, &shadow_depth);
    std::vector<GLuint> fbos = {msaa_fbo, overlay_fbo, coverage_fbo, surface_fbo, shadow_fbo};
    coarse_width = (w + scale - 1) / scale;
    coarse_height = (h + scale - 1) / scale;
    coarse = texture(coarse_width, coarse_height, GL_RGBA32F);
    withDepth(coarse, coarse_width, coarse_height, &coarse_light_fbo, &coarse_depth);
    // In full floats: half floats' normals and reflectances moved the lost indirect light.
    const GLenum room_formats[3] = {GL_RGBA32F, GL_RGBA32F, GL_RGBA32F};
    withSurfaces(coarse_width, coarse_height, 3, room_formats, coarse_surfaces, &room_fbo,
                 &room_depth);
    fbos.push_back(coarse_light_fbo);
    fbos.push_back(room_fbo);
    for (GLuint fbo : fbos) {
      const GLenum status = glCheckNamedFramebufferStatus(fbo, GL_DRAW_FRAMEBUFFER);
      RELUME_REQUIRE(status == GL_FRAMEBUFFER_COMPLETE,
                     "augment targets " + std::to_string(w) + "x" + std::to_string(h) +
                         " incomplete: " + gl::framebufferStatusName(status));
    }
  }
  /// A framebuffer drawing into `count` new textures (w x h, of `formats`, at attachments 0 on)
  /// with a depth buffer of its own.
  static void withSurfaces(int w, int h, int count, const GLenum* formats, GLuint* textures,
                           GLuint* fbo, GLuint* depth) {
    const GLenum draw[4] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                            GL_COLOR_ATTACHMENT3};
    glCreateFramebuffers(1, fbo);
    for (int k = 0; k < count; ++k) {
      textures[k] = texture(w, h, formats[k]);
      glNamedFramebufferTexture(*fbo, draw[k], textures[k], 0);
    }
    glNamedFramebufferDrawBuffers(*fbo, count, draw);
    glCreateRenderbuffers(1, depth);
    glNamedRenderbufferStorage(*depth, GL_DEPTH24_STENCIL8, w, h);
    glNamedFramebufferRenderbuffer(*fbo, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, *depth);
  }
  /// A framebuffer drawing into `colour` (w x h) with a depth buffer of its own.
  static void withDepth(GLuint colour, int w, int h, GLuint* fbo, GLuint* depth) {
    glCreateRenderbuffers(1, depth);
    glNamedRenderbufferStorage(*depth, GL_DEPTH24_STENCIL8, w, h);
    glCreateFramebuffers(1, fbo);
    glNamedFramebufferTexture(*fbo, GL_COLOR_ATTACHMENT0, colour, 0);
    glNamedFramebufferRenderbuffer(*fbo, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, *depth);
  }
  static GLuint texture(int w, int h, GLenum format = GL_RGBA16F) {
    GLuint t = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &t);
    glTextureStorage2D(t, 1, format, w, h);
    glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
  }
  ~Targets() {
    glDeleteFramebuffers(1, &msaa_fbo);
    glDeleteFramebuffers(1, &overlay_fbo);
    glDeleteFramebuffers(1, &shadow_fbo);
    glDeleteFramebuffers(1, &coverage_fbo);
    glDeleteFramebuffers(1, &surface_fbo);
    glDeleteRenderbuffers(1, &msaa_colour);
    glDeleteRenderbuffers(1, &msaa_depth);
    glDeleteRenderbuffers(1, &shadow_depth);
    glDeleteRenderbuffers(1, &surface_depth);
    glDeleteTextures(1, &overlay);
    glDeleteTextures(1, &coverage);
    glDeleteTextures(4, surfaces);
    glDeleteTextures(1, &shadow);
    glDeleteFramebuffers(1, &coarse_light_fbo);
    glDeleteFramebuffers(1, &room_fbo);
    glDeleteFramebuffers(1, &visibility_fbo);
    glDeleteRenderbuffers(1, &coarse_depth);
    glDeleteRenderbuffers(1, &room_depth);
    glDeleteTextures(1, &coarse);
    glDeleteTextures(3, coarse_surfaces);
    glDeleteTextures(1, &visibility);
  }
};

AugmentRenderer::AugmentRenderer() {
  surface_program_ = gl::linkProgram("AugmentSurfaces", kSceneVertex, kSurfaceFragment);
  coverage_program_ = gl::linkProgram("AugmentCoverage", kSceneVertex, kCoverageFragment);
  for (int specular = 0; specular < 2; ++specular) {
    const char* glossy = specular == 1 ? kWithSpecular : kWithoutSpecular;
    const std::string suffix = specular == 1 ? "Specular" : "Diffuse";
    fast_object_program_[specular] = gl::linkProgram(
        ("AugmentObjectsFast" + suffix).c_str(), gl::kFullScreenTriangleVertex,
        join(kShadeFragmentHead, kFastShading, glossy, kCommonGlsl, kShadeFragmentMain).c_str());
    accurate_object_program_[specular] = gl::linkProgram(
        ("AugmentObjectsAccurate" + suffix).c_str(), gl::kFullScreenTriangleVertex,
        join(kShadeFragmentHead, kAccurateShading, glossy, kCommonGlsl, kShadeFragmentMain)
            .c_str());
  }
  room_surface_program_ =
      gl::linkProgram("AugmentRoomSurfaces", kSceneVertex, kRoomSurfaceFragment);
  indirect_loss_program_ = gl::linkProgram(
      "AugmentIndirectLoss", gl::kFullScreenTriangleVertex,
      (join("#version 450 core\n", kCommonGlsl, kLostLightGlsl, kCoarseSurfacesGlsl) +
       kIndirectLossFragmentMain)
          .c_str());
  visibility_program_ = gl::linkProgram(
      "AugmentVisibility", gl::kFullScreenTriangleVertex,
      join("#version 450 core\n", kCommonGlsl, kCoarseSurfacesGlsl, kVisibilityFragmentMain)
          .c_str());
  for (int kept = 0; kept < 2; ++kept) {
    const std::string light_loss =
        std::string("#version 450 core\n#define KEPT_VISIBILITY ") + std::to_string(kept) + "\n" +
        join(kLightLossFragmentHead, kCoarseSurfacesGlsl, kCommonGlsl, kLightLossFragmentMain);
    light_loss_program_[kept] =
        gl::linkProgram("AugmentLightLoss", kVolumeVertex, light_loss.c_str());
    light_loss_screen_program_[kept] = gl::linkProgram(
        "AugmentLightLossScreen", gl::kFullScreenTriangleVertex, light_loss.c_str());
  }
  const auto passLightLocations = [](GLuint program) {
    std::array<int, 6> at{};
    const char* names[6] = {"pass_light.centre_area",   "pass_light.normal", "pass_light.radiance",
                            "pass_map.clip_from_world", "pass_map.params",   "pass_map.eye"};
    for (size_t k = 0; k < at.size(); ++k) {
      at[k] = glGetUniformLocation(program, names[k]);
      RELUME_ASSERT(at[k] >= 0);
    }
    return at;
  };
  for (int kept = 0; kept < 2; ++kept) {
    light_loss_locations_[kept] = passLightLocations(light_loss_program_[kept]);
    light_loss_screen_locations_[kept] = passLightLocations(light_loss_screen_program_[kept]);
  }
  glCreateBuffers(1, &volume_buffer_);
  glCreateVertexArrays(1, &volume_vao_);
  glVertexArrayVertexBuffer(volume_vao_, 0, volume_buffer_, 0, sizeof(glm::vec4));
  glEnableVertexArrayAttrib(volume_vao_, 0);
  glVertexArrayAttribFormat(volume_vao_, 0, 4, GL_FLOAT, GL_FALSE, 0);
  glVertexArrayAttribBinding(volume_vao_, 0, 0);
  exact_program_ = gl::linkProgram(
      "AugmentShadowExact", kSceneVertex,
      join(kShadowFragmentHead, kCommonGlsl, kLostLightGlsl, kExactFragmentMain).c_str());
  upsample_program_ = gl::linkProgram(
      "AugmentShadowUpsample", kSceneVertex,
      join(kShadowFragmentHead, kCommonGlsl, kLostLightGlsl, kUpsampleFragmentMain).c_str());
  depth_program_ = gl::linkProgram("AugmentDepth", kSceneVertex, kDepthFragment);
  volume_depth_program_ = gl::linkProgram("AugmentVolumeDepth", kVolumeVertex, kDepthFragment);
  map_program_ = gl::linkProgram("AugmentShadowMaps", kMapVertex, kDepthFragment);
  if (epoxy_has_gl_extension("GL_ARB_shader_viewport_layer_array")) {
    layered_map_program_ =
        gl::linkProgram("AugmentLayeredShadowMaps", kLayeredMapVertex, kDepthFragment);
  }
  panorama_program_ =
      gl::linkProgram("AugmentPanorama", gl::kFullScreenTriangleVertex, kPanoramaFragment);
  hidden_program_ = gl::linkProgram(
      "AugmentHiddenLight", gl::kFullScreenTriangleVertex,
      join("#version 450 core\n#define LAYERED 0\n", kCommonGlsl, kHiddenFragment).c_str());
  if (layered_map_program_ != 0) {
    layered_hidden_program_ = gl::linkProgram(
        "AugmentLayeredHiddenLight", kLayeredHiddenVertex,
        join("#version 450 core\n#define LAYERED 1\n", kCommonGlsl, kHiddenFragment).c_str());
    glm::vec3 faces[3][6];
    for (int face = 0; face < 6; ++face) {
      const RenderScene::CubeFace c = RenderScene::cubeFace(face);
      faces[0][face] = c.right;
      faces[1][face] = c.up;
      faces[2][face] = c.forward;
    }
    for (int k = 0; k < 3; ++k) {
      glProgramUniform3fv(layered_hidden_program_, 40 + 6 * k, 6, &faces[k][0][0]);
    }
  }
  glCreateFramebuffers(1, &hidden_fbo_);
  glCreateVertexArrays(1, &empty_vao_);
  glCreateBuffers(1, &shadow_buffer_);
  glCreateBuffers(1, &occluder_buffer_);
  glCreateBuffers(1, &occluding_buffer_);
  glCreateBuffers(1, &light_tile_buffer_);
  glCreateQueries(GL_TIMESTAMP, 5, queries_);
}

AugmentRenderer::~AugmentRenderer() {
  for (GLuint p : {surface_program_,
                   coverage_program_,
                   fast_object_program_[0],
                   fast_object_program_[1],
                   accurate_object_program_[0],
                   accurate_object_program_[1],
                   room_surface_program_,
                   indirect_loss_program_,
                   visibility_program_,
                   light_loss_program_[0],
                   light_loss_program_[1],
                   light_loss_screen_program_[0],
                   light_loss_screen_program_[1],
                   exact_program_,
                   upsample_program_,
                   depth_program_,
                   volume_depth_program_,
                   map_program_,
                   layered_map_program_,
                   panorama_program_,
                   hidden_program_,
                   layered_hidden_program_}) {
    glDeleteProgram(p);
  }
  glDeleteFramebuffers(1, &hidden_fbo_);
  glDeleteVertexArrays(1, &empty_vao_);
  glDeleteVertexArrays(1, &volume_vao_);
  glDeleteBuffers(1, &volume_buffer_);
  glDeleteBuffers(1, &shadow_buffer_);
  glDeleteBuffers(1, &occluder_buffer_);
  glDeleteBuffers(1, &occluding_buffer_);
  glDeleteBuffers(1, &light_tile_buffer_);
  glDeleteTextures(1, &object_views_);
  glDeleteTextures(1, &shadow_maps_);
  glDeleteFramebuffers(1, &shadow_fbo_);
  glDeleteTextures(1, &face_overlay_);
  glDeleteTextures(1, &face_shadow_);
  glDeleteQueries(5, queries_);
}

void AugmentRenderer::setPassLight(GLuint program, const std::array<int, 6>& locations,
                                   const RenderScene& scene, int light) const {
  const RenderLight& l = scene.lights()[static_cast<size_t>(light)];
  const LightFrustum& map = light_frusta_[static_cast<size_t>(light)];
  glProgramUniform4f(program, locations[0], l.centre.x, l.centre.y, l.centre.z, l.area_m2);
  glProgramUniform4f(program, locations[1], l.normal.x, l.normal.y, l.normal.z, 0.0f);
  glProgramUniform4f(program, locations[2], l.radiance.x, l.radiance.y, l.radiance.z, 0.0f);
  glProgramUniformMatrix4fv(program, locations[3], 1, GL_FALSE, &map.clip_from_world[0][0]);
  glProgramUniform4fv(program, locations[4], 1, &map.params[0]);
  glProgramUniform4fv(program, locations[5], 1, &map.eye[0]);
}

void AugmentRenderer::beginTimers() { glQueryCounter(queries_[0], GL_TIMESTAMP); }
void AugmentRenderer::stamp(int index) { glQueryCounter(queries_[index], GL_TIMESTAMP); }

void AugmentRenderer::endTimers(int lights) {
  GLuint64 t[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 5; ++i) glGetQueryObjectui64v(queries_[i], GL_QUERY_RESULT, &t[i]);
  const auto ms = [&](int a, int b) { return t[b] > t[a] ? (t[b] - t[a]) * 1e-6 : 0.0; };
  timings_.shadow_maps_ms = ms(0, 1);
  timings_.objects_ms = ms(1, 2);
  timings_.shadows_ms = ms(2, 3);
  timings_.composite_ms = ms(3, 4);
  timings_.total_ms = ms(0, 4);
  timings_.lights = lights;
}

void AugmentRenderer::bindCommon(const RenderScene& scene, GLuint program, int light_count,
                                 int shadow_count, bool soft_shadows) const {
  glProgramUniform1i(program, kLightCount, light_count);
  glProgramUniform1i(program, kShadowCount, shadow_count);
  const glm::ivec3 size = scene.volumeSize();
  glProgramUniform3i(program, kVolumeSize, size.x, size.y, size.z);
  const glm::vec3 origin = scene.volumeOrigin(), spacing = scene.volumeSpacing();
  glProgramUniform3fv(program, kVolumeOrigin, 1, &origin[0]);
  glProgramUniform3fv(program, kVolumeSpacing, 1, &spacing[0]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, scene.lightBuffer());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, shadow_buffer_);
  glBindBufferBase(GL_UNIFORM_BUFFER, 2, occluder_buffer_);
  glBindBufferBase(GL_UNIFORM_BUFFER, 3, occluding_buffer_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, light_tile_buffer_);
  glProgramUniform1i(program, kOccludingCount, occluding_count_);
  glProgramUniform1i(program, kHardShadows, soft_shadows ? 0 : 1);
  glBindTextureUnit(7, object_views_);
  glBindTextureUnit(0, scene.latlongTexture());
  glBindTextureUnit(1, scene.realShadowTexture());
  glBindTextureUnit(2, shadow_maps_);
  glBindTextureUnit(3, scene.volumeTexture());
}

glm::ivec2 AugmentRenderer::lightTiles(const glm::mat4& clip_from_world, int width, int height,
                                       int shadow_count) {
  const int tiles_x = (width + kLightTile - 1) / kLightTile;
  const int tiles_y = (height + kLightTile - 1) / kLightTile;
  const int words = std::max((shadow_count + 31) / 32, 1);
  std::vector<uint32_t> masks(static_cast<size_t>(tiles_x) * tiles_y * words, 0u);
  for (int i = 0; i < shadow_count && i < static_cast<int>(light_frusta_.size()); ++i) {
    const glm::vec4 r =
        ndcRectangle(light_frusta_[static_cast<size_t>(i)].corners, clip_from_world);
    if (r.x > r.z || r.y > r.w) continue;
    // The tiles of the pixels the rectangle touches, a pixel wider on each side.
    const auto tileOf = [](float ndc, int size, int tiles, float widen) {
      const float pixel = (ndc * 0.5f + 0.5f) * static_cast<float>(size) + widen;
      return std::clamp(static_cast<int>(std::floor(pixel / kLightTile)), 0, tiles - 1);
    };
    const int x0 = tileOf(r.x, width, tiles_x, -1.0f), x1 = tileOf(r.z, width, tiles_x, 1.0f);
    const int y0 = tileOf(r.y, height, tiles_y, -1.0f), y1 = tileOf(r.w, height, tiles_y, 1.0f);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        masks[(static_cast<size_t>(y) * tiles_x + x) * words + static_cast<size_t>(i / 32)] |=
            1u << (i % 32);
      }
    }
  }
  glNamedBufferData(light_tile_buffer_, static_cast<GLsizeiptr>(masks.size() * sizeof(uint32_t)),
                    masks.data(), GL_DYNAMIC_DRAW);
  return {tiles_x, words};
}

void AugmentRenderer::renderShadowMaps(const RenderScene& scene,
                                       const std::vector<AugmentObject>& objects, int count,
                                       int resolution) {
  const int layers = std::max(count, 1);
  if (shadow_map_resolution_ != resolution || shadow_map_layers_ < layers) {
    glDeleteTextures(1, &shadow_maps_);
    glDeleteFramebuffers(1, &shadow_fbo_);
    // Depth alone, read back as kCommonGlsl's axisFromMapDepth says: no colour copy of the
    // depth to clear and write (about half the maps' memory), no fragment shader.
    glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &shadow_maps_);
    glTextureStorage3D(shadow_maps_, 1, GL_DEPTH_COMPONENT32F, resolution, resolution, layers);
    glTextureParameteri(shadow_maps_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(shadow_maps_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    // Beyond the map (a receiver in the outer penumbra, its search reaching past the edge) the
    // far plane: nothing there blocks.
    const float far[4] = {1.0f, 1.0f, 1.0f, 1.0f};
    glTextureParameteri(shadow_maps_, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
    glTextureParameteri(shadow_maps_, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
    glTextureParameterfv(shadow_maps_, GL_TEXTURE_BORDER_COLOR, far);
    glTextureParameteri(shadow_maps_, GL_TEXTURE_COMPARE_MODE, GL_NONE);
    glCreateFramebuffers(1, &shadow_fbo_);
    glNamedFramebufferDrawBuffer(shadow_fbo_, GL_NONE);
    glNamedFramebufferReadBuffer(shadow_fbo_, GL_NONE);
    shadow_map_resolution_ = resolution;
    shadow_map_layers_ = layers;
  }
  glm::vec3 centre(0.0f);
  float radius = 0.0f;
  const bool any = objectsSphere(objects, &centre, &radius);
  const float room = glm::length(scene.boundsMax() - scene.boundsMin()) + 1.0f;
  glUseProgram(map_program_);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glViewport(0, 0, resolution, resolution);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, shadow_fbo_);
  light_frusta_.assign(static_cast<size_t>(count), LightFrustum{});
  for (int i = 0; i < count && any; ++i) {
    const RenderLight& light = scene.lights()[static_cast<size_t>(i)];
    const glm::vec3 eye = light.centre + 0.01f * light.normal;
    const glm::vec3 to_objects = centre - eye;
    const float d = glm::length(to_objects);
    const float disk = std::sqrt(light.area_m2 / kPiF);
    glm::vec3 forward;
    float tan_half, near, far, tan_outer;
    if (d > 1.02f * radius) {
      // A frustum just around the objects' sphere: every texel on them.
      forward = to_objects / d;
      const float half = std::asin(std::min(radius / d, 0.9999f));
      tan_half = std::tan(std::min(half * 1.02f, glm::radians(85.0f)));
      near = std::max(d - radius, 1e-3f) * 0.98f;
      far = d + radius;
      // The outer penumbra: inside the lines from the disk's far edge past the sphere's, which
      // leave the axis at an angle of about (radius + disk) / d.
      const float outer = std::asin(std::min((radius + disk) / d, 0.9999f));
      tan_outer = std::max(std::tan(std::min(outer * 1.02f, glm::radians(85.0f))), tan_half);
    } else {
      // The light lies in the objects' sphere (touching or inside an object): its hemisphere.
      forward = light.normal;
      tan_half = std::tan(glm::radians(80.0f));
      near = 1e-3f;
      far = room;
      tan_outer = tan_half;
    }
    const glm::vec3 side = anyPerpendicular(forward);
    const glm::mat4 view = glm::lookAt(eye, eye + forward, side);
    const glm::mat4 projection = glm::perspective(2.0f * std::atan(tan_half), 1.0f, near, far);
    // The part of the map's frustum the room can hold (lightTiles): up to a little beyond the
    // room's farthest corner along the axis. (For a light straight above the objects that corner
    // is in the floor's plane; what keeps the floor's pixels marked there is the far face drawn at
    // the far plane's depth, kVolumeVertex: the margin alone had not.)
    float deepest = near;
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec3 c = boxCorner(scene.boundsMin(), scene.boundsMax(), corner);
      deepest = std::max(deepest, glm::dot(c - eye, forward));
    }
    deepest = 1.01f * deepest + 0.05f;
    const glm::vec3 other = glm::cross(forward, side);
    LightFrustum& frustum = light_frusta_[static_cast<size_t>(i)];
    // Octagons around circles (a fifth fewer pixels for the lights' passes than squares): at the
    // near plane around the map's cone, at the far side around the outer penumbra, whose radius
    // there is about the distance times tan_outer less the disk's radius. Between the two, the
    // frustum holds both the map's cone and the outer penumbra (each grows linearly with the
    // distance, and the frustum's radius is the line between theirs at its ends). The shaders'
    // test (kCommonGlsl's inMapOctagon) is the looser cone of tan_outer from the light's centre.
    constexpr float kCut = 0.41421356f;  // tan(22.5 degrees)
    constexpr float kOctagon[8][2] = {{1, kCut},   {kCut, 1},   {-kCut, 1}, {-1, kCut},
                                      {-1, -kCut}, {-kCut, -1}, {kCut, -1}, {1, -kCut}};
    const float far_radius = std::max(tan_half * deepest, tan_outer * deepest - disk);
    for (size_t k = 0; k < kFrustumCorners; ++k) {
      const float depth = k < 8 ? near : deepest;
      const float r = k < 8 ? tan_half * near : far_radius;
      const float u = kOctagon[k % 8][0], v = kOctagon[k % 8][1];
      frustum.corners[k] = eye + depth * forward + r * (u * side + v * other);
    }
    frustum.clip_from_world = projection * view;
    frustum.params = glm::vec4(near, tan_half, disk, far);
    frustum.eye = glm::vec4(eye, tan_outer / tan_half);
  }
  // The shaders' copy of the maps' cameras (zeros without objects: no light's map is read then).
  std::vector<GpuShadowMap> maps(static_cast<size_t>(layers));
  for (size_t i = 0; i < light_frusta_.size(); ++i) {
    const LightFrustum& f = light_frusta_[i];
    maps[i] = GpuShadowMap{f.clip_from_world, f.params, f.eye};
  }
  glNamedBufferData(shadow_buffer_, static_cast<GLsizeiptr>(maps.size() * sizeof(GpuShadowMap)),
                    maps.data(), GL_DYNAMIC_DRAW);
  // Which objects' proxies cull their faces turned away: closed ones with every light's map eye
  // outside them (outside the sphere around them, a little widened).
  std::vector<char> cull(objects.size(), 0);
  for (size_t k = 0; k < objects.size(); ++k) {
    const AugmentObject& o = objects[k];
    if (o.mesh == nullptr || !o.mesh->shadowProxyClosed()) continue;
    const glm::vec4 s = o.mesh->boundingSphere();
    const glm::vec3 middle = glm::vec3(o.world_from_object * glm::vec4(glm::vec3(s), 1.0f));
    const float reach = 1.01f * s.w * glm::length(glm::vec3(o.world_from_object[0])) + 1e-3f;
    cull[k] = 1;
    for (const LightFrustum& f : light_frusta_) {
      if (glm::distance(glm::vec3(f.eye), middle) <= reach) cull[k] = 0;
    }
  }
  // The maps: every layer cleared and drawn at once where the driver can pick the layer in the
  // vertex shader (on llvmpipe a framebuffer per layer had cost a third of the maps' time),
  // else a layer at a time.
  const float one = 1.0f;
  if (any && count > 0 && layered_map_program_ != 0 && layered_maps_) {
    glNamedFramebufferTexture(shadow_fbo_, GL_DEPTH_ATTACHMENT, shadow_maps_, 0);
    glClearNamedFramebufferfv(shadow_fbo_, GL_DEPTH, 0, &one);
    glUseProgram(layered_map_program_);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, shadow_buffer_);
    drawObjectShadowProxies(layered_map_program_, objects, cull, count);
  } else {
    glUseProgram(map_program_);
    for (int i = 0; i < count && any; ++i) {
      glNamedFramebufferTextureLayer(shadow_fbo_, GL_DEPTH_ATTACHMENT, shadow_maps_, 0, i);
      glClearNamedFramebufferfv(shadow_fbo_, GL_DEPTH, 0, &one);
      const glm::mat4& clip_from_world = light_frusta_[static_cast<size_t>(i)].clip_from_world;
      glProgramUniformMatrix4fv(map_program_, kClipFromWorld, 1, GL_FALSE, &clip_from_world[0][0]);
      drawObjectShadowProxies(map_program_, objects, cull, 1);
    }
  }

  // The objects as occluders of the indirect light, and the room each one sees.
  std::vector<glm::vec4> occluders;
  std::vector<GpuOccludingObject> occluding;
  std::vector<HiddenLight> hidden;
  std::vector<glm::vec3> eyes;
  for (const AugmentObject& o : objects) {
    if (o.mesh == nullptr || static_cast<int>(eyes.size()) >= kMaxOccludingObjects) continue;
    const float scale = glm::length(glm::vec3(o.world_from_object[0]));
    const glm::vec3 middle = 0.5f * (o.mesh->boundsMin() + o.mesh->boundsMax());
    const glm::vec3 eye = glm::vec3(o.world_from_object * glm::vec4(middle, 1.0f));
    GpuOccludingObject g;
    g.eye = glm::vec4(eye, 1.0f);
    g.spheres = glm::ivec4(static_cast<int>(occluders.size()),
                           static_cast<int>(o.mesh->occluders().size()), 0, 0);
    // The spheres, and the one that stands for them from afar: the r^2-weighted centre, the
    // summed r^2 (what their sum of r^2 / d^2 tends to).
    glm::vec3 weighted(0.0f);
    float r2 = 0.0f;
    for (const glm::vec4& sphere : o.mesh->occluders()) {
      const glm::vec3 at = glm::vec3(o.world_from_object * glm::vec4(glm::vec3(sphere), 1.0f));
      const float r = sphere.w * scale;
      occluders.emplace_back(at, r);
      weighted += r * r * at;
      r2 += r * r;
    }
    g.far_sphere = r2 > 0.0f ? glm::vec4(weighted / r2, std::sqrt(r2)) : glm::vec4(eye, 0.0f);
    // The bounding sphere of the spheres (the near region is three of its radii).
    float bound = 0.0f;
    for (size_t k = static_cast<size_t>(g.spheres.x); k < occluders.size(); ++k) {
      bound = std::max(bound, glm::distance(glm::vec3(occluders[k]), eye) + occluders[k].w);
    }
    g.bound = glm::vec4(eye, bound);
    // The shaders' lookup of the volume without the important lights, done once, with the
    // important lights that have no shadow maps (else nothing would hide them): the radiance
    // (E_lm / A_l: A_0 = pi, A_1 = 2 pi / 3) and the object's own bounce of it.
    IrradianceSH sh = scene.volumeCoefficients(eye, /*unimportant_only=*/true);
    addUnshadowedLights(scene, count, eye, &sh);
    HiddenLight h;
    for (size_t k = 0; k < 4; ++k) {
      h.radiance[k] = glm::vec4(sh[k] * (k == 0 ? 1.0f / kPiF : 1.5f / kPiF), 0.0f);
    }
    for (size_t k = 0; k < 9; ++k) h.own[k] = glm::vec4(o.mesh->meanAlbedo() / kPiF * sh[k], 0.0f);
    occluding.push_back(g);
    hidden.push_back(h);
    eyes.push_back(eye);
  }
  occluding_count_ = static_cast<int>(occluding.size());
  // The uniform blocks' whole size (kCommonGlsl's arrays), the rest zeros.
  occluders.resize(kMaxOccluderSpheres, glm::vec4(0.0f));
  occluding.resize(kMaxOccludingObjects);
  glNamedBufferData(occluder_buffer_, static_cast<GLsizeiptr>(occluders.size() * sizeof(glm::vec4)),
                    occluders.data(), GL_DYNAMIC_DRAW);
  glNamedBufferData(occluding_buffer_,
                    static_cast<GLsizeiptr>(occluding.size() * sizeof(GpuOccludingObject)),
                    occluding.data(), GL_DYNAMIC_DRAW);
  const int views = std::max(static_cast<int>(eyes.size()), 1);
  if (object_views_layers_ < views) {
    glDeleteTextures(1, &object_views_);
    glCreateTextures(GL_TEXTURE_CUBE_MAP_ARRAY, 1, &object_views_);
    glTextureStorage3D(object_views_, 1, GL_RGBA32F, kObjectViewResolution, kObjectViewResolution,
                       views * 6);
    glTextureParameteri(object_views_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(object_views_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    object_views_layers_ = views;
  }
  // The distances into r alone (the colour mask holds for the draws and their clears), then the
  // hidden light into gba, a face at a time with the distance pass's cameras.
  glColorMask(GL_TRUE, GL_FALSE, GL_FALSE, GL_FALSE);
  (void)scene.renderRoomDistances(eyes, object_views_, kObjectViewResolution);
  glColorMask(GL_FALSE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDisable(GL_DEPTH_TEST);
  glViewport(0, 0, kObjectViewResolution, kObjectViewResolution);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, hidden_fbo_);
  glBindVertexArray(empty_vao_);
  const bool layered = layered_maps_ && layered_hidden_program_ != 0;
  if (layered) {
    // Each object's six faces in one draw, into a view of its cube's layers (on llvmpipe a
    // framebuffer per face had cost more than their pixels).
    glUseProgram(layered_hidden_program_);
    glProgramUniform1f(layered_hidden_program_, 3, static_cast<float>(kObjectViewResolution));
    for (size_t e = 0; e < eyes.size(); ++e) {
      GLuint view = 0;
      glGenTextures(1, &view);
      glTextureView(view, GL_TEXTURE_2D_ARRAY, object_views_, GL_RGBA32F, 0, 1,
                    static_cast<GLuint>(e) * 6, 6);
      glNamedFramebufferTexture(hidden_fbo_, GL_COLOR_ATTACHMENT0, view, 0);
      glProgramUniform4fv(layered_hidden_program_, 4, 4, &hidden[e].radiance[0][0]);
      glProgramUniform4fv(layered_hidden_program_, 8, 9, &hidden[e].own[0][0]);
      glDrawArraysInstanced(GL_TRIANGLES, 0, 3, 6);
      glNamedFramebufferTexture(hidden_fbo_, GL_COLOR_ATTACHMENT0, 0, 0);
      glDeleteTextures(1, &view);
    }
  }
  glUseProgram(hidden_program_);
  glProgramUniform1f(hidden_program_, 3, static_cast<float>(kObjectViewResolution));
  for (size_t e = 0; e < eyes.size() && !layered; ++e) {
    glProgramUniform4fv(hidden_program_, 4, 4, &hidden[e].radiance[0][0]);
    glProgramUniform4fv(hidden_program_, 8, 9, &hidden[e].own[0][0]);
    for (int face = 0; face < 6; ++face) {
      const RenderScene::CubeFace c = RenderScene::cubeFace(face);
      glNamedFramebufferTextureLayer(hidden_fbo_, GL_COLOR_ATTACHMENT0, object_views_, 0,
                                     static_cast<GLint>(e) * 6 + face);
      glProgramUniform3fv(hidden_program_, 0, 1, &c.right[0]);
      glProgramUniform3fv(hidden_program_, 1, 1, &c.up[0]);
      glProgramUniform3fv(hidden_program_, 2, 1, &c.forward[0]);
      glDrawArrays(GL_TRIANGLES, 0, 3);
    }
  }
  glBindVertexArray(0);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

bool AugmentRenderer::keepVisibility(const RenderScene& scene, Targets& t, const FaceKey& key,
                                     int shadow_count, bool soft_shadows) {
  if (shadow_count <= 0) return false;
  const int64_t texels = int64_t{t.coarse_width} * t.coarse_height * shadow_count;
  if (texels > kMaxKeptVisibilityTexels) return false;
  if (t.visibility_key == key && t.visibility_lights >= shadow_count) return true;
  if (t.visibility_layers < shadow_count) {
    glDeleteTextures(1, &t.visibility);
    glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, &t.visibility);
    glTextureStorage3D(t.visibility, 1, GL_RGBA32F, t.coarse_width, t.coarse_height, shadow_count);
    if (t.visibility_fbo == 0) glCreateFramebuffers(1, &t.visibility_fbo);
    t.visibility_layers = shadow_count;
  }
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.visibility_fbo);
  glViewport(0, 0, t.coarse_width, t.coarse_height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_BLEND);
  bindCommon(scene, visibility_program_, 0, shadow_count, soft_shadows);
  glUseProgram(visibility_program_);
  glBindVertexArray(empty_vao_);
  for (int i = 0; i < shadow_count; ++i) {
    glNamedFramebufferTextureLayer(t.visibility_fbo, GL_COLOR_ATTACHMENT0, t.visibility, 0, i);
    glProgramUniform1i(visibility_program_, kLight, i);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  t.visibility_key = key;
  t.visibility_lights = shadow_count;
  return true;
}

void AugmentRenderer::renderFace(const RenderScene& scene,
                                 const std::vector<AugmentObject>& objects,
                                 const AugmentSettings& settings, int shadow_count,
                                 const Face& face, Targets& t) {
  const GLuint overlay_fbo = t.overlay_fbo, shadow_fbo = t.shadow_fbo;
  const glm::mat3 world_from_view = glm::mat3(scene.pose().world_from_probe) * face.probe_from_view;
  const glm::vec3 eye(scene.pose().centre_in_world);
  glm::mat4 view_from_world(glm::transpose(world_from_view));
  view_from_world = view_from_world * glm::translate(glm::mat4(1.0f), -eye);
  const float room = glm::length(scene.boundsMax() - scene.boundsMin()) + 1.0f;
  const float aspect = static_cast<float>(face.width) / static_cast<float>(face.height);
  const glm::mat4 projection =
      glm::perspective(2.0f * std::atan(face.tan_half_fov_y), aspect, 0.01f, 2.0f * room);
  const glm::mat4 clip_from_world = projection * view_from_world;
  const glm::mat3 probe_from_world = glm::transpose(glm::mat3(scene.pose().world_from_probe));

  // 2. Overlay, only where the objects can be (the rest of it is cleared to nothing): their
  // coverage of each pixel's samples (multisampled, resolved), their surfaces at the pixels'
  // centres, then their colour from those, once per pixel. The room is drawn for its depth first
  // in both, a little behind its true depth: an object touching a wall or standing on the floor
  // (a face in the room's plane) wins over it instead of fighting it pixel by pixel.
  const glm::ivec4 box = objectsPixels(objects, clip_from_world, face.width, face.height);
  const float clear[4] = {0.0f, 0.0f, 0.0f, 0.0f}, one = 1.0f;
  glViewport(0, 0, face.width, face.height);
  glClearNamedFramebufferfv(overlay_fbo, GL_COLOR, 0, clear);
  glEnable(GL_SCISSOR_TEST);
  glScissor(box.x, box.y, std::max(box.z - box.x, 0), std::max(box.w - box.y, 0));
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  const glm::mat4 identity(1.0f);
  const auto drawRoomDepth = [&] {
    glUseProgram(depth_program_);
    glProgramUniformMatrix4fv(depth_program_, kClipFromWorld, 1, GL_FALSE, &clip_from_world[0][0]);
    glProgramUniformMatrix4fv(depth_program_, kWorldFromModel, 1, GL_FALSE, &identity[0][0]);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 4.0f);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    scene.drawRoom();
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDisable(GL_POLYGON_OFFSET_FILL);
  };
  // The coverage.
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.msaa_fbo);
  glClearNamedFramebufferfv(t.msaa_fbo, GL_COLOR, 0, clear);
  glClearNamedFramebufferfv(t.msaa_fbo, GL_DEPTH, 0, &one);
  drawRoomDepth();
  glUseProgram(coverage_program_);
  glProgramUniformMatrix4fv(coverage_program_, kClipFromWorld, 1, GL_FALSE, &clip_from_world[0][0]);
  drawObjectTriangles(coverage_program_, objects);
  // The surfaces.
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.surface_fbo);
  // Only the positions: the shading reads the other surfaces only where a position was drawn.
  glClearNamedFramebufferfv(t.surface_fbo, GL_COLOR, 0, clear);
  glClearNamedFramebufferfv(t.surface_fbo, GL_DEPTH, 0, &one);
  drawRoomDepth();
  glUseProgram(surface_program_);
  glProgramUniformMatrix4fv(surface_program_, kClipFromWorld, 1, GL_FALSE, &clip_from_world[0][0]);
  glProgramUniform3fv(surface_program_, kEye, 1, &eye[0]);
  for (const AugmentObject& o : objects) {
    if (o.mesh == nullptr) continue;
    glProgramUniformMatrix4fv(surface_program_, kWorldFromModel, 1, GL_FALSE,
                              &o.world_from_object[0][0]);
    const float scale = glm::length(glm::vec3(o.world_from_object[0]));
    glProgramUniform1f(surface_program_, kSelfBias, 0.01f * std::max(scale, 0.1f));
    glBindVertexArray(o.mesh->vao());
    for (const ObjectGpuMesh::Range& r : o.mesh->ranges()) {
      glProgramUniform3fv(surface_program_, kDiffuse, 1, &r.diffuse[0]);
      glProgramUniform3fv(surface_program_, kSpecular, 1, &r.specular[0]);
      glProgramUniform1f(surface_program_, kRoughness, r.roughness);
      glProgramUniform1i(surface_program_, kTextured, r.texture != 0 ? 1 : 0);
      if (r.texture != 0) glBindTextureUnit(4, r.texture);
      glDrawArrays(GL_TRIANGLES, r.first, r.count);
    }
  }
  glBindVertexArray(0);
  glDisable(GL_DEPTH_TEST);
  glBlitNamedFramebuffer(t.msaa_fbo, t.coverage_fbo, box.x, box.y, box.z, box.w, box.x, box.y,
                         box.z, box.w, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  // The colour.
  const int light_count = settings.mode == ShadingMode::kAccurate ? scene.lightCount() : 0;
  const int specular = anySpecular(objects) ? 1 : 0;
  const GLuint object_program = settings.mode == ShadingMode::kAccurate
                                    ? accurate_object_program_[specular]
                                    : fast_object_program_[specular];
  bindCommon(scene, object_program, light_count, shadow_count, settings.soft_shadows);
  glUseProgram(object_program);
  glProgramUniform3fv(object_program, kEye, 1, &eye[0]);
  glProgramUniformMatrix3fv(object_program, kProbeFromWorld, 1, GL_FALSE, &probe_from_world[0][0]);
  for (int k = 0; k < 4; ++k) glBindTextureUnit(9 + k, t.surfaces[k]);
  glBindTextureUnit(13, t.coverage);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, overlay_fbo);
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_DEPTH_TEST);
  stamp(2);

  // 3. Shadow layer: the objects' depth, then the room's lost light where it is visible; at
  // 1 / scale of the view's pixels and upsampled (kUpsampleFragmentMain) when scale > 1.
  const auto drawObjectsDepth = [&] {
    glUseProgram(depth_program_);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    drawObjectTriangles(depth_program_, objects);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  };
  const glm::ivec2 tile_grid = lightTiles(clip_from_world, face.width, face.height, shadow_count);
  // view_pixels_per_pixel: the size of the pass's pixel in the view's (the coarse layer's is
  // larger).
  const auto drawRoomWith = [&](GLuint program, glm::vec2 view_pixels_per_pixel) {
    bindCommon(scene, program, light_count, shadow_count, settings.soft_shadows);
    glUseProgram(program);
    const glm::vec2 tile_from_pixel = view_pixels_per_pixel / static_cast<float>(kLightTile);
    glProgramUniform2fv(program, kTileFromPixel, 1, &tile_from_pixel[0]);
    glProgramUniform2iv(program, kTileGrid, 1, &tile_grid[0]);
    glProgramUniformMatrix4fv(program, kClipFromWorld, 1, GL_FALSE, &clip_from_world[0][0]);
    glProgramUniformMatrix4fv(program, kWorldFromModel, 1, GL_FALSE, &identity[0][0]);
    glProgramUniform3fv(program, kEye, 1, &eye[0]);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 4.0f);  // as in the overlay: an object's face in a wall hides it
    scene.drawRoom();
    glDisable(GL_POLYGON_OFFSET_FILL);
  };
  const bool lost_light = shadow_count > 0 || occluding_count_ > 0;
  const glm::vec2 coarse_size(static_cast<float>(t.coarse_width),
                              static_cast<float>(t.coarse_height));
  if (lost_light) {
    // The room's surfaces at the coarse pixels, without the objects: drawn when the view changes,
    // kept while it stays.
    const FaceKey key{scene.id(), face.probe_from_view, face.tan_half_fov_y};
    const bool same_view = key == t.last_key;
    t.last_key = key;
    glViewport(0, 0, t.coarse_width, t.coarse_height);
    if (!(t.room_key == key)) {
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.room_fbo);
      for (int k = 0; k < 3; ++k) glClearNamedFramebufferfv(t.room_fbo, GL_COLOR, k, clear);
      glClearNamedFramebufferfi(t.room_fbo, GL_DEPTH_STENCIL, 0, 1.0f, 0);
      glUseProgram(room_surface_program_);
      glProgramUniformMatrix4fv(room_surface_program_, kClipFromWorld, 1, GL_FALSE,
                                &clip_from_world[0][0]);
      glProgramUniformMatrix4fv(room_surface_program_, kWorldFromModel, 1, GL_FALSE,
                                &identity[0][0]);
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(1.0f, 4.0f);  // as in the overlay: an object's face in a wall hides it
      scene.drawRoom();
      glDisable(GL_POLYGON_OFFSET_FILL);
      t.room_key = key;
    }
    // The layer's depth: the room's, then the objects' where they are nearer, their pixels marked
    // in the stencil: the passes below leave them out (every light's frustum holds the whole
    // objects).
    glBlitNamedFramebuffer(t.room_fbo, t.coarse_light_fbo, 0, 0, t.coarse_width, t.coarse_height, 0,
                           0, t.coarse_width, t.coarse_height,
                           GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.coarse_light_fbo);
    glClearNamedFramebufferfv(t.coarse_light_fbo, GL_COLOR, 0, clear);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, kObjectStencil, 0xff);
    glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    drawObjectsDepth();
    for (int k = 0; k < 3; ++k) glBindTextureUnit(14 + k, t.coarse_surfaces[k]);
    // The indirect light lost at the room's pixels the objects leave.
    glStencilFunc(GL_EQUAL, 0, kObjectStencil);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glDisable(GL_DEPTH_TEST);
    bindCommon(scene, indirect_loss_program_, light_count, shadow_count, settings.soft_shadows);
    glUseProgram(indirect_loss_program_);
    glProgramUniform3fv(indirect_loss_program_, kEye, 1, &eye[0]);
    glBindVertexArray(empty_vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glDisable(GL_STENCIL_TEST);
    // The lights' visibility past the room, from the view's second frame on (not while it turns).
    const int kept =
        same_view && keepVisibility(scene, t, key, shadow_count, settings.soft_shadows) ? 1 : 0;
    kept_visibility_ = kept == 1;
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.coarse_light_fbo);
    glViewport(0, 0, t.coarse_width, t.coarse_height);
    glEnable(GL_DEPTH_TEST);
    glStencilFunc(GL_ALWAYS, 0, 0xff);
    std::vector<glm::vec4> volumes;
    std::vector<glm::ivec3> volume_range(static_cast<size_t>(shadow_count), glm::ivec3(-1, 0, 0));
    for (int i = 0; i < shadow_count && i < static_cast<int>(light_frusta_.size()); ++i) {
      const int first = static_cast<int>(volumes.size());
      const int facing = appendFrustumFaces(light_frusta_[static_cast<size_t>(i)].corners, eye,
                                            clip_from_world, &volumes);
      if (facing > 0) {
        volume_range[static_cast<size_t>(i)] =
            glm::ivec3(first, facing, static_cast<int>(volumes.size()) - first - facing);
      }
    }
    glNamedBufferData(volume_buffer_, static_cast<GLsizeiptr>(volumes.size() * sizeof(glm::vec4)),
                      volumes.data(), GL_STREAM_DRAW);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, t.coarse_light_fbo);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    glEnable(GL_BLEND);
    glBlendFunc(GL_ONE, GL_ONE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE);  // alpha: the distance from the eye
    const GLuint light_loss = light_loss_program_[kept];
    const GLuint light_loss_screen = light_loss_screen_program_[kept];
    bindCommon(scene, light_loss, light_count, shadow_count, settings.soft_shadows);
    bindCommon(scene, light_loss_screen, light_count, shadow_count, settings.soft_shadows);
    for (GLuint program : {light_loss, volume_depth_program_}) {
      glProgramUniformMatrix4fv(program, kClipFromWorld, 1, GL_FALSE, &clip_from_world[0][0]);
    }
    if (kept == 1) glBindTextureUnit(17, t.visibility);
    glEnable(GL_STENCIL_TEST);
    for (int i = 0; i < shadow_count && i < static_cast<int>(light_frusta_.size()); ++i) {
      const glm::ivec3 range = volume_range[static_cast<size_t>(i)];
      if (range.x >= 0) {
        glBindVertexArray(volume_vao_);
        // The faces turned away that lie behind the room's surface mark its pixels (stencil)...
        glUseProgram(volume_depth_program_);
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glDepthFunc(GL_GREATER);
        glStencilFunc(GL_EQUAL, kLightStencil, kObjectStencil);
        glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
        glStencilMask(kLightStencil);
        glDrawArrays(GL_TRIANGLES, range.x + range.y, range.z);
        // ... and the facing ones in front of it, there, shade them (clearing the marks).
        glUseProgram(light_loss);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE);
        glDepthFunc(GL_LEQUAL);
        glStencilFunc(GL_EQUAL, kLightStencil, kLightStencil);
        glStencilOp(GL_ZERO, GL_ZERO, GL_ZERO);
        glProgramUniform1i(light_loss, kLight, i);
        setPassLight(light_loss, light_loss_locations_[kept], scene, i);
        glDrawArrays(GL_TRIANGLES, range.x, range.y);
        glStencilFunc(GL_ALWAYS, 0, 0xff);
        glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
        glStencilMask(0xff);
        continue;
      }
      const glm::vec4 r =
          ndcRectangle(light_frusta_[static_cast<size_t>(i)].corners, clip_from_world);
      if (r.x > r.z || r.y > r.w) continue;
      const glm::ivec2 lo =
          glm::max(glm::ivec2(glm::floor((glm::vec2(r.x, r.y) * 0.5f + 0.5f) * coarse_size)) - 1,
                   glm::ivec2(0));
      const glm::ivec2 hi =
          glm::ivec2(glm::ceil((glm::vec2(r.z, r.w) * 0.5f + 0.5f) * coarse_size)) + 1;
      glEnable(GL_SCISSOR_TEST);
      glScissor(lo.x, lo.y, std::max(hi.x - lo.x, 0), std::max(hi.y - lo.y, 0));
      glDisable(GL_DEPTH_TEST);
      glDisable(GL_STENCIL_TEST);
      glUseProgram(light_loss_screen);
      glProgramUniform1i(light_loss_screen, kLight, i);
      setPassLight(light_loss_screen, light_loss_screen_locations_[kept], scene, i);
      glBindVertexArray(empty_vao_);
      glDrawArrays(GL_TRIANGLES, 0, 3);
      glEnable(GL_DEPTH_TEST);
      glEnable(GL_STENCIL_TEST);
      glDisable(GL_SCISSOR_TEST);
    }
    glDisable(GL_STENCIL_TEST);
    glBindVertexArray(0);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
  }
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, shadow_fbo);
  glViewport(0, 0, face.width, face.height);
  glClearNamedFramebufferfv(shadow_fbo, GL_COLOR, 0, clear);
  glClearNamedFramebufferfi(shadow_fbo, GL_DEPTH_STENCIL, 0, 1.0f, 0);
  drawObjectsDepth();
  if (lost_light) {
    // The room's depth first, so that each pass below shades only its nearest surface (a
    // discarded fragment writes no depth).
    drawRoomDepth();
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_FALSE);
    glEnable(GL_STENCIL_TEST);
    glBindTextureUnit(8, t.coarse);
    glProgramUniform2f(upsample_program_, kToCoarse,
                       static_cast<float>(t.coarse_width) / static_cast<float>(face.width),
                       static_cast<float>(t.coarse_height) / static_cast<float>(face.height));
    glStencilFunc(GL_ALWAYS, 1, 0xff);
    glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    drawRoomWith(upsample_program_, glm::vec2(1.0f));
    glStencilFunc(GL_EQUAL, 0, 0xff);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    drawRoomWith(exact_program_, glm::vec2(1.0f));
    glStencilFunc(GL_ALWAYS, 0, 0xff);
    glDisable(GL_STENCIL_TEST);
    glDepthMask(GL_TRUE);
    glDepthFunc(GL_LESS);
  }
  glDisable(GL_DEPTH_TEST);
  stamp(3);
}

AugmentLayers AugmentRenderer::renderLayers(const RenderScene& scene,
                                            const std::vector<AugmentObject>& objects,
                                            const AugmentSettings& settings,
                                            const ViewCamera& camera, int width, int height) {
  RELUME_REQUIRE(width > 0 && height > 0,
                 "view size " + std::to_string(width) + "x" + std::to_string(height));
  const bool any = std::any_of(objects.begin(), objects.end(),
                               [](const AugmentObject& o) { return o.mesh != nullptr; });
  kept_visibility_ = false;
  if (settings.before || !any) {
    timings_ = AugmentTimings{};
    return {};
  }
  GLint previous_framebuffer = 0, previous_viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous_framebuffer);
  glGetIntegerv(GL_VIEWPORT, previous_viewport);
  const int samples = std::clamp(settings.samples, 1, 8);
  const int scale = resolvedShadowScale(settings.shadow_scale, camera.focalPixels(height));
  if (!view_targets_ || view_targets_->width != width || view_targets_->height != height ||
      view_targets_->samples != samples || view_targets_->scale != scale) {
    view_targets_ = std::make_unique<Targets>(width, height, samples, scale);
  }
  const int shadow_count = shadowedLights(settings, scene);
  beginTimers();
  renderShadowMaps(scene, objects, shadow_count, std::clamp(settings.shadow_resolution, 16, 4096));
  stamp(1);
  Face face;
  face.probe_from_view = camera.probeFromView();
  face.tan_half_fov_y = std::tan(glm::radians(std::clamp(camera.fov_y_deg, 1.0f, 170.0f)) * 0.5f);
  face.width = width;
  face.height = height;
  renderFace(scene, objects, settings, shadow_count, face, *view_targets_);
  stamp(4);
  endTimers(shadow_count);
  timings_.shadow_scale = scale;
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(previous_framebuffer));
  glViewport(previous_viewport[0], previous_viewport[1], previous_viewport[2],
             previous_viewport[3]);
  return {view_targets_->overlay, view_targets_->shadow};
}

void AugmentRenderer::drawPanorama(const RenderScene& scene,
                                   const std::vector<AugmentObject>& objects,
                                   const AugmentSettings& settings, int width, int height) {
  RELUME_REQUIRE(width > 0 && height > 0,
                 "panorama size " + std::to_string(width) + "x" + std::to_string(height));
  GLint viewport[4] = {0, 0, 0, 0};
  glGetIntegerv(GL_VIEWPORT, viewport);
  GLint previous_framebuffer = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &previous_framebuffer);
  const bool any = std::any_of(objects.begin(), objects.end(),
                               [](const AugmentObject& o) { return o.mesh != nullptr; });
  const bool layers_on = any && !settings.before;
  // Faces of width / 4 (the panorama's equator resolution), widened by 1.5 texels on each side
  // so bilinear lookups at a face's edge stay inside it.
  const int size = std::clamp((width + 3) / 4, 16, 4096);
  const float tan_half = static_cast<float>(size) / static_cast<float>(size - 3);
  // Rows of face_from_probe: right, up, forward (probe frame); the view frame looks down -Z.
  const glm::vec3 forward[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  const glm::vec3 up[6] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 1, 0}, {0, -1, 0}};
  glm::mat3 face_from_probe[6];
  timings_ = AugmentTimings{};
  if (layers_on) {
    const int samples = std::clamp(settings.samples, 1, 8);
    const int scale =
        resolvedShadowScale(settings.shadow_scale, 0.5 * static_cast<double>(size) / tan_half);
    if (!face_targets_ || face_size_ != size || face_targets_->samples != samples ||
        face_targets_->scale != scale) {
      face_targets_ = std::make_unique<Targets>(size, size, samples, scale);
      glDeleteTextures(1, &face_overlay_);
      glDeleteTextures(1, &face_shadow_);
      for (GLuint* t : {&face_overlay_, &face_shadow_}) {
        glCreateTextures(GL_TEXTURE_2D_ARRAY, 1, t);
        glTextureStorage3D(*t, 1, GL_RGBA16F, size, size, 6);
        glTextureParameteri(*t, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTextureParameteri(*t, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTextureParameteri(*t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(*t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      }
      face_size_ = size;
    }
    const int shadow_count = shadowedLights(settings, scene);
    beginTimers();
    renderShadowMaps(scene, objects, shadow_count,
                     std::clamp(settings.shadow_resolution, 16, 4096));
    stamp(1);
    for (int f = 0; f < 6; ++f) {
      const glm::vec3 right = glm::cross(forward[f], up[f]);
      Face face;
      face.probe_from_view = glm::mat3(right, up[f], -forward[f]);
      face.tan_half_fov_y = tan_half;
      face.width = face.height = size;
      face_from_probe[f] = glm::transpose(glm::mat3(right, up[f], forward[f]));
      renderFace(scene, objects, settings, shadow_count, face, *face_targets_);
      glCopyImageSubData(face_targets_->overlay, GL_TEXTURE_2D, 0, 0, 0, 0, face_overlay_,
                         GL_TEXTURE_2D_ARRAY, 0, 0, 0, f, size, size, 1);
      glCopyImageSubData(face_targets_->shadow, GL_TEXTURE_2D, 0, 0, 0, 0, face_shadow_,
                         GL_TEXTURE_2D_ARRAY, 0, 0, 0, f, size, size, 1);
    }
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(previous_framebuffer));
    glViewport(viewport[0], viewport[1], viewport[2], viewport[3]);
  }
  // 4. The composite, per panorama pixel.
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glUseProgram(panorama_program_);
  glProgramUniform2i(panorama_program_, 0, width, height);
  const bool exact = width == scene.mapWidth() && height == scene.mapHeight();
  glProgramUniform1i(panorama_program_, 1, exact ? 1 : 0);
  glProgramUniform1f(
      panorama_program_, 2,
      std::max(0.0f, std::log2(static_cast<float>(scene.mapWidth()) / static_cast<float>(width))));
  glProgramUniform1f(panorama_program_, 3, tan_half);
  glProgramUniform1i(panorama_program_, 4, layers_on ? 1 : 0);
  glProgramUniformMatrix3fv(panorama_program_, 5, 6, GL_FALSE, &face_from_probe[0][0][0]);
  glBindTextureUnit(0, scene.latlongTexture());
  glBindTextureUnit(5, face_overlay_);
  glBindTextureUnit(6, face_shadow_);
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  if (layers_on) {
    stamp(4);
    endTimers(shadowedLights(settings, scene));
    timings_.shadow_scale = face_targets_->scale;
  }
}

}  // namespace relume
