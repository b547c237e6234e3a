#include "reconstruct/model/room_mesh.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include <glm/common.hpp>

#include "reconstruct/base/file_io.h"

namespace relume {
namespace {

using Key = std::array<double, 3>;  // an exact vertex position (canonical coordinates)

// Coordinates of one world axis, snapped together: a value within kCoincidentM of one already
// seen is replaced by it, so a box side flush with a wall, a box on a box and a face edge on a
// wall's foot all carry bit-identical numbers and vertices merge by exact position.
class Coordinates {
 public:
  double canonical(int axis, double value) {
    std::vector<double>& seen = values_[axis];
    for (double v : seen) {
      if (std::abs(v - value) <= kCoincidentM) return v;
    }
    seen.push_back(value);
    return value;
  }

 private:
  std::array<std::vector<double>, 3> values_;
};

// The two in-plane axes (u, v) of a plane normal to `n`, as room_model.h labels them.
std::array<int, 2> inPlaneAxes(int n) {
  if (n == 0) return {1, 2};
  if (n == 1) return {0, 2};
  return {0, 1};
}

struct Rect {
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  double area() const { return (u1 - u0) * (v1 - v0); }
  bool contains(double u, double v) const { return u > u0 && u < u1 && v > v0 && v < v1; }
};

std::optional<Rect> intersect(const Rect& a, const Rect& b) {
  const Rect r{std::max(a.u0, b.u0), std::min(a.u1, b.u1), std::max(a.v0, b.v0),
               std::min(a.v1, b.v1)};
  if (r.u1 - r.u0 <= kCoincidentM || r.v1 - r.v0 <= kCoincidentM) return std::nullopt;
  return r;
}

// A part of a sheet given to another primitive (a door on a wall, a rug on the floor).
struct Assignment {
  Rect rect;
  int primitive = -1;
  int material = 0;
};

// An axis-aligned rectangle on the plane x[n] = c whose visible side faces `facing` (+1: +n).
struct Sheet {
  int n = 2;
  double c = 0.0;
  int facing = 1;
  Rect rect;
  int primitive = -1;  // primitive id
  int material = 0;
  std::vector<Assignment> assigned;
  std::vector<Rect> hidden;  // parts facing a touching, opposite sheet: left out
  std::set<double> cuts_u, cuts_v;

