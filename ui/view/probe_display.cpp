#include "ui/view/probe_display.h"

#include <algorithm>

namespace relume {

void ProbeDisplay::requestLoad(const ProbeSource& source, Intent intent) {
  loading_ = source;
  loading_intent_ = intent;
  load_job_.start([source](JobControl& control) -> Expected<std::shared_ptr<const LoadedProbe>> {
    Expected<LoadedProbe> loaded = loadProbe(source, control.progressFn(), control.cancelFlag());
    if (!loaded) return loaded.error();
    return std::shared_ptr<const LoadedProbe>(
        std::make_shared<LoadedProbe>(std::move(loaded.value())));
  });
}

LoadProgress ProbeDisplay::loadProgress() const {
  LoadProgress p;
  p.running = load_job_.active();
  p.fraction = load_job_.progress();
  p.phase = load_job_.phase();
  return p;
}

std::optional<ProbeDisplay::Finished> ProbeDisplay::poll() {
  // A finished sharpen job only replaces the copy; sync() uploads it.
  if (auto sharp = sharpen_job_.take(); sharp && sharp->ok()) sharpened_ = sharp->value();

  std::optional<Expected<std::shared_ptr<const LoadedProbe>>> result = load_job_.take();
  if (!result) return std::nullopt;
  Finished finished;
  finished.source = loading_;
  finished.intent = loading_intent_;
  if (result->ok()) {
    finished.probe = result->value();
    kept_.erase(std::remove_if(kept_.begin(), kept_.end(),
                               [&](const auto& p) { return p->source == loading_; }),
                kept_.end());
    kept_.push_back(finished.probe);
    if (kept_.size() > kKeptProbes) kept_.erase(kept_.begin());
    failed_.reset();
  } else {
    finished.error = result->error().message;
    if (loading_intent_ == Intent::kRestore) failed_ = loading_;
  }
  return finished;
}

std::shared_ptr<const LoadedProbe> ProbeDisplay::find(const ProbeSource& source) const {
  for (const auto& p : kept_) {
    if (p->source == source) return p;
  }
  return nullptr;
}

std::string ProbeDisplay::sync(const ViewerSettings& settings, PanoramaRenderer& renderer) {
  if (!settings.probe.path.empty()) {
    if (std::shared_ptr<const LoadedProbe> wanted = find(settings.probe)) {
      shown_ = wanted;
    } else if (!(load_job_.active() && loading_ == settings.probe) && failed_ != settings.probe) {
      requestLoad(settings.probe, Intent::kRestore);
    }
  }
  if (!shown_) return "";

  std::shared_ptr<const Sharpened> want_sharpened;
  if (settings.sharpen) {
    const bool ready =
        sharpened_ && sharpened_->probe == shown_ && sharpened_->amount == settings.sharpen_amount;
    if (ready) {
      want_sharpened = sharpened_;
    } else {
      if (!sharpen_job_.active()) {
        // One job at a time: while a slider moves, the newest amount is computed next.
        std::shared_ptr<const LoadedProbe> probe = shown_;
        const float amount = settings.sharpen_amount;
        sharpen_job_.start(
            [probe, amount](JobControl& control) -> Expected<std::shared_ptr<const Sharpened>> {
              control.setPhase("sharpening");
              auto s = std::make_shared<Sharpened>();
              s->probe = probe;
              s->amount = amount;
              s->image = laplacianSharpen(probe->map.radiance, amount);
              return std::shared_ptr<const Sharpened>(std::move(s));
            });
      }
      // Until it is ready keep the current picture of this probe (no flicker while sliding).
      if (uploaded_probe_ == shown_) return "";
    }
  }
  if (uploaded_probe_ == shown_ && uploaded_sharpened_ == want_sharpened) return "";
  const Image& image = want_sharpened ? want_sharpened->image : shown_->map.radiance;
  Status status = renderer.setEnvironment(image);
  uploaded_probe_ = shown_;
  uploaded_sharpened_ = want_sharpened;
  return status.ok() ? "" : "texture upload failed: " + status.message();
}

void ProbeDisplay::stop() {
  load_job_.stop();
  sharpen_job_.stop();
}

}  // namespace relume
