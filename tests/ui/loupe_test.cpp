// The modelling mode's magnifier loupe (ui/loupe.h): where it goes, how its picture maps to the
// magnified image and to the main view, and one real frame of DrawLoupe on a headless context.
#include "ui/modelling/loupe.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
// ImGui's include folder is private to relume_ui; imgui.h finds imconfig.h by relative path. The
// OpenGL3 back-end's header includes "imgui.h" from its own folder, so its four functions are
// declared here as that header declares them.
#include <imgui/imgui.h>
bool ImGui_ImplOpenGL3_Init(const char* glsl_version);
void ImGui_ImplOpenGL3_Shutdown();
void ImGui_ImplOpenGL3_NewFrame();
void ImGui_ImplOpenGL3_RenderDrawData(ImDrawData* draw_data);

#include "reconstruct/io/hdr_io.h"
#include "reconstruct/probe/latlong.h"
#include "render/gl_context.h"
#include "render/render_target.h"
#include "support/test_support.h"

namespace relume {
namespace {

constexpr glm::ivec2 kViewport(1280, 720);

glm::vec3 directionAt(float azimuth_deg, float elevation_deg) {
  const float az = glm::radians(azimuth_deg), el = glm::radians(elevation_deg);
  return {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
}

TEST(Loupe, SettingsAndZoomSteps) {
  LoupeSettings s;
  EXPECT_TRUE(s.check());
  EXPECT_FALSE(s.enabled);
  toggleLoupe(s);
  EXPECT_TRUE(s.enabled);
  toggleLoupe(s);
  EXPECT_FALSE(s.enabled);
  EXPECT_FLOAT_EQ(stepLoupeZoom(4.0f, 1), 8.0f);
  EXPECT_FLOAT_EQ(stepLoupeZoom(8.0f, 1), 16.0f);
  EXPECT_FLOAT_EQ(stepLoupeZoom(16.0f, 1), 16.0f);
  EXPECT_FLOAT_EQ(stepLoupeZoom(4.0f, -1), 2.0f);
  EXPECT_FLOAT_EQ(stepLoupeZoom(2.0f, -3), 2.0f);
  EXPECT_FLOAT_EQ(stepLoupeZoom(5.3f, 1), 8.0f);  // back onto the powers of two
  EXPECT_FLOAT_EQ(stepLoupeZoom(NAN, 0), 4.0f);
  s.zoom = 1.0f;
  EXPECT_FALSE(s.check());
  s.zoom = 17.0f;
  EXPECT_FALSE(s.check());
  s.zoom = 4.0f;
  s.size_px = 10;
  EXPECT_FALSE(s.check());
  EXPECT_THROW(layoutLoupe(ViewCamera{}, {10, 10}, kViewport, s), PreconditionError);
}

// Below right of the cursor; on the other side near the right or bottom edge; inside the
// viewport always; never over the cursor while the viewport leaves room.
TEST(Loupe, BoxStaysBesideTheCursorInsideTheViewport) {
  const glm::vec2 size(200, 220);
  EXPECT_EQ(loupeBoxPosition({100, 100}, size, kViewport, 28), glm::vec2(128, 128));
  EXPECT_EQ(loupeBoxPosition({1200, 100}, size, kViewport, 28), glm::vec2(972, 128));
  EXPECT_EQ(loupeBoxPosition({100, 700}, size, kViewport, 28), glm::vec2(128, 452));
  EXPECT_EQ(loupeBoxPosition({1279, 719}, size, kViewport, 28), glm::vec2(1051, 471));
  for (float x = 0; x <= 1280; x += 37) {
    for (float y = 0; y <= 720; y += 29) {
      const glm::vec2 p = loupeBoxPosition({x, y}, size, kViewport, 28);
      EXPECT_GE(p.x, 0);
      EXPECT_GE(p.y, 0);
      EXPECT_LE(p.x + size.x, 1280);
      EXPECT_LE(p.y + size.y, 720);
      const bool covers = x >= p.x && x <= p.x + size.x && y >= p.y && y <= p.y + size.y;
      EXPECT_FALSE(covers) << x << "," << y;
    }
  }
  // A viewport smaller than the box: pinned at the origin.
  EXPECT_EQ(loupeBoxPosition({50, 50}, size, {120, 90}, 28), glm::vec2(0, 0));
}

struct LayoutCase {
  const char* name;
  ViewCamera main;
  glm::vec2 cursor;
  float zoom;
};

const LayoutCase kCases[] = {
    {"centre", {10.0f, 0.0f, 70.0f}, {640, 360}, 4.0f},
    {"corner", {-60.0f, 35.0f, 90.0f}, {1210, 60}, 8.0f},
    {"low", {150.0f, -50.0f, 70.0f}, {90, 650}, 16.0f},
    {"seam", {180.0f, 10.0f, 60.0f}, {700, 300}, 2.0f},
    {"past-zenith", {0.0f, 60.0f, 100.0f}, {600, 20}, 8.0f},
    {"narrow", {33.0f, 20.0f, 10.0f}, {1000, 500}, 16.0f},
};

// Following the view, the picture is the main view magnified around the cursor: a direction at
// main-view pixel cursor + delta appears at crosshair + zoom * delta (to first order in delta),
// whatever roll and shear the roll-free magnified camera has; the crosshair shows the pick.
TEST(Loupe, PictureIsTheViewMagnifiedAroundThePick) {
  double worst = 0.0;
  for (const LayoutCase& c : kCases) {
    LoupeSettings s;
    s.zoom = c.zoom;
    const LoupeLayout layout = layoutLoupe(c.main, c.cursor, kViewport, s, 20.0f);
    const glm::vec2 at_crosshair = loupeImageFromScreen(layout, layout.crosshair);
    EXPECT_NEAR(glm::length(at_crosshair - layout.frame.pick_px), 0.0f, 1e-4f) << c.name;
    EXPECT_EQ(layout.crosshair, layout.picture_min + glm::vec2(0.5f * s.size_px));
    const glm::vec3 pick = c.main.rayDirection(c.cursor, kViewport.x, kViewport.y);
    glm::vec2 shown(0.0f);
    ASSERT_TRUE(loupeScreenFromDirection(layout, pick, &shown));
    EXPECT_NEAR(glm::length(shown - layout.crosshair), 0.0f, 1e-3f) << c.name;
    for (const glm::vec2 delta : {glm::vec2(1.5f, 0), glm::vec2(0, -1.5f), glm::vec2(-1, 1)}) {
      const glm::vec3 d = c.main.rayDirection(c.cursor + delta, kViewport.x, kViewport.y);
      ASSERT_TRUE(loupeScreenFromDirection(layout, d, &shown)) << c.name;
      const glm::vec2 expected = layout.crosshair + c.zoom * delta;
      const double error = glm::length(shown - expected);
      worst = std::max(worst, error / (c.zoom * glm::length(delta)));
      // Second order: the delta is 1.5 view pixels, the view's curvature of the mapping small.
      EXPECT_LT(error, 0.02 * c.zoom * glm::length(delta))
          << c.name << " delta " << delta.x << "," << delta.y << ": at " << shown.x << ","
          << shown.y << " expected " << expected.x << "," << expected.y;
    }
    // Round trip screen -> image -> screen.
    const glm::vec2 q = layout.picture_min + glm::vec2(13.0f, 170.0f);
    EXPECT_NEAR(glm::length(loupeScreenFromImage(layout, loupeImageFromScreen(layout, q)) - q),
                0.0f, 1e-3f);
  }
  test::reportMeasured("loupe_first_order_relative_error_max", worst);
}

// Upright, the room's verticals are vertical in the picture, and the scale is the zoom.
TEST(Loupe, UprightPictureKeepsVerticalsVertical) {
  for (const LayoutCase& c : kCases) {
    LoupeSettings s;
    s.zoom = c.zoom;
    s.follow_view = false;
    const LoupeLayout layout = layoutLoupe(c.main, c.cursor, kViewport, s);
    const glm::vec3 pick = layout.frame.pick_dir;
    if (std::abs(pick.z) > 0.999f) continue;
    // A little above the pick along its meridian.
    const float el = glm::degrees(std::asin(pick.z)) + 0.01f;
    const float az = glm::degrees(std::atan2(pick.x, pick.y));
    glm::vec2 above(0.0f);
    ASSERT_TRUE(loupeScreenFromDirection(layout, directionAt(az, el), &above));
    EXPECT_NEAR(above.x, layout.crosshair.x, 1e-2f) << c.name;
    EXPECT_LT(above.y, layout.crosshair.y) << c.name;
  }
}

// However the picture is turned, and near the poles where the pick is off the magnified image's
// centre, the picture's corners show pixels inside the magnified image.
TEST(Loupe, MagnifiedImageCoversThePicture) {
  std::vector<LayoutCase> cases(std::begin(kCases), std::end(kCases));
  // Looking up at the zenith and just beside it at 16x: the pitch clamp moves pick_px.
  ViewCamera up{20.0f, 70.0f, 80.0f};
  glm::vec2 zenith(0.0f), near_zenith(0.0f);
  ASSERT_TRUE(up.project({0, 0, 1}, kViewport.x, kViewport.y, &zenith));
  ASSERT_TRUE(up.project(directionAt(-100.0f, 89.95f), kViewport.x, kViewport.y, &near_zenith));
  cases.push_back({"zenith", up, zenith, 16.0f});
  cases.push_back({"near-zenith", up, near_zenith, 16.0f});
  for (const LayoutCase& c : cases) {
    for (bool follow : {true, false}) {
      for (int size : {64, 192, 512}) {
        LoupeSettings s;
        s.zoom = c.zoom;
        s.size_px = size;
        s.follow_view = follow;
        const LoupeLayout layout = layoutLoupe(c.main, c.cursor, kViewport, s, 18.0f);
        const float n = static_cast<float>(layout.frame.size_px);
        for (const glm::vec2 corner :
             {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(1, 1), glm::vec2(0, 1)}) {
          const glm::vec2 image =
              loupeImageFromScreen(layout, layout.picture_min + corner * layout.side);
          EXPECT_GE(image.x, 0.0f) << c.name << " " << size;
          EXPECT_GE(image.y, 0.0f) << c.name << " " << size;
          EXPECT_LE(image.x, n) << c.name << " " << size;
          EXPECT_LE(image.y, n) << c.name << " " << size;
        }
      }
    }
  }
}

// A headless GL context, a PanoramaRenderer on it and an ImGui context (display `size`, 60 Hz
// frames, no ini file) for one test; released in reverse order when it goes out of scope.
struct ImGuiOnGl {
  std::unique_ptr<GlContext> context;
  std::unique_ptr<PanoramaRenderer> renderer;
  bool imgui = false;

  void start(glm::ivec2 size) {
    auto gl = createHeadlessContext();
    ASSERT_TRUE(gl.ok()) << gl.error().message;
    context = std::move(gl).value();
    renderer = std::make_unique<PanoramaRenderer>();
    ImGui::CreateContext();
    imgui = true;
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(size.x, size.y);
    io.DeltaTime = 1.0f / 60.0f;
  }
  ~ImGuiOnGl() {
    if (imgui) ImGui::DestroyContext();
    renderer.reset();
  }
};

// One frame of DrawLoupe on a headless context: it renders, draws a textured picture into the
// foreground list, and reports where; disabled or without a panorama it draws nothing.
TEST(Loupe, DrawsIntoTheForegroundList) {
  ImGuiOnGl gui;
  ASSERT_NO_FATAL_FAILURE(gui.start(kViewport));
  PanoramaRenderer* renderer = gui.renderer.get();
  ImGuiIO& io = ImGui::GetIO();
  unsigned char* pixels = nullptr;
  int w = 0, h = 0;
  io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);  // builds the font atlas NewFrame needs
  {
    LoupeState state;
    LoupeSettings settings;
    PanoramaView view;
    view.camera = ViewCamera{30.0f, 10.0f, 70.0f};

    auto frame = [&](auto&& draw) {
      ImGui::NewFrame();
      draw();
      ImGui::Render();
    };
    // No panorama yet, then disabled: nothing.
    settings.enabled = true;
    frame([&] { DrawLoupe(*renderer, view, {300, 200}, kViewport, settings, state); });
    EXPECT_FALSE(state.shown);
    ASSERT_TRUE(renderer->setEnvironment(Image(256, 128, glm::vec3(0.5f))).ok());
    settings.enabled = false;
    frame([&] { DrawLoupe(*renderer, view, {300, 200}, kViewport, settings, state); });
    EXPECT_FALSE(state.shown);

    settings.enabled = true;
    int overlay_calls = 0;
    glm::ivec2 overlay_size(0);
    frame([&] {
      DrawLoupe(*renderer, view, {300, 200}, kViewport, settings, state,
                [&](ImDrawList* list, const ViewCamera& camera, glm::ivec2 size) {
                  ++overlay_calls;
                  overlay_size = size;
                  // A line through the magnified image's pick pixel: lands on the crosshair.
                  glm::vec2 p(0.0f);
                  ASSERT_TRUE(camera.project(state.layout.frame.pick_dir, size.x, size.y, &p));
                  list->AddLine(ImVec2(p.x - 5, p.y), ImVec2(p.x + 5, p.y), IM_COL32_WHITE);
                });
    });
    EXPECT_TRUE(state.shown);
    EXPECT_EQ(takeGlErrors("loupe"), "");
    EXPECT_EQ(overlay_calls, 1);
    EXPECT_EQ(overlay_size, glm::ivec2(state.layout.frame.size_px));
    ASSERT_NE(state.view.target(), nullptr);
    const ImDrawData* data = ImGui::GetDrawData();
    ASSERT_NE(data, nullptr);
    bool textured = false, line_at_crosshair = false;
    const auto texture =
        reinterpret_cast<ImTextureID>(static_cast<intptr_t>(state.view.target()->colorTexture()));
    for (int l = 0; l < data->CmdListsCount; ++l) {
      const ImDrawList* list = data->CmdLists[l];
      for (const ImDrawCmd& cmd : list->CmdBuffer) textured |= cmd.TextureId == texture;
      for (const ImDrawVert& v : list->VtxBuffer) {
        line_at_crosshair |= std::abs(v.pos.x - (state.layout.crosshair.x + 5)) < 1.5f &&
                             std::abs(v.pos.y - state.layout.crosshair.y) < 1.5f;
      }
    }
    EXPECT_TRUE(textured);
    EXPECT_TRUE(line_at_crosshair);
    // The picture is beside the cursor, below right.
    EXPECT_GT(state.layout.picture_min.x, 300.0f);
    EXPECT_GT(state.layout.picture_min.y, 200.0f);
  }
}

// What the user sees: the main view with the loupe drawn over it by ImGui's OpenGL3 back-end, as
// in the window. A red spot at the pick direction shows under the crosshair; a green one n view
// pixels above the cursor shows zoom * n pixels above the crosshair (the picture is neither
// flipped nor turned against the view). Also with the cursor on the zenith, where ViewCamera's
// pitch clamp puts the pick 0.1 degree off the magnified camera's centre. Writes the composites
// to the test's output folder.
TEST(Loupe, CompositeShowsThePickUnderTheCrosshair) {
  constexpr glm::ivec2 kView(640, 360);
  ImGuiOnGl gui;
  ASSERT_NO_FATAL_FAILURE(gui.start(kView));
  PanoramaRenderer* renderer = gui.renderer.get();
  ASSERT_TRUE(ImGui_ImplOpenGL3_Init("#version 450"));

  struct Case {
    const char* name;
    ViewCamera main;
    glm::vec2 cursor;  // negative: on the zenith
    float zoom;
    float green_above;  // view pixels; at the zenith the panorama's filtering blurs more
  };
  for (const Case& c : {Case{"ahead", {30.0f, 25.0f, 70.0f}, {230.3f, 120.7f}, 4.0f, 6.0f},
                        Case{"zenith", {30.0f, 60.0f, 70.0f}, {-1, -1}, 8.0f, 10.0f}}) {
    glm::vec2 cursor = c.cursor;
    if (cursor.x < 0) {
      ASSERT_TRUE(c.main.project({0, 0, 1}, kView.x, kView.y, &cursor));
    }
    const glm::vec3 red_dir = c.main.rayDirection(cursor, kView.x, kView.y);
    const glm::vec3 green_dir =
        c.main.rayDirection(cursor + glm::vec2(0, -c.green_above), kView.x, kView.y);
    constexpr int kW = 2048, kH = 1024;
    Image map(kW, kH);
    const float inv_two_sigma2 = 1.0f / (2.0f * glm::radians(0.3f) * glm::radians(0.3f));
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const glm::vec3 d = latlong::directionFromPixel(x, y, kW, kH);
        const float r = std::acos(std::clamp(glm::dot(d, red_dir), -1.0f, 1.0f));
        const float g = std::acos(std::clamp(glm::dot(d, green_dir), -1.0f, 1.0f));
        // A dim 5-degree grid so the picture shows its orientation; no meridians near the poles,
        // where they would all meet.
        const bool line = (x % (kW / 72) == 0 && std::abs(d.z) < 0.98f) || y % (kH / 36) == 14;
        map.at(x, y) = glm::vec3(line ? 0.12f : 0.02f) +
                       glm::vec3(4.0f * std::exp(-r * r * inv_two_sigma2),
                                 4.0f * std::exp(-g * g * inv_two_sigma2), 0.0f);
      }
    }
    ASSERT_TRUE(renderer->setEnvironment(map).ok());

