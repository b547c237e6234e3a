// The status bar's message line (issue 10: tool prompts, refusals, "saved" and "restored the
// autosave" were cut off behind the probe summary and the frame time at every width tried): one
// real ImGui frame of DrawStatusBar at the widths a new user tried, no GL needed.
#include "ui/status_bar.h"

#include <gtest/gtest.h>

#include <string>

// ImGui's include folder is private to relume_ui; imgui.h finds imconfig.h by relative path.
#include <imgui/imgui.h>
#include <imgui/imgui_internal.h>

#include "reconstruct/probe/probe_source.h"

namespace relume {
namespace {

struct Layout {
  ImRect bar, message;
  float message_content_height = 0.0f;
};

// One frame of the bar in a window `width` x `height`; the rectangles ImGui laid out.
Layout drawOnce(const StatusBarInfo& info, float width, float height) {
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(width, height);
  io.DeltaTime = 1.0f / 60.0f;
  ImGui::NewFrame();
  DrawStatusBar(info);
  ImGui::Render();
  Layout layout;
  for (ImGuiWindow* window : ImGui::GetCurrentContext()->Windows) {
    if (!window->Active) continue;  // not drawn this frame
    const std::string name = window->Name;
    if (name == "##status") layout.bar = window->Rect();
    if (name.starts_with("##status/##message")) {
      layout.message = window->Rect();
      layout.message_content_height = window->ContentSize.y;
    }
  }
  return layout;
}

class StatusBar : public ::testing::Test {
 protected:
  void SetUp() override {
    ImGui::CreateContext();
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    ImGui::GetIO().Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);  // builds the font atlas
  }
  void TearDown() override { ImGui::DestroyContext(); }
};

TEST_F(StatusBar, TheMessageHasALineOfItsOwnAtEveryWidth) {
  LoadedProbe probe;
  probe.source.path = "interior.exr";
  probe.details = "float RGB, DWAB compression";
  probe.image_width = 1024;
  probe.image_height = 512;
  probe.map.radiance = Image(2048, 1024);
  StatusBarInfo info;
  info.probe = &probe;
  info.mode = "Navigate | hotel-room.relume.json*";
  info.frame_ms = 42.8;
  info.message =
      "restored the newer autosave hotel-room.relume.autosave.json (unsaved work); opened project "
      "/home/user/rooms/hotel-room.relume.json (20 lines, 11 primitives); loaded interior.exr in "
      "0.98 s";
  for (const ImVec2 size : {ImVec2(1024, 700), ImVec2(1280, 720), ImVec2(1920, 1080)}) {
    SCOPED_TRACE(std::to_string(int(size.x)) + "x" + std::to_string(int(size.y)));
    drawOnce(info, size.x, size.y);  // the first frame measures, the second lays out
    const Layout layout = drawOnce(info, size.x, size.y);
    EXPECT_FLOAT_EQ(layout.bar.Max.y, size.y) << "along the bottom";
    EXPECT_FLOAT_EQ(layout.bar.GetWidth(), size.x) << "the whole width";
    ASSERT_GT(layout.message.GetHeight(), 0.0f) << "no message line";
    // The whole message is visible: wrapped inside its line, nothing below it hidden.
    EXPECT_LE(layout.message_content_height, layout.message.GetHeight() + 0.5f);
    EXPECT_GE(layout.message.Min.y, layout.bar.Min.y);
    EXPECT_LE(layout.message.Max.y, layout.bar.Max.y - ImGui::GetFrameHeight() + 0.5f)
        << "the probe line is below the message, not over it";
    EXPECT_NEAR(StatusBarHeight(info, size.x), layout.bar.GetHeight(), 0.5f);
  }
  // A panel reaching down over the bar does not cover it, even when it was clicked (focused,
  // so brought to the front) after the bar was drawn: the bar is drawn above the panels.
  {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(1024, 700);
    const auto panel = [](bool focus) {
      ImGui::SetNextWindowPos(ImVec2(10, 30));
      ImGui::SetNextWindowSize(ImVec2(500, 700));
      if (focus) ImGui::SetNextWindowFocus();
      ImGui::Begin("Estimate");
      ImGui::End();
    };
    ImGui::NewFrame();
    DrawStatusBar(info);
    panel(true);
    ImGui::Render();
    ImGui::NewFrame();
    panel(false);
    DrawStatusBar(info);
    ImGui::Render();
    const ImVector<ImGuiWindow*>& order = ImGui::GetCurrentContext()->Windows;
    int status_at = -1, panel_at = -1;
    for (int k = 0; k < order.Size; ++k) {
      if (std::string(order[k]->Name) == "##status") status_at = k;
      if (std::string(order[k]->Name) == "Estimate") panel_at = k;
    }
    ASSERT_GE(status_at, 0);
    ASSERT_GE(panel_at, 0);
    EXPECT_GT(status_at, panel_at) << "the bar is drawn under the panel";
  }
  // No message: one line, as before.
  info.message.clear();
  drawOnce(info, 1024, 700);
  const Layout plain = drawOnce(info, 1024, 700);
  EXPECT_EQ(plain.message.GetHeight(), 0.0f);
  EXPECT_NEAR(plain.bar.GetHeight(), StatusBarHeight(info, 1024), 0.5f);
  EXPECT_LT(plain.bar.GetHeight(), 2.0f * ImGui::GetFrameHeight());
}

}  // namespace
}  // namespace relume
