#include "ui/view/save_view_panel.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <filesystem>

#include "reconstruct/io/hdr_io.h"
#include "render/panorama_renderer.h"
#include "render/render_target.h"
#include "ui/panel_message.h"

namespace relume {

bool DrawSaveViewPanel(const char* title, bool* open, SaveViewState& state) {
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(viewport->Size.x * 0.5f, viewport->Size.y * 0.4f),
                          ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(420, 0), ImGuiCond_Appearing);
  if (!ImGui::Begin(title, open, ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return false;
  }
  constexpr const char* kWhat[] = {"the current view",
                                   "the lat-long map (EXR: confidence as alpha)",
                                   "a cube cross (inspection)", "the confidence channel"};
  int what = static_cast<int>(state.what);
  if (ImGui::Combo("save", &what, kWhat, IM_ARRAYSIZE(kWhat))) {
    state.what = static_cast<SaveWhat>(what);
  }
  if (state.what == SaveWhat::kCubeCross) {
    ImGui::InputInt("face size", &state.cube_face, 32, 128);
    state.cube_face = std::clamp(state.cube_face, 8, 4096);
  }
  if (state.focus_path) {
    ImGui::SetKeyboardFocusHere();
    state.focus_path = false;
  }
  bool save = ImGui::InputText("path", &state.path, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::TextDisabled(".png: tone-mapped 8-bit; .exr/.hdr/.pfm: linear radiance");
  if (ImGui::Button("Save")) save = true;
  ImGui::SameLine();
  if (ImGui::Button("Close") && open) *open = false;
  DrawPanelMessage(state.message, state.message_is_error);
  ImGui::End();
  return save;
}

Status saveRequested(const SaveViewState& request, const EnvironmentMap* env,
                     const PanoramaRenderer& renderer, const ViewCamera& camera,
                     const ToneMap& tone, int width, int height) {
  const std::string& path = request.path;
  if (env == nullptr || !renderer.hasEnvironment()) return Error{"no probe loaded"};
  const bool exr = std::filesystem::path(path).extension() == ".exr";
  switch (request.what) {
    case SaveWhat::kView: {
      RenderTarget target(width, height, ColorFormat::kRgba32F);
      target.bind();
      PanoramaView view;
      view.camera = camera;
      view.tone_map = false;
      renderer.draw(view, width, height);
      return writeImage(path, target.readback(), tone);
    }
    case SaveWhat::kLatLong:
      return exr ? writeExr(path, env->radiance, &env->confidence)
                 : writeImage(path, env->radiance, tone);
    case SaveWhat::kCubeCross: {
      ProbeGeometry cross;
      cross.mapping = ProbeMapping::kCubeCross;
      cross.width = 4 * request.cube_face;
      cross.height = 3 * request.cube_face;
      return writeImage(path, latLongToProbe(env->radiance, cross), tone);
    }
    case SaveWhat::kConfidence: {
      Image confidence(env->confidence.width, env->confidence.height);
      for (size_t i = 0; i < confidence.pixels.size(); ++i) {
        confidence.pixels[i] = glm::vec3(env->confidence.values[i]);
      }
      return writeImage(path, confidence, ToneMap{});  // linear values, sRGB-encoded in PNG
    }
  }
  return Error{"unknown save request"};
}

}  // namespace relume