    Image shot;
    LoupeLayout layout;
    {
      LoupeState state;
      LoupeSettings settings;
      settings.enabled = true;
      settings.zoom = c.zoom;
      PanoramaView view;
      view.camera = c.main;
      RenderTarget target(kView.x, kView.y, ColorFormat::kRgba8);
      ImGui_ImplOpenGL3_NewFrame();
      ImGui::NewFrame();
      DrawLoupe(*renderer, view, cursor, kView, settings, state);
      ImGui::Render();
      target.bind();
      renderer->draw(view, kView.x, kView.y);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      EXPECT_EQ(takeGlErrors("composite"), "");
      ASSERT_TRUE(state.shown);
      layout = state.layout;
      shot = target.readback();
    }
    ASSERT_TRUE(writePng(test::outputDir() / (std::string("loupe_") + c.name + ".png"), shot,
                         ToneMap{0.0f, false, 1.0f})
                    .ok());

    auto at = [&](glm::vec2 p) { return shot.at(static_cast<int>(p.x), static_cast<int>(p.y)); };
    const glm::vec2 x = layout.crosshair;
    const float above = c.green_above * c.zoom;
    std::printf(
        "%s: crosshair %.1f,%.1f (pick %.2f px off the magnified image's centre): red "
        "there %.2f; green %.0f px above %.2f\n",
        c.name, x.x, x.y,
        glm::length(layout.frame.pick_px - glm::vec2(0.5f * layout.frame.size_px)), at(x).x, above,
        at(x + glm::vec2(0, -above)).y);
    EXPECT_GT(at(x).x, 0.9f) << c.name;
    EXPECT_LT(at(x).y, 0.3f) << c.name;
    EXPECT_GT(at(x + glm::vec2(0, -above)).y, 0.9f) << c.name;
    EXPECT_LT(at(x + glm::vec2(0, -above)).x, 0.3f) << c.name;
    EXPECT_LT(at(x + glm::vec2(0, above)).y, 0.5f) << c.name;  // not flipped
    EXPECT_LT(at(x + glm::vec2(above, 0)).y, 0.5f) << c.name;  // not turned a quarter
  }
  ImGui_ImplOpenGL3_Shutdown();
}

}  // namespace
}  // namespace relume
