// The project in the window, headless: the title and its unsaved mark, save and reopen, the
// autosave schedule and its use when newer, and errors naming the field.
#include "ui/project_session.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "support/test_support.h"

namespace relume {
namespace {

namespace fs = std::filesystem;

DocumentState documentWithALine() {
  DocumentState doc;
  doc.settings.probe.path = test::samplePath("probes/interior.exr");
  doc.model.lines.push_back({0, Axis::kX, {0.0, 1.0, 0.0}, {0.6, 0.8, 0.0}});
  return doc;
}

TEST(ProjectSession, TitleShowsTheNameAndTheUnsavedMark) {
  ProjectSession session;
  DocumentState doc;
  EXPECT_EQ(windowTitle(session, doc, "interior.exr"), "Relume - interior.exr");
  doc.model.lines.push_back({});
  EXPECT_EQ(windowTitle(session, doc, "interior.exr"), "Relume - untitled (interior.exr)*");
  session.path = "/tmp/room.relume.json";
  EXPECT_EQ(windowTitle(session, doc, "interior.exr"), "Relume - room.relume.json*");
  session.saved_model = doc.model;
  EXPECT_EQ(windowTitle(session, doc, "interior.exr"), "Relume - room.relume.json");
  doc.settings.camera.yaw_deg = 40.0f;
  EXPECT_FALSE(hasUnsavedChanges(session, doc)) << "turning the view is not unsaved work";
}

// A project stores the probe as it resolved when shown, so reopening it detects nothing.
TEST(ProjectSession, TheProjectKeepsTheProbeAsResolved) {
  ProbeSource shown_source;
  shown_source.path = "ball.exr";  // relative, auto mapping, circle to detect
  LoadedProbe loaded;
  loaded.source = shown_source;
  loaded.geometry.mapping = ProbeMapping::kMirrorBallOrthographic;
  loaded.geometry.circle = BallCircle{{100.0f, 120.0f}, 90.0f};
  loaded.map.radiance = Image(360, 180);
  const ProbeSource stored = projectProbeOf(shown_source, &loaded);
  EXPECT_TRUE(stored.path.is_absolute());
  EXPECT_EQ(stored.path.filename(), "ball.exr");
  EXPECT_EQ(stored.mapping, ProbeMapping::kMirrorBallOrthographic);
  EXPECT_EQ(stored.circle, loaded.geometry.circle);
  EXPECT_FALSE(stored.detect_circle);
  EXPECT_EQ(stored.latlong_width, 360);
  // Nothing loaded: the source as it is, still to guess, detect and size (format 2 holds that).
  const ProbeSource unresolved = projectProbeOf(shown_source, nullptr);
  EXPECT_TRUE(unresolved.path.is_absolute());
  EXPECT_FALSE(unresolved.mapping.has_value());
  EXPECT_FALSE(unresolved.circle.has_value());
  EXPECT_TRUE(unresolved.detect_circle);
  EXPECT_EQ(unresolved.latlong_width, 0);
}

// An untitled session whose probe never loaded saves its source unresolved, and reopening the
// project gives back the same source (nothing was guessed in its place).
TEST(ProjectSession, AnUnresolvedProbeIsSavedAsItIs) {
  const fs::path file = test::outputDir() / "unresolved.relume.json";
  DocumentState doc = documentWithALine();
  ProjectSession session = newProjectSession(doc.settings.probe, nullptr);
  ASSERT_FALSE(session.base.probe.mapping.has_value());
  const Status saved = saveProjectTo(session, doc, file);
  ASSERT_TRUE(saved.ok()) << saved.message();
  Expected<OpenedProject> opened = openProjectFile(file, ViewerSettings{});
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  EXPECT_EQ(opened->session.base.probe, session.base.probe);
  EXPECT_FALSE(opened->doc.settings.probe.mapping.has_value());
  EXPECT_TRUE(opened->doc.settings.probe.detect_circle);
  EXPECT_EQ(opened->doc.settings.probe.latlong_width, 0);
  EXPECT_FALSE(hasUnsavedChanges(opened->session, opened->doc));
}

TEST(ProjectSession, SaveThenOpenRestoresTheDocument) {
  const fs::path dir = test::outputDir();
  const fs::path file = dir / "room.relume.json";
  DocumentState doc = documentWithALine();
  doc.settings.camera.yaw_deg = 25.0f;
  doc.settings.tone.exposure_stops = 1.5f;
  ProjectSession session = newProjectSession(doc.settings.probe, nullptr);
  ASSERT_TRUE(hasUnsavedChanges(session, doc));
  ASSERT_TRUE(saveProjectTo(session, doc, file).ok());
  EXPECT_FALSE(hasUnsavedChanges(session, doc));
  EXPECT_EQ(session.path, file);
  Expected<OpenedProject> opened = openProjectFile(file, ViewerSettings{});
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  EXPECT_FALSE(opened->from_autosave);
  EXPECT_EQ(opened->doc.model, doc.model);
  EXPECT_EQ(opened->doc.settings.camera, doc.settings.camera);
  EXPECT_EQ(opened->doc.settings.tone, doc.settings.tone);
  EXPECT_EQ(fs::path(opened->doc.settings.probe.path), fs::path(doc.settings.probe.path));
  EXPECT_FALSE(hasUnsavedChanges(opened->session, opened->doc));
}

// Another image opened inside a project replaces its probe: that is unsaved work ("*"), saved
// like any other.
TEST(ProjectSession, AReplacedProbeIsUnsavedWork) {
  const fs::path dir = test::outputDir();
  const fs::path file = dir / "room.relume.json";
  DocumentState doc = documentWithALine();
  ProjectSession session = newProjectSession(doc.settings.probe, nullptr);
  ASSERT_TRUE(saveProjectTo(session, doc, file).ok());
  Expected<OpenedProject> opened = openProjectFile(file, ViewerSettings{});
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  ProjectSession& reopened = opened->session;
  EXPECT_FALSE(hasUnsavedChanges(reopened, opened->doc));
  ProbeSource other = reopened.base.probe;
  other.path = dir / "other.exr";
  reopened.base.probe = other;
  EXPECT_TRUE(hasUnsavedChanges(reopened, opened->doc));
  EXPECT_EQ(windowTitle(reopened, opened->doc, "other.exr"), "Relume - room.relume.json*");
  EXPECT_TRUE(autosaveDue(reopened, opened->doc, true));
  opened->doc.settings.probe.path = other.path;
  ASSERT_TRUE(saveProjectTo(reopened, opened->doc, file).ok());
  EXPECT_FALSE(hasUnsavedChanges(reopened, opened->doc));
  Expected<Project> on_disk = loadProject(file);
  ASSERT_TRUE(on_disk.ok()) << on_disk.error().message;
  EXPECT_EQ(on_disk->probe.path, other.path);
}

TEST(ProjectSession, AutosaveIsDueOnlyWithNewUnsavedWorkAfterTheInterval) {
  const fs::path dir = test::outputDir();
  ProjectSession session;
  DocumentState doc;
  EXPECT_FALSE(autosaveDue(session, doc, true)) << "nothing to save";
  doc = documentWithALine();
  EXPECT_FALSE(autosaveDue(session, doc));
  EXPECT_TRUE(autosaveDue(session, doc, /*force=*/true));
  session.seconds_since_autosave = kAutosaveIntervalS;
  EXPECT_TRUE(autosaveDue(session, doc));
  ASSERT_TRUE(writeAutosave(session, doc, dir).ok());
  EXPECT_TRUE(fs::exists(dir / "untitled.relume.autosave.json"));
  session.seconds_since_autosave = 2 * kAutosaveIntervalS;
  EXPECT_FALSE(autosaveDue(session, doc)) << "already autosaved";
  doc.model.lines[0].axis = Axis::kY;
  EXPECT_TRUE(autosaveDue(session, doc));
}

TEST(ProjectSession, OpeningUsesANewerAutosaveAndSaysSo) {
  const fs::path dir = test::outputDir();
  const fs::path file = dir / "room.relume.json";
  DocumentState doc = documentWithALine();
  ProjectSession session = newProjectSession(doc.settings.probe, nullptr);
  ASSERT_TRUE(saveProjectTo(session, doc, file).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  // More work, autosaved but not saved (then the program crashed).
  doc.model.lines.push_back({1, Axis::kY, {1.0, 0.0, 0.0}, {0.8, 0.6, 0.0}});
  ASSERT_TRUE(writeAutosave(session, doc, dir).ok());
  Expected<OpenedProject> opened = openProjectFile(file, ViewerSettings{});
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  EXPECT_TRUE(opened->from_autosave);
  EXPECT_EQ(opened->doc.model.lines.size(), 2u);
  ASSERT_FALSE(opened->notes.empty());
  EXPECT_NE(opened->notes[0].find("autosave"), std::string::npos) << opened->notes[0];
  EXPECT_TRUE(hasUnsavedChanges(opened->session, opened->doc))
      << "restored work stays unsaved until saved";
  // Saving removes the autosave; the next open reads the project itself.
  ProjectSession s = opened->session;
  ASSERT_TRUE(saveProjectTo(s, opened->doc, file).ok());
  EXPECT_FALSE(fs::exists(autosavePath(file)));
}

TEST(ProjectSession, MalformedProjectNamesTheField) {
  const fs::path dir = test::outputDir();
  const fs::path file = dir / "bad.relume.json";
  // A valid project with one field broken.
  DocumentState doc = documentWithALine();
  ProjectSession session = newProjectSession(doc.settings.probe, nullptr);
  ASSERT_TRUE(saveProjectTo(session, doc, file).ok());
  std::string text = test::readBytes(file);
  const size_t at = text.find("\"X\"");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 3, "\"Q\"");
  test::writeBytes(file, text);
  Expected<OpenedProject> opened = openProjectFile(file, ViewerSettings{});
  ASSERT_FALSE(opened.ok());
  EXPECT_NE(opened.error().message.find("bad.relume.json"), std::string::npos)
      << opened.error().message;
  EXPECT_NE(opened.error().message.find("lines[0]"), std::string::npos) << opened.error().message;
  EXPECT_FALSE(openProjectFile(dir / "missing.relume.json", ViewerSettings{}).ok());
}

}  // namespace
}  // namespace relume
