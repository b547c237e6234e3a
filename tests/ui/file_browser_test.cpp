#include "ui/file_browser.h"

#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.h"

namespace relume {
namespace {

TEST(FileBrowser, SupportedExtensions) {
  for (const char* name : {"a.exr", "b.HDR", "c.pfm", "d.png", "e.JPG", "f.jpeg"}) {
    EXPECT_TRUE(isSupportedImage(name)) << name;
  }
  for (const char* name : {"a.txt", "b", "c.exr.bak", "d.tif"}) {
    EXPECT_FALSE(isSupportedImage(name)) << name;
  }
}

TEST(FileBrowser, ListsFoldersThenImagesSorted) {
  const auto dir = test::outputDir();
  std::filesystem::create_directories(dir / "zeta");
  std::filesystem::create_directories(dir / "alpha");
  std::filesystem::create_directories(dir / ".hidden");
  for (const char* name : {"room.hdr", "ball.exr", "notes.txt", ".secret.exr", "pano.JPG"}) {
    std::ofstream(dir / name) << "x";
  }
  Expected<std::vector<FolderEntry>> listed = listFolder(dir);
  ASSERT_TRUE(listed.ok()) << listed.error().message;
  const std::vector<FolderEntry> expected = {{"alpha", true},
                                             {"zeta", true},
                                             {"ball.exr", false},
                                             {"pano.JPG", false},
                                             {"room.hdr", false}};
  EXPECT_EQ(listed.value(), expected);
}

TEST(FileBrowser, MissingFolderIsAnErrorNamingIt) {
  Expected<std::vector<FolderEntry>> listed = listFolder("/no/such/folder");
  ASSERT_FALSE(listed.ok());
  EXPECT_NE(listed.error().message.find("/no/such/folder"), std::string::npos);
}

TEST(FileBrowser, UpAndInto) {
  const auto dir = test::outputDir();
  std::filesystem::create_directories(dir / "sub");
  FileBrowserState b;
  b.enter(dir / "sub" / "");
  EXPECT_EQ(b.folder, (dir / "sub").lexically_normal());
  b.refresh();
  EXPECT_TRUE(b.error.empty());
  b.up();
  EXPECT_EQ(b.folder, dir.lexically_normal());
  b.refresh();
  ASSERT_EQ(b.entries.size(), 1u);
  EXPECT_EQ(b.entries[0].name, "sub");
  b.enter(dir / "gone");
  b.refresh();
  EXPECT_FALSE(b.error.empty());
  EXPECT_TRUE(b.entries.empty());
}

// Each browser lists what it takes: the project dialog's projects (and autosaves), the mesh
// dialog's meshes, the open panel's images.
TEST(FileBrowser, EachBrowserListsItsOwnFiles) {
  const auto dir = test::outputDir();
  for (const char* name : {"room.relume.json", "room.relume.json.autosave.json", "probe.exr",
                           "room.OBJ", "notes.txt"}) {
    std::ofstream(dir / name) << "x";
  }
  EXPECT_TRUE(isProjectFile("a/b/room.relume.JSON"));
  EXPECT_FALSE(isProjectFile("room.relume"));
  FileBrowserState projects;
  projects.accept = isProjectFile;
  projects.enter(dir);
  projects.refresh();
  std::vector<std::string> names;
  for (const FolderEntry& e : projects.entries) names.push_back(e.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"room.relume.json", "room.relume.json.autosave.json"}));
  FileBrowserState images;
  images.enter(dir);
  images.refresh();
  ASSERT_EQ(images.entries.size(), 1u);
  EXPECT_EQ(images.entries[0].name, "probe.exr");
}

}  // namespace
}  // namespace relume
