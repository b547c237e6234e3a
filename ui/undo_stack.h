#pragma once
// Undo/redo over snapshots of a settings struct (STYLE.md: the UI edits a plain struct). Every
// edit pushes the whole new state; continuous edits (a mouse drag, a slider held down, a burst of
// scroll steps) push with the same merge key and collapse into one step until endMerge().
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "reconstruct/base/result.h"

namespace relume {

template <class State>
class UndoStack {
 public:
  /// `max_steps` bounds memory: the oldest steps are dropped beyond it (at least 1).
  explicit UndoStack(State initial, size_t max_steps = 512) : max_steps_(max_steps) {
    RELUME_REQUIRE(max_steps >= 1, "max_steps must be at least 1");
    history_.push_back({std::move(initial), {}});
  }

  const State& current() const { return history_[index_].state; }

  /// Records `state` as the newest step and clears the redo steps. A state equal to the current
  /// one is ignored. With a non-empty `merge_key` equal to the previous push's key, and no
  /// endMerge()/undo()/redo() in between, the previous step is replaced instead (one drag = one
  /// step). Returns true when a step was added or replaced.
  bool push(State state, std::string_view merge_key = {}) {
    if (state == current()) return false;
    history_.resize(index_ + 1);  // a new edit clears redo
    const bool merge =
        !merge_key.empty() && merge_open_ && index_ > 0 && history_[index_].merge_key == merge_key;
    if (merge) {
      history_[index_].state = std::move(state);
    } else {
      history_.push_back({std::move(state), std::string(merge_key)});
      ++index_;
      if (history_.size() > max_steps_ + 1) {
        history_.erase(history_.begin());
        --index_;
      }
    }
    merge_open_ = !merge_key.empty();
    return true;
  }

  /// Ends the current merge group: the next push makes a new step even with the same key.
  void endMerge() { merge_open_ = false; }

  bool canUndo() const { return index_ > 0; }
  bool canRedo() const { return index_ + 1 < history_.size(); }
  /// Steps back (no-op at the oldest state); returns the now current state.
  const State& undo() {
    merge_open_ = false;
    if (canUndo()) --index_;
    return current();
  }
  /// Steps forward again (no-op at the newest state); returns the now current state.
  const State& redo() {
    merge_open_ = false;
    if (canRedo()) ++index_;
    return current();
  }

  size_t undoCount() const { return index_; }
  size_t redoCount() const { return history_.size() - 1 - index_; }

 private:
  struct Step {
    State state;
    std::string merge_key;
  };
  std::vector<Step> history_;  // history_[0] is the oldest state kept
  size_t index_ = 0;           // the current state
  size_t max_steps_;
  bool merge_open_ = false;
};

}  // namespace relume