  std::optional<Assignment> cellOwner(double u, double v) const {
    for (const Rect& h : hidden) {
      if (h.contains(u, v)) return std::nullopt;
    }
    for (auto it = assigned.rbegin(); it != assigned.rend(); ++it) {  // the last placed wins
      if (it->rect.contains(u, v)) return *it;
    }
    return Assignment{rect, primitive, material};
  }
  Key point(double u, double v) const {
    const auto [a, b] = inPlaneAxes(n);
    Key k{};
    k[n] = c;
    k[a] = u;
    k[b] = v;
    return k;
  }
  void addCut(std::set<double>& cuts, double x, double lo, double hi) {
    if (x >= lo && x <= hi) cuts.insert(x);
  }
  void addCuts(const Rect& r) {
    addCut(cuts_u, r.u0, rect.u0, rect.u1);
    addCut(cuts_u, r.u1, rect.u0, rect.u1);
    addCut(cuts_v, r.v0, rect.v0, rect.v1);
    addCut(cuts_v, r.v1, rect.v0, rect.v1);
  }
};

// Calls f(u0, u1, v0, v1) for each grid cell of the sheet.
template <class F>
void forEachCell(const Sheet& s, F&& f) {
  const std::vector<double> us(s.cuts_u.begin(), s.cuts_u.end());
  const std::vector<double> vs(s.cuts_v.begin(), s.cuts_v.end());
  for (size_t i = 0; i + 1 < us.size(); ++i) {
    for (size_t j = 0; j + 1 < vs.size(); ++j) f(us[i], us[i + 1], vs[j], vs[j + 1]);
  }
}

OpenMesh::Vec3d toVec(const Key& k) { return {k[0], k[1], k[2]}; }

struct Bounds {
  glm::dvec3 lo{std::numeric_limits<double>::infinity()};
  glm::dvec3 hi{-std::numeric_limits<double>::infinity()};
  void add(const glm::dvec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
};

}  // namespace

RoomMesh::RoomMesh() {
  mesh.add_property(material, "material");
  mesh.add_property(primitive, "primitive");
}

Expected<RoomMesh> buildRoomMesh(const RoomSolution& solution,
                                 const std::vector<Primitive>& primitives,
                                 const std::vector<MaterialGroup>& materials) {
  RoomMesh out;
  out.materials = materials;
  std::map<int, const Primitive*> by_id;
  for (const Primitive& p : primitives) by_id[p.id] = &p;
  const auto label = [&](int id) {
    const auto it = by_id.find(id);
    const std::string name = it == by_id.end() ? std::string() : it->second->name;
    return "primitive " + std::to_string(id) + (name.empty() ? "" : " ('" + name + "')");
  };

  // Step 1: the solved primitives, checked against the project's.
  const SolvedPrimitive* floor = nullptr;
  const SolvedPrimitive* ceiling = nullptr;
  for (const SolvedPrimitive& s : solution.primitives) {
    const auto it = by_id.find(s.id);
    if (it == by_id.end()) {
      return Error{"room mesh: solved " + label(s.id) + " is not in the project"};
    }
    if (it->second->kind != s.kind) {
      return Error{"room mesh: " + label(s.id) + " is a " + primitiveKindName(it->second->kind) +
                   " in the project but a " + primitiveKindName(s.kind) + " in the solution"};
    }
    const int m = it->second->material;
    if (m < 0 || static_cast<size_t>(m) >= materials.size()) {
      return Error{"room mesh: " + label(s.id) + ": material " + std::to_string(m) +
                   " does not exist (" + std::to_string(materials.size()) + " material groups)"};
    }
    if (s.kind == PrimitiveKind::kFloor) floor = &s;
    if (s.kind == PrimitiveKind::kCeiling) ceiling = &s;
  }
  const glm::dvec3 probe(0.0, 0.0, solution.probe_height.metres);

  // Step 2: the room's box. Along X and Y: the walls nearest the probe on each side, else the
  // extent of everything plus a margin (that side stays open). Up: the ceiling, else the top of
  // everything plus a margin.
  Bounds content;
  content.add(glm::dvec3(probe.x, probe.y, 0.0));
  content.add(probe);
  std::array<std::optional<double>, 2> wall_lo, wall_hi;
  for (const SolvedPrimitive& s : solution.primitives) {
    if (s.kind == PrimitiveKind::kCeiling) continue;
    if (s.kind != PrimitiveKind::kFloor || s.max.x > s.min.x) {
      content.add(s.min);
      content.add(s.max);
    }
    if (s.kind == PrimitiveKind::kWall) {
      const int a = static_cast<int>(s.wall_axis);
      if (a > 1) return Error{"room mesh: " + label(s.id) + " is a wall on axis Z"};
      const double d = s.offset.metres;
      if (d < probe[a] && (!wall_lo[a] || d > *wall_lo[a])) wall_lo[a] = d;
      if (d > probe[a] && (!wall_hi[a] || d < *wall_hi[a])) wall_hi[a] = d;
    }
  }
  Coordinates coords;
  glm::dvec3 room_lo, room_hi;
  for (int a = 0; a < 2; ++a) {
    room_lo[a] = coords.canonical(a, wall_lo[a] ? *wall_lo[a] : content.lo[a] - kOpenSideMarginM);
    room_hi[a] = coords.canonical(a, wall_hi[a] ? *wall_hi[a] : content.hi[a] + kOpenSideMarginM);
  }
  room_lo.z = coords.canonical(2, 0.0);
  room_hi.z =
      coords.canonical(2, ceiling ? ceiling->offset.metres : content.hi.z + kOpenSideMarginM);
  if (!(room_hi.z > room_lo.z + kCoincidentM)) {
    return Error{"room mesh: the ceiling is not above the floor (" + std::to_string(room_hi.z) +
                 " m)"};
  }

  // Step 3: the sheets.
  std::vector<Sheet> sheets;
  struct Volume {
    int id;
    glm::dvec3 lo, hi;
  };
  std::vector<Volume> boxes;        // as meshed: cut at the room's bounds, canonical coordinates
  std::map<int, size_t> top_sheet;  // box id -> its top's sheet
  std::map<int, size_t> wall_sheet;
  std::optional<size_t> floor_sheet, ceiling_sheet;
  const auto makeSheet = [&](int n, double c, int facing, double u0, double u1, double v0,
                             double v1, int id) {
    const auto [a, b] = inPlaneAxes(n);
    Sheet s;
    s.n = n;
    s.c = coords.canonical(n, c);
    s.facing = facing;
    s.rect = {coords.canonical(a, std::min(u0, u1)), coords.canonical(a, std::max(u0, u1)),
              coords.canonical(b, std::min(v0, v1)), coords.canonical(b, std::max(v0, v1))};
    s.primitive = id;
    s.material = by_id.at(id)->material;
    s.addCuts(s.rect);
    return s;
  };
  if (floor) {
    floor_sheet = sheets.size();
    sheets.push_back(makeSheet(2, 0.0, 1, room_lo.x, room_hi.x, room_lo.y, room_hi.y, floor->id));
  }
  if (ceiling) {
    ceiling_sheet = sheets.size();
    sheets.push_back(
        makeSheet(2, room_hi.z, -1, room_lo.x, room_hi.x, room_lo.y, room_hi.y, ceiling->id));
  }
  for (const SolvedPrimitive& s : solution.primitives) {
    if (s.kind != PrimitiveKind::kWall) continue;
    const int a = static_cast<int>(s.wall_axis), o = 1 - a;
    const double d = s.offset.metres;
    if (std::abs(d - probe[a]) <= kCoincidentM) {
      out.warnings.push_back(label(s.id) + ": the wall passes through the probe; left out");
      continue;
    }
    wall_sheet[s.id] = sheets.size();
    sheets.push_back(
        makeSheet(a, d, d > probe[a] ? -1 : 1, room_lo[o], room_hi[o], room_lo.z, room_hi.z, s.id));
  }
  for (const SolvedPrimitive& s : solution.primitives) {
    if (s.kind != PrimitiveKind::kBox) continue;
    glm::dvec3 lo = glm::min(s.min, s.max), hi = glm::max(s.min, s.max);
    // A box that reaches through a wall or the ceiling (a cabinet picked a centimetre taller
    // than the room) is cut at the room's bounds, so that it stays a dent in the shell.
    double outside = 0.0;
    for (int a = 0; a < 3; ++a) {
      outside = std::max({outside, room_lo[a] - lo[a], hi[a] - room_hi[a]});
      lo[a] = coords.canonical(a, std::clamp(lo[a], room_lo[a], room_hi[a]));
      hi[a] = coords.canonical(a, std::clamp(hi[a], room_lo[a], room_hi[a]));
    }
    if (hi.x - lo.x <= kCoincidentM || hi.y - lo.y <= kCoincidentM || hi.z - lo.z <= kCoincidentM) {
      out.warnings.push_back(label(s.id) + ": a box of zero size (or outside the room); left out");
      continue;
    }
    if (outside > kCoincidentM) {
      char text[96];
      std::snprintf(text, sizeof text, ": reaches %.3f m outside the room; cut at its bounds",
                    outside);
      out.warnings.push_back(label(s.id) + text);
    }
    boxes.push_back({s.id, lo, hi});
    // Six outward faces; the bottom is a sheet too, so that it and the support under it hide
    // each other where they touch (and a box that floats keeps its visible bottom).
    for (int n = 0; n < 3; ++n) {
      const auto [a, b] = inPlaneAxes(n);
      for (int side = 0; side < 2; ++side) {
        if (n == 2 && side == 1) top_sheet[s.id] = sheets.size();
        sheets.push_back(
            makeSheet(n, side ? hi[n] : lo[n], side ? 1 : -1, lo[a], hi[a], lo[b], hi[b], s.id));
      }
    }
  }
  // Rectangles re-assign the cells of their support.
  for (const SolvedPrimitive& s : solution.primitives) {
    if (s.kind != PrimitiveKind::kRectangle) continue;
    const SupportRef& support = by_id.at(s.id)->support;
    std::optional<size_t> target;
    switch (support.kind) {
      case SupportRef::Kind::kFloor:
        target = floor_sheet;
        break;
      case SupportRef::Kind::kCeiling:
        target = ceiling_sheet;
        break;
      case SupportRef::Kind::kWall:
        if (wall_sheet.count(support.primitive_id)) target = wall_sheet[support.primitive_id];
        break;
      case SupportRef::Kind::kBoxTop:
        if (top_sheet.count(support.primitive_id)) target = top_sheet[support.primitive_id];
        break;
    }
    if (!target) {
      out.warnings.push_back(label(s.id) + ": its support (" + supportKindName(support.kind) +
                             ") is not in the mesh; left out");
      continue;
    }
    Sheet& sheet = sheets[*target];
    const auto [a, b] = inPlaneAxes(sheet.n);
    const glm::dvec3 lo = glm::min(s.min, s.max), hi = glm::max(s.min, s.max);
    const std::optional<Rect> r =
        intersect(sheet.rect, Rect{coords.canonical(a, lo[a]), coords.canonical(a, hi[a]),
                                   coords.canonical(b, lo[b]), coords.canonical(b, hi[b])});
    if (!r) {
      out.warnings.push_back(label(s.id) + ": it does not overlap its support; left out");
      continue;
    }
    sheet.assigned.push_back({*r, s.id, by_id.at(s.id)->material});
    sheet.addCuts(*r);
  }
  // Sheets on one plane that face each other hide each other where they overlap; of two that
  // face the same way (boxes overlapping with a common side) the later hides its overlap.
  for (size_t i = 0; i < sheets.size(); ++i) {
    for (size_t j = i + 1; j < sheets.size(); ++j) {
      Sheet& s = sheets[i];
      Sheet& t = sheets[j];
      if (s.n != t.n || s.c != t.c) continue;
      const std::optional<Rect> r = intersect(s.rect, t.rect);
      if (!r) continue;
      if (s.facing != t.facing) {
        s.hidden.push_back(*r);
        s.addCuts(*r);
      }
      t.hidden.push_back(*r);
      t.addCuts(*r);
    }
  }
  // Boxes that overlap (picks a little off, or a bed pushed under a shelf) mesh as their union:
  // whatever lies inside another box is hidden.
  for (Sheet& s : sheets) {
    const auto [a, b] = inPlaneAxes(s.n);
    for (const Volume& v : boxes) {
      if (v.id == s.primitive || !(v.lo[s.n] < s.c && s.c < v.hi[s.n])) continue;
      if (const std::optional<Rect> r =
              intersect(s.rect, Rect{v.lo[a], v.hi[a], v.lo[b], v.hi[b]})) {
        s.hidden.push_back(*r);
        s.addCuts(*r);
      }
    }
  }

  // Step 4: every vertex lying on a sheet becomes one of its grid vertices, to a fixed point
  // (cut values are only ever taken from the finite set of canonical coordinates, so it ends).
  for (bool changed = true; changed;) {
    changed = false;
    std::set<Key> vertices;
    for (const Sheet& s : sheets) {
      forEachCell(s, [&](double u0, double u1, double v0, double v1) {
        if (!s.cellOwner(0.5 * (u0 + u1), 0.5 * (v0 + v1))) return;
        for (const Key& k : {s.point(u0, v0), s.point(u1, v0), s.point(u1, v1), s.point(u0, v1)})
          vertices.insert(k);
      });
    }
    for (Sheet& s : sheets) {
      const auto [a, b] = inPlaneAxes(s.n);
      for (const Key& k : vertices) {
        if (k[s.n] != s.c || k[a] < s.rect.u0 || k[a] > s.rect.u1 || k[b] < s.rect.v0 ||
            k[b] > s.rect.v1) {
          continue;
        }
        changed |= s.cuts_u.insert(k[a]).second;
        changed |= s.cuts_v.insert(k[b]).second;
      }
    }
  }

  // Step 5: the faces, vertices merged by exact position.
  std::map<Key, RoomPolyMesh::VertexHandle> vertex_of;
  const auto vertex = [&](const Key& k) {
    auto it = vertex_of.find(k);
    if (it == vertex_of.end()) it = vertex_of.emplace(k, out.mesh.add_vertex(toVec(k))).first;
    return it->second;
  };
  int refused = 0;
  for (const Sheet& s : sheets) {
    // Counter-clockwise seen from the visible side: (u0,v0) (u1,v0) (u1,v1) (u0,v1) turns about
    // e_u x e_v, which is -e_n for the Y planes (x, z) and +e_n otherwise.
    const int natural = s.n == 1 ? -1 : 1;
    OpenMesh::Vec3d normal(0.0, 0.0, 0.0);
    normal[s.n] = s.facing;
    forEachCell(s, [&](double u0, double u1, double v0, double v1) {
      const double area = (u1 - u0) * (v1 - v0);
      const std::optional<Assignment> owner = s.cellOwner(0.5 * (u0 + u1), 0.5 * (v0 + v1));
      if (!owner) {
        ++out.omitted_faces;
        out.omitted_area_m2 += area;
        return;
      }
      std::array<Key, 4> corners{s.point(u0, v0), s.point(u1, v0), s.point(u1, v1),
                                 s.point(u0, v1)};
      if (s.facing != natural) std::reverse(corners.begin(), corners.end());
      std::vector<RoomPolyMesh::VertexHandle> handles;
      for (const Key& k : corners) handles.push_back(vertex(k));
      RoomPolyMesh::FaceHandle f = out.mesh.add_face(handles);
      if (!f.is_valid()) {
        // An edge or vertex that would become non-manifold (boxes touching along an edge only):
        // keep the face on vertices of its own, so the check reports it rather than losing it.
        ++refused;
        handles.clear();
        for (const Key& k : corners) handles.push_back(out.mesh.add_vertex(toVec(k)));
        f = out.mesh.add_face(handles);
      }
      out.mesh.set_normal(f, normal);
      out.mesh.property(out.material, f) = owner->material;
      out.mesh.property(out.primitive, f) = owner->primitive;
    });
  }
  if (refused > 0) {
    out.warnings.push_back(std::to_string(refused) +
                           " faces would have made an edge or a vertex non-manifold (primitives "
                           "touching along an edge or at a corner only); they are kept apart");
  }
  return out;
}

MeshCheck checkRoomMesh(const RoomMesh& room) {
  const RoomPolyMesh& mesh = room.mesh;
  MeshCheck check;
  check.faces = static_cast<int>(mesh.n_faces());
  check.vertices = static_cast<int>(mesh.n_vertices());
  check.edges = static_cast<int>(mesh.n_edges());
  const auto point = [&](RoomPolyMesh::VertexHandle v) { return mesh.point(v); };

  // Edges: boundary, degenerate, and geometric duplicates (two edges between the same two
  // positions: the mesh is non-manifold there even though OpenMesh holds it as two edges).
  std::map<std::pair<Key, Key>, int> edge_count;
  for (const auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const OpenMesh::Vec3d a = point(mesh.from_vertex_handle(h));
    const OpenMesh::Vec3d b = point(mesh.to_vertex_handle(h));
    if (mesh.is_boundary(e)) ++check.boundary_edges;
    if ((a - b).norm() < kCoincidentM) ++check.degenerate_edges;
    Key ka{a[0], a[1], a[2]}, kb{b[0], b[1], b[2]};
    if (kb < ka) std::swap(ka, kb);
    if (++edge_count[{ka, kb}] == 2) ++check.non_manifold_edges;
  }
  for (const auto v : mesh.vertices()) {
    if (!mesh.is_manifold(v)) ++check.non_manifold_vertices;
  }

  // Faces: planarity, convexity, normal, area (Newell's method).
  for (const auto f : mesh.faces()) {
    std::vector<OpenMesh::Vec3d> p;
    for (const auto v : mesh.fv_range(f)) p.push_back(point(v));
    OpenMesh::Vec3d newell(0.0, 0.0, 0.0), centroid(0.0, 0.0, 0.0);
    for (size_t i = 0; i < p.size(); ++i) {
      newell += OpenMesh::cross(p[i], p[(i + 1) % p.size()]);
      centroid += p[i];
    }
    centroid /= static_cast<double>(p.size());
    const double twice_area = newell.norm();
    check.area_m2 += 0.5 * twice_area;
    if (twice_area <= 0.0) {
      ++check.bad_normals;
      continue;
    }
    const OpenMesh::Vec3d unit = newell / twice_area;
    for (const OpenMesh::Vec3d& q : p) {
      check.max_planarity_error_m =
          std::max(check.max_planarity_error_m, std::abs(OpenMesh::dot(q - centroid, unit)));
    }
    bool convex = true;
    for (size_t i = 0; i < p.size(); ++i) {
      const OpenMesh::Vec3d& a = p[i];
      const OpenMesh::Vec3d& b = p[(i + 1) % p.size()];
      const OpenMesh::Vec3d& c = p[(i + 2) % p.size()];
      if (OpenMesh::dot(OpenMesh::cross(b - a, c - b), unit) < -1e-12) convex = false;
    }
    if (!convex) ++check.non_convex_faces;
    const OpenMesh::Vec3d& stored = mesh.normal(f);
    if (std::abs(stored.norm() - 1.0) > 1e-9 || OpenMesh::dot(stored, unit) < 1.0 - 1e-9) {
      ++check.bad_normals;
    }
  }

  // T-junctions: a vertex strictly inside an edge it is not an end of.
  for (const auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const auto va = mesh.from_vertex_handle(h), vb = mesh.to_vertex_handle(h);
    const OpenMesh::Vec3d a = point(va), b = point(vb);
    const OpenMesh::Vec3d ab = b - a;
    const double length2 = ab.sqrnorm();
    if (length2 <= 0.0) continue;
    for (const auto v : mesh.vertices()) {
      if (v == va || v == vb) continue;
      const OpenMesh::Vec3d q = point(v);
      const double t = OpenMesh::dot(q - a, ab) / length2;
      if (t <= 0.0 || t >= 1.0) continue;
      if ((a + ab * t - q).norm() <= kCoincidentM && (q - a).norm() > kCoincidentM &&
          (q - b).norm() > kCoincidentM) {
        ++check.t_junctions;
      }
    }
  }
  return check;
}

namespace {

// OBJ and MTL names: no white space; empty or repeated names get the group's index.
std::vector<std::string> materialNames(const std::vector<MaterialGroup>& materials) {
  std::vector<std::string> names;
  std::set<std::string> used;
  for (size_t i = 0; i < materials.size(); ++i) {
    std::string name = materials[i].name;
    for (char& c : name) {
      if (std::isspace(static_cast<unsigned char>(c)) || c == '#') c = '_';
    }
    if (name.empty() || used.count(name))
      name += (name.empty() ? "material_" : "_") + std::to_string(i);
    used.insert(name);
    names.push_back(name);
  }
  return names;
}

std::string formatDouble(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

Status writeObj(const RoomMesh& room, const std::filesystem::path& path) {
  const RoomPolyMesh& mesh = room.mesh;
  const std::vector<std::string> names = materialNames(room.materials);
  const std::filesystem::path mtl_path = std::filesystem::path(path).replace_extension(".mtl");
  std::ostringstream mtl;
  mtl << "# Relume room mesh materials: Kd is the group's display colour (sRGB 0..1)\n";
  for (size_t i = 0; i < room.materials.size(); ++i) {
    const glm::vec3& c = room.materials[i].display_colour;
    mtl << "\nnewmtl " << names[i] << "\nKd " << c.r << " " << c.g << " " << c.b << "\n";
  }

  std::ostringstream obj;
  obj << "# Relume room mesh: world metres, Z up; faces counter-clockwise seen from the side\n"
         "# that is visible (room shell inwards, boxes outwards)\n";
  obj << "mtllib " << mtl_path.filename().string() << "\n";
  for (const auto v : mesh.vertices()) {
    const OpenMesh::Vec3d& p = mesh.point(v);
    obj << "v " << formatDouble(p[0]) << " " << formatDouble(p[1]) << " " << formatDouble(p[2])
        << "\n";
  }
  // One group per material; faces whose material is out of range go last, without one.
  std::vector<std::vector<RoomPolyMesh::FaceHandle>> by_material(room.materials.size() + 1);
  for (const auto f : mesh.faces()) {
    const int m = mesh.property(room.material, f);
    by_material[m >= 0 && static_cast<size_t>(m) < room.materials.size() ? static_cast<size_t>(m)
                                                                         : room.materials.size()]
        .push_back(f);
  }
  for (size_t m = 0; m < by_material.size(); ++m) {
    if (by_material[m].empty()) continue;
    if (m < room.materials.size()) {
      obj << "g " << names[m] << "\nusemtl " << names[m] << "\n";
    } else {
      obj << "g unassigned\nusemtl unassigned\n";
    }
    for (const auto f : by_material[m]) {
      obj << "f";
      for (const auto v : mesh.fv_range(f)) obj << " " << v.idx() + 1;
      obj << "\n";
    }
  }
  if (Status s = writeFileAtomically(mtl_path, mtl.str()); !s) return s;
  return writeFileAtomically(path, obj.str());
}

template <class T>
void appendLittleEndian(std::string& bytes, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(T));
  bytes.append(raw, sizeof(T));
}

Status writePly(const RoomMesh& room, const std::filesystem::path& path) {
  const RoomPolyMesh& mesh = room.mesh;
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\ncomment Relume room mesh: world metres, Z up\n";
  for (size_t i = 0; i < room.materials.size(); ++i) {
    bytes += "comment material " + std::to_string(i) + " " + room.materials[i].name + "\n";
  }
  bytes += "element vertex " + std::to_string(mesh.n_vertices()) +
           "\nproperty double x\nproperty double y\nproperty double z\n";
  bytes += "element face " + std::to_string(mesh.n_faces()) +
           "\nproperty list uchar int vertex_indices\nproperty int material\n"
           "property int primitive\nend_header\n";
  for (const auto v : mesh.vertices()) {
    const OpenMesh::Vec3d& p = mesh.point(v);
    for (int k = 0; k < 3; ++k) appendLittleEndian<double>(bytes, p[k]);
  }
  for (const auto f : mesh.faces()) {
    const size_t valence = mesh.valence(f);
    if (valence > 255) return Error{path.string() + ": a face has more than 255 vertices"};
    appendLittleEndian<std::uint8_t>(bytes, static_cast<std::uint8_t>(valence));
    for (const auto v : mesh.fv_range(f)) appendLittleEndian<std::int32_t>(bytes, v.idx());
    appendLittleEndian<std::int32_t>(bytes, mesh.property(room.material, f));
    appendLittleEndian<std::int32_t>(bytes, mesh.property(room.primitive, f));
  }
  return writeFileAtomically(path, bytes);
}

}  // namespace

Status writeRoomMesh(const RoomMesh& mesh, const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return writeObj(mesh, path);
  if (ext == ".ply") return writePly(mesh, path);
  return Error{"cannot write '" + path.string() + "': unknown mesh format '" + ext +
               "' (expected .obj or .ply)"};
}

}  // namespace relume
