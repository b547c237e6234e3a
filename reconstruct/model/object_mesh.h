#pragma once
// Virtual objects for render mode (issue 11, "Virtual objects"): furniture imported from OBJ
// (with its MTL's diffuse colours and textures) or PLY, or a built-in sphere or box, as a
// triangle mesh in the object's own frame, ready for the renderer (render/) and for placing on a
// support (reconstruct/scene/object_placement.h).
//
// Object frame: metres, right-handed, Z up, after the import's units and up axis. Its origin is
// the centre of the bottom face of the mesh's bounding box, so an object placed at a point of the
// floor stands on it; yaw turns it about its own Z axis through that origin.
//
// A material has a diffuse albedo (linear RGB, the MTL's Kd; where it has a texture, the texture's
// linear texels replace it, as the furniture's own program, Sweet Home 3D, shows it: the bundled
// oak table's Kd is a dark brown meant for untextured views) and a glossy part: a specular colour
// and a roughness (0 is a mirror, 1 is matte; from the MTL's Ks and Ns: roughness = sqrt(2 / (Ns +
// 2))). Textures are read through reconstruct/io (PNG/JPEG are sRGB-decoded to linear). A PLY's
// colours (8-bit or float red, green, blue, read as sRGB-encoded like a texture's) become one
// material per colour: a face's own, else the mean of its corners' (so vertex colours are flat per
// face), quantised to at most 256 materials.
//
// Normals: the file's where a corner has one (OBJ `vn`, PLY nx/ny/nz), else area-weighted
// smooth normals over the faces around a vertex that meet across edges whose faces' normals
// differ by at most 60 degrees; a sharper edge splits the vertex (a box keeps flat faces).
// Corners are welded by their position (exact equality after units and up axis) to count open
// and non-manifold edges and to smooth across faces the file did not connect.
#include <filesystem>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "reconstruct/base/image.h"
#include "reconstruct/base/result.h"

namespace relume {

struct ObjectMaterial {
  std::string name;
  glm::vec3 diffuse{0.8f};   // albedo in [0, 1] per channel, linear
  glm::vec3 specular{0.0f};  // glossy reflectance, linear; 0: purely diffuse
  float roughness = 1.0f;    // [0, 1]; 0: mirror
  /// The diffuse texture (linear RGB, row 0 at the top as every Image), empty when none or when
  /// it could not be read (a warning); its file as the MTL named it, resolved against the OBJ's
  /// folder (empty when the texture is).
  Image texture;
  std::filesystem::path texture_path;
};

/// A coarser copy of an object's surface (makeShadowProxy below) for what only needs its shape
/// from afar: render mode draws it into the lights' shadow maps, once per light and frame, where
/// the object's own triangles would cost their count times the lights'. Corners are welded by
/// position, then edges collapsed in the order of their quadric error (OpenMesh's decimater)
/// while every removed point stays within a tolerance of the faces left (its Hausdorff module),
/// no face turns over and an open mesh's boundary vertices stay; then, beyond the tolerance,
/// until at most a number of triangles remain. Faces the decimater cannot hold (on non-manifold
/// edges) are kept as they are.
struct ShadowProxy {
  std::vector<glm::vec3> positions;  // object frame, metres
  std::vector<glm::uvec3> triangles;
  /// Its distance from the original surface, metres: the tolerance, a bound on the original's
  /// points' distance to it; beyond the tolerance, an estimate (makeShadowProxy).
  double error_m = 0.0;

  bool empty() const { return triangles.empty(); }
};

struct ObjectMesh {
  std::vector<glm::vec3> positions;  // object frame, metres
  std::vector<glm::vec3> normals;    // unit, one per position (the file's, else smoothed)
  /// One per position, or empty when the file has none; as in the file: (0, 0) the texture's
  /// bottom-left corner, v up (OBJ's and PLY's convention; the texture's row 0 is v = 1).
  std::vector<glm::vec2> uvs;
  std::vector<glm::uvec3> triangles;             // counter-clockwise seen from outside
  std::vector<int> triangle_material;            // per triangle, index into materials
  std::vector<ObjectMaterial> materials;         // at least one
  glm::vec3 bounds_min{0.0f}, bounds_max{0.0f};  // of the positions (bottom centre at origin)
  /// For the shadow maps; empty until made (loadObjectMesh makes it, in the background reader;
  /// the GPU upload makes it when it is empty).
  ShadowProxy shadow_proxy;

  int triangleCount() const { return static_cast<int>(triangles.size()); }
};

/// Which file axis points up in the room.
enum class UpAxis { kZ, kY };

struct ObjectImportOptions {
  /// File units to metres (0.01 for centimetres, as the bundled furniture is).
  double metres_per_unit = 1.0;
  UpAxis up = UpAxis::kZ;  // Y up: file (x, y, z) becomes (x, -z, y), front faces kept

  bool check() const;
  bool operator==(const ObjectImportOptions&) const = default;
};

struct ObjectImportReport {
  int triangles = 0;
  int degenerate_skipped = 0;  // zero-area faces left out
  int boundary_edges = 0;      // an open mesh (drawn as it is; warned)
  int non_manifold_edges = 0;  // edges with more than two faces (warned)
  int missing_textures = 0;    // textures the MTL names that cannot be read (each warned once)
  std::vector<std::string> warnings;  // each names the file, and the line or face
};

/// Reads an OBJ (+MTL, textures) or PLY (ascii or binary; per-vertex or per-face colours become
/// materials) object. Errors name the file and, for a malformed OBJ, the line: no triangles left
/// after dropping degenerate ones, indices out of range, non-finite coordinates, an object larger
/// than 100 m after scaling, unsupported extensions.
Expected<ObjectMesh> importObjectMesh(const std::filesystem::path& path,
                                      const ObjectImportOptions& options = {},
                                      ObjectImportReport* report = nullptr);

/// A UV sphere of the given radius (metres, > 0) and albedo resting on its origin: centre at
/// (0, 0, radius). `segments` around (>= 8); half as many rings.
ObjectMesh makeSphereObject(double radius_m, glm::vec3 albedo, int segments = 64);

/// An axis-aligned box of the given size (metres, each > 0) and albedo, flat-shaded (24
/// vertices), bottom face centred on the origin.
ObjectMesh makeBoxObject(glm::dvec3 size_m, glm::vec3 albedo);

/// Recomputes bounds_min/max from the positions.
void updateObjectBounds(ObjectMesh& mesh);

struct ShadowProxyOptions {
  // Of the bounding box's diagonal: about a texel of render mode's shadow maps (128 a side around
  // the object's bounding sphere). 0.2 % drew a ball's maps twice as slowly for the same error
  // against Cycles; 1 % made the ball's shadow error 3 % worse.
  double tolerance_fraction = 0.005;
  int max_triangles = 10000;  // beyond the tolerance, when more remain within it
};

ShadowProxy makeShadowProxy(const ObjectMesh& mesh, const ShadowProxyOptions& options = {});

/// Whether the proxy is a closed surface turned outward: every edge shared by exactly two of its
/// triangles, which run along it in opposite directions, and its enclosed volume positive
/// (counter-clockwise seen from outside). Seen from any point outside it, its nearest surface
/// along every ray is then a face turned towards that point, so its back faces can be culled.
bool isClosedOutward(const ShadowProxy& proxy);

}  // namespace relume
