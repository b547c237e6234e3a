#include "ui/undo_stack.h"

#include <gtest/gtest.h>

#include "ui/viewer_settings.h"

namespace relume {
namespace {

TEST(UndoStack, PushUndoRedo) {
  UndoStack<int> undo(0);
  EXPECT_FALSE(undo.canUndo());
  EXPECT_FALSE(undo.canRedo());
  EXPECT_TRUE(undo.push(1));
  EXPECT_TRUE(undo.push(2));
  EXPECT_EQ(undo.current(), 2);
  EXPECT_EQ(undo.undoCount(), 2u);
  EXPECT_EQ(undo.undo(), 1);
  EXPECT_EQ(undo.undo(), 0);
  EXPECT_FALSE(undo.canUndo());
  EXPECT_EQ(undo.undo(), 0);  // no-op at the oldest state
  EXPECT_EQ(undo.redo(), 1);
  EXPECT_EQ(undo.redo(), 2);
  EXPECT_FALSE(undo.canRedo());
  EXPECT_EQ(undo.redo(), 2);  // no-op at the newest state
}

TEST(UndoStack, EqualStateIsNotAStep) {
  UndoStack<int> undo(5);
  EXPECT_FALSE(undo.push(5));
  EXPECT_FALSE(undo.canUndo());
}

TEST(UndoStack, NewEditClearsRedo) {
  UndoStack<int> undo(0);
  undo.push(1);
  undo.push(2);
  undo.undo();
  EXPECT_TRUE(undo.canRedo());
  undo.push(7);
  EXPECT_FALSE(undo.canRedo());
  EXPECT_EQ(undo.redoCount(), 0u);
  EXPECT_EQ(undo.current(), 7);
  EXPECT_EQ(undo.undo(), 1);
  EXPECT_EQ(undo.redo(), 7);
}

TEST(UndoStack, MergesOneGestureIntoOneStep) {
  UndoStack<int> undo(0);
  undo.push(10);  // a separate step before the gesture
  for (int v = 11; v <= 20; ++v) undo.push(v, "drag");
  undo.endMerge();
  EXPECT_EQ(undo.current(), 20);
  EXPECT_EQ(undo.undoCount(), 2u);  // 0 -> 10 -> 20
  EXPECT_EQ(undo.undo(), 10);
  EXPECT_EQ(undo.undo(), 0);
}

TEST(UndoStack, EndMergeStartsANewStepWithTheSameKey) {
  UndoStack<int> undo(0);
  undo.push(1, "drag");
  undo.push(2, "drag");
  undo.endMerge();
  undo.push(3, "drag");
  undo.push(4, "drag");
  EXPECT_EQ(undo.undo(), 2);
  EXPECT_EQ(undo.undo(), 0);
}

TEST(UndoStack, DifferentKeysDoNotMerge) {
  UndoStack<int> undo(0);
  undo.push(1, "exposure");
  undo.push(2, "fov");
  undo.push(3, "fov");
  EXPECT_EQ(undo.undo(), 1);
  EXPECT_EQ(undo.undo(), 0);
}

TEST(UndoStack, UndoEndsTheMerge) {
  UndoStack<int> undo(0);
  undo.push(1, "drag");
  undo.push(2, "drag");
  undo.undo();           // back to 0
  undo.push(5, "drag");  // must not overwrite anything older: a fresh step after 0
  EXPECT_EQ(undo.undo(), 0);
  EXPECT_EQ(undo.redo(), 5);
}

TEST(UndoStack, MergeNeverReplacesTheInitialState) {
  UndoStack<int> undo(0);
  undo.push(1, "drag");
  undo.push(2, "drag");
  EXPECT_EQ(undo.undo(), 0);
}

TEST(UndoStack, DropsTheOldestBeyondTheLimit) {
  UndoStack<int> undo(0, 3);
  for (int v = 1; v <= 5; ++v) undo.push(v);
  EXPECT_EQ(undo.undoCount(), 3u);
  EXPECT_EQ(undo.undo(), 4);
  EXPECT_EQ(undo.undo(), 3);
  EXPECT_EQ(undo.undo(), 2);
  EXPECT_FALSE(undo.canUndo());
  EXPECT_THROW(UndoStack<int>(0, 0), PreconditionError);
}

TEST(UndoStack, ViewerSettingsSnapshots) {
  ViewerSettings start;
  UndoStack<ViewerSettings> undo(start);
  ViewerSettings s = start;
  for (int i = 1; i <= 5; ++i) {
    s.tone.exposure_stops = 0.5f * i;  // a slider drag
    undo.push(s, "exposure");
  }
  undo.endMerge();
  s.probe.path = "other.exr";  // opening a probe
  undo.push(s);
  EXPECT_EQ(undo.undo().probe.path, "");
  EXPECT_FLOAT_EQ(undo.current().tone.exposure_stops, 2.5f);
  EXPECT_EQ(undo.undo(), start);
}

}  // namespace
}  // namespace relume
