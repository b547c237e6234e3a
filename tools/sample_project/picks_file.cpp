#include "picks_file.h"

#include <fstream>
#include <map>
#include <sstream>

#include <glm/geometric.hpp>

namespace relume::sample {
namespace {

std::optional<Axis> parseAxis(const std::string& s) {
  if (s == "X") return Axis::kX;
  if (s == "Y") return Axis::kY;
  if (s == "Z") return Axis::kZ;
  return std::nullopt;
}

int defaultMaterial(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::kFloor:
      return 0;
    case PrimitiveKind::kCeiling:
      return 1;
    case PrimitiveKind::kWall:
      return 2;
    case PrimitiveKind::kRectangle:
      return 3;
    case PrimitiveKind::kBox:
      return 4;
  }
  return 0;
}

}  // namespace

Expected<PicksFile> readPicksFile(const std::filesystem::path& path,
                                  const std::filesystem::path& probe) {
  std::ifstream in(path);
  if (!in) return Error{path.string() + ": cannot open"};
  PicksFile file;
  file.project.probe.path = probe;
  std::map<std::string, size_t> view_index;
  std::map<int, size_t> primitive_index;
  std::string text;
  int line_number = 0;
  int next_line_id = 1;
  while (std::getline(in, text)) {
    ++line_number;
    if (const size_t hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    std::istringstream fields(text);
    std::vector<std::string> f;
    for (std::string word; fields >> word;) f.push_back(word);
    if (f.empty()) continue;
    const std::string where = path.filename().string() + ":" + std::to_string(line_number) + ": ";
    auto fail = [&](const std::string& what) { return Error{where + what}; };
    auto number = [&](size_t i, double* out) {
      if (i >= f.size()) return false;
      try {
        size_t used = 0;
        *out = std::stod(f[i], &used);
        return used == f[i].size();
      } catch (const std::exception&) {
        return false;
      }
    };
    // A direction from a pixel of a named view.
    auto direction = [&](const std::string& view, double x, double y, glm::dvec3* dir,
                         const std::string& label) -> bool {
      const auto it = view_index.find(view);
      if (it == view_index.end()) return false;
      const PickView& v = file.views[it->second];
      // Renormalised in double: the project format wants unit directions to 1e-12 or so.
      *dir = glm::normalize(glm::dvec3(v.camera.rayDirection(
          glm::vec2(static_cast<float>(x), static_cast<float>(y)), v.width, v.height)));
      file.marks.push_back({view, {x, y}, label, line_number});
      return true;
    };
    const std::string& verb = f[0];
    if (verb == "view") {
      double yaw, pitch, fov, w, h;
      if (f.size() != 7 || !number(2, &yaw) || !number(3, &pitch) || !number(4, &fov) ||
          !number(5, &w) || !number(6, &h))
        return fail("expected: view NAME YAW PITCH FOV WIDTH HEIGHT");
      PickView v;
      v.name = f[1];
      v.camera.yaw_deg = static_cast<float>(yaw);
      v.camera.pitch_deg = static_cast<float>(pitch);
      v.camera.fov_y_deg = static_cast<float>(fov);
      v.width = static_cast<int>(w);
      v.height = static_cast<int>(h);
      if (view_index.count(v.name)) return fail("view '" + v.name + "' defined twice");
      view_index[v.name] = file.views.size();
      file.views.push_back(v);
    } else if (verb == "line") {
      double x1, y1, x2, y2;
      const auto axis = f.size() > 1 ? parseAxis(f[1]) : std::nullopt;
      if (f.size() != 7 || !axis || !number(3, &x1) || !number(4, &y1) || !number(5, &x2) ||
          !number(6, &y2))
        return fail("expected: line X|Y|Z VIEW X1 Y1 X2 Y2");
      ModelLine line;
      line.id = next_line_id++;
      line.axis = *axis;
      const std::string label = "L" + std::to_string(line.id) + axisName(*axis);
      if (!direction(f[2], x1, y1, &line.a, label) || !direction(f[2], x2, y2, &line.b, label))
        return fail("unknown view '" + f[2] + "'");
      file.mark_is_line_start.resize(file.marks.size());
      file.mark_is_line_start[file.marks.size() - 2] = true;
      file.project.lines.push_back(line);
    } else if (verb == "floor" || verb == "ceiling" || verb == "wall" || verb == "rect" ||
               verb == "box") {
      Primitive p;
      double id;
      if (f.size() < 3 || !number(1, &id)) return fail("expected: " + verb + " ID ...");
      p.id = static_cast<int>(id);
      size_t next = 3;
      if (verb == "floor") {
        p.kind = PrimitiveKind::kFloor;
        p.name = f[2];
      } else if (verb == "ceiling") {
        p.kind = PrimitiveKind::kCeiling;
        p.name = f[2];
      } else if (verb == "wall") {
        p.kind = PrimitiveKind::kWall;
        const auto axis = parseAxis(f[2]);
        if (!axis || *axis == Axis::kZ || f.size() < 4) return fail("expected: wall ID X|Y NAME");
        p.wall_axis = *axis;
        p.name = f[3];
        next = 4;
      } else {
        p.kind = verb == "rect" ? PrimitiveKind::kRectangle : PrimitiveKind::kBox;
        p.name = f[2];
        if (f.size() < 4) return fail("expected a support (floor, ceiling, wall:ID, box:ID)");
        const std::string& s = f[3];
        if (s == "floor") {
          p.support.kind = SupportRef::Kind::kFloor;
        } else if (s == "ceiling") {
          p.support.kind = SupportRef::Kind::kCeiling;
        } else if (s.rfind("wall:", 0) == 0 || s.rfind("box:", 0) == 0) {
          p.support.kind = s[0] == 'w' ? SupportRef::Kind::kWall : SupportRef::Kind::kBoxTop;
          p.support.primitive_id = std::stoi(s.substr(s.find(':') + 1));
        } else {
          return fail("unknown support '" + s + "'");
        }
        next = 4;
      }
      p.material = defaultMaterial(p.kind);
      for (size_t i = next; i < f.size(); ++i) {
        if (f[i].rfind("snap=", 0) == 0) {
          std::istringstream ids(f[i].substr(5));
          for (std::string one; std::getline(ids, one, ',');)
            p.snaps.push_back(WallSnap{std::stoi(one)});
        } else if (f[i].rfind("material=", 0) == 0) {
          const std::string name = f[i].substr(9);
          int found = -1;
          for (size_t m = 0; m < file.project.materials.size(); ++m)
            if (file.project.materials[m].name == name) found = static_cast<int>(m);
          if (found < 0) {
            file.project.materials.push_back({name, {0.7f, 0.5f, 0.3f}});
            found = static_cast<int>(file.project.materials.size() - 1);
          }
          p.material = found;
        } else {
          return fail("unknown option '" + f[i] + "'");
        }
      }
      if (primitive_index.count(p.id)) return fail("primitive id " + f[1] + " used twice");
      primitive_index[p.id] = file.project.primitives.size();
      file.project.primitives.push_back(p);
    } else if (verb == "pick") {
      double id, x, y;
      if (f.size() != 7 || !number(1, &id) || !number(5, &x) || !number(6, &y))
        return fail("expected: pick ID ROLE CORNER VIEW X Y");
      const auto it = primitive_index.find(static_cast<int>(id));
      if (it == primitive_index.end()) return fail("pick for unknown primitive " + f[1]);
      Primitive& p = file.project.primitives[it->second];
      PrimitivePick pick;
      const auto role = parsePickRole(f[2]);
      if (!role) return fail("unknown pick role '" + f[2] + "'");
      pick.role = *role;
      pick.corner = f[3] == "-" ? 0 : std::stoi(f[3]);
      const std::string label = p.name + ":" + f[2] + (f[3] == "-" ? "" : f[3]);
      if (!direction(f[4], x, y, &pick.dir, label)) return fail("unknown view '" + f[4] + "'");
      file.mark_is_line_start.resize(file.marks.size());
      p.picks.push_back(pick);
    } else if (verb == "scale") {
      double metres;
      if (f.size() != 3 || !number(2, &metres)) return fail("expected: scale KIND METRES");
      const auto kind = parseScaleKind(f[1]);
      if (!kind || *kind == ScaleKind::kTwoPoints)
        return fail("scale kind must be probe_height or floor_to_ceiling");
      file.project.scale = KnownDistance{*kind, metres};
    } else {
      return fail("unknown statement '" + verb + "'");
    }
  }
  file.mark_is_line_start.resize(file.marks.size());
  return file;
}

}  // namespace relume::sample
