#pragma once
// Long work off the UI thread (STYLE.md: Tracy's loader thread): one job at a time, with
// progress, a phase text, cancel, and the result (or its Error) handed back to the UI thread.
// A failure or an exception in the work comes back as an Error value, never as a crash.
#include <atomic>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <utility>

#include "reconstruct/base/progress.h"
#include "reconstruct/base/result.h"

namespace relume {

/// What the work sees: report progress and phase, and poll for cancellation.
class JobControl {
 public:
  void setProgress(float fraction) { progress_.store(fraction); }
  float progress() const { return progress_.load(); }
  void setPhase(std::string phase) {
    std::lock_guard lock(mutex_);
    phase_ = std::move(phase);
  }
  std::string phase() const {
    std::lock_guard lock(mutex_);
    return phase_;
  }
  void cancel() { cancel_.store(true); }
  bool cancelled() const { return cancel_.load(); }
  /// For APIs that take a cancel flag (ConvertOptions::cancel).
  const std::atomic<bool>* cancelFlag() const { return &cancel_; }
  /// For APIs that report through a ProgressFn (reconstruct/base/progress.h): sets the phase and
  /// the fraction, and asks to stop once cancelled.
  ProgressFn progressFn() {
    return [this](double fraction, std::string_view stage) {
      setPhase(std::string(stage));
      setProgress(static_cast<float>(fraction));
      return !cancelled();
    };
  }

 private:
  std::atomic<float> progress_{0.0f};
  std::atomic<bool> cancel_{false};
  mutable std::mutex mutex_;
  std::string phase_;
};

template <class T>
class BackgroundJob {
 public:
  using Work = std::function<Expected<T>(JobControl&)>;

  BackgroundJob() = default;
  ~BackgroundJob() { stop(); }
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;

  /// Starts `work` on a new thread; a job still running is cancelled and joined first, and its
  /// result dropped.
  void start(Work work) {
    stop();
    shared_ = std::make_shared<Shared>();
    std::shared_ptr<Shared> shared = shared_;
    thread_ = std::thread([shared, work = std::move(work)] {
      std::optional<Expected<T>> result;
      try {
        result.emplace(work(shared->control));
      } catch (const std::exception& e) {
        result.emplace(Error{e.what()});
      } catch (...) {
        result.emplace(Error{"unknown exception in background job"});
      }
      std::lock_guard lock(shared->mutex);
      shared->result = std::move(result);
      shared->done.store(true);
    });
  }

  /// True from start() until the result has been taken (or the job stopped).
  bool active() const { return shared_ != nullptr; }
  bool finished() const { return shared_ && shared_->done.load(); }
  float progress() const { return shared_ ? shared_->control.progress() : 0.0f; }
  std::string phase() const { return shared_ ? shared_->control.phase() : std::string(); }
  /// Asks the work to stop; its result (usually an Error "cancelled") still arrives via take().
  void cancel() {
    if (shared_) shared_->control.cancel();
  }

  /// The result once the work has finished (joins the thread), else nothing.
  std::optional<Expected<T>> take() {
    if (!finished()) return std::nullopt;
    if (thread_.joinable()) thread_.join();
    std::optional<Expected<T>> result;
    {
      std::lock_guard lock(shared_->mutex);
      result = std::move(shared_->result);
    }
    shared_.reset();
    return result;
  }

  /// Cancels and joins any running job, dropping its result.
  void stop() {
    if (shared_) shared_->control.cancel();
    if (thread_.joinable()) thread_.join();
    shared_.reset();
  }

 private:
  struct Shared {
    JobControl control;
    std::atomic<bool> done{false};
    std::mutex mutex;
    std::optional<Expected<T>> result;
  };
  std::shared_ptr<Shared> shared_;
  std::thread thread_;
};

}  // namespace relume
