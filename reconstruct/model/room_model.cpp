#include "reconstruct/model/room_model.h"

#include <array>
#include <utility>

namespace relume {
namespace {

template <class Enum, std::size_t N>
std::optional<Enum> parseName(const std::array<std::pair<Enum, const char*>, N>& names,
                              const std::string& name) {
  for (const auto& [value, text] : names) {
    if (name == text) return value;
  }
  return std::nullopt;
}

template <class Enum, std::size_t N>
const char* nameOf(const std::array<std::pair<Enum, const char*>, N>& names, Enum value) {
  for (const auto& [v, text] : names) {
    if (v == value) return text;
  }
  return "?";
}

constexpr std::array<std::pair<PrimitiveKind, const char*>, 5> kKindNames{{
    {PrimitiveKind::kFloor, "floor"},
    {PrimitiveKind::kCeiling, "ceiling"},
    {PrimitiveKind::kWall, "wall"},
    {PrimitiveKind::kRectangle, "rectangle"},
    {PrimitiveKind::kBox, "box"},
}};
constexpr std::array<std::pair<PickRole, const char*>, 4> kRoleNames{{
    {PickRole::kFloorEdge, "floor_edge"},
    {PickRole::kCeilingEdge, "ceiling_edge"},
    {PickRole::kCorner, "corner"},
    {PickRole::kTop, "top"},
}};
constexpr std::array<std::pair<SupportRef::Kind, const char*>, 4> kSupportNames{{
    {SupportRef::Kind::kFloor, "floor"},
    {SupportRef::Kind::kCeiling, "ceiling"},
    {SupportRef::Kind::kWall, "wall"},
    {SupportRef::Kind::kBoxTop, "box_top"},
}};

}  // namespace

const char* primitiveKindName(PrimitiveKind kind) { return nameOf(kKindNames, kind); }
std::optional<PrimitiveKind> parsePrimitiveKind(const std::string& name) {
  return parseName(kKindNames, name);
}
const char* pickRoleName(PickRole role) { return nameOf(kRoleNames, role); }
std::optional<PickRole> parsePickRole(const std::string& name) {
  return parseName(kRoleNames, name);
}
const char* supportKindName(SupportRef::Kind kind) { return nameOf(kSupportNames, kind); }
std::optional<SupportRef::Kind> parseSupportKind(const std::string& name) {
  return parseName(kSupportNames, name);
}

std::vector<MaterialGroup> defaultMaterialGroups() {
  return {
      {"floor", {0.85f, 0.55f, 0.25f}},     {"ceiling", {0.55f, 0.75f, 0.95f}},
      {"walls", {0.95f, 0.95f, 0.60f}},     {"openings", {0.60f, 0.95f, 0.60f}},
      {"furniture", {0.95f, 0.50f, 0.80f}},
  };
}

const char* scaleKindName(ScaleKind kind) {
  switch (kind) {
    case ScaleKind::kProbeHeight:
      return "probe_height";
    case ScaleKind::kFloorToCeiling:
      return "floor_to_ceiling";
    case ScaleKind::kTwoPoints:
      return "two_points";
  }
  return "?";
}

std::optional<ScaleKind> parseScaleKind(const std::string& name) {
  for (ScaleKind kind :
       {ScaleKind::kProbeHeight, ScaleKind::kFloorToCeiling, ScaleKind::kTwoPoints}) {
    if (name == scaleKindName(kind)) return kind;
  }
  return std::nullopt;
}

}  // namespace relume
