#pragma once
// Which environment the panorama renderer shows: the loaded probes (kept in memory so undo can
// go back to one without reloading), the background load and sharpen jobs, and the texture
// upload, which happens here on the UI thread once a job has finished.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reconstruct/probe/probe_source.h"
#include "render/panorama_renderer.h"
#include "ui/background_job.h"
#include "ui/view/open_panel.h"
#include "ui/viewer_settings.h"

namespace relume {

class ProbeDisplay {
 public:
  enum class Intent {
    kInitial,  // the probe the program started with: not an undoable step
    kOpen,     // the user opened a probe: an undoable step once it has loaded
    kRestore,  // undo/redo went back to a probe no longer in memory
  };
  struct Finished {
    ProbeSource source;
    Intent intent = Intent::kOpen;
    std::shared_ptr<const LoadedProbe> probe;  // null on failure
    std::string error;
  };

  /// Loads `source` in the background (a load still running is cancelled).
  void requestLoad(const ProbeSource& source, Intent intent);
  void cancelLoad() { load_job_.cancel(); }
  LoadProgress loadProgress() const;
  bool sharpenBusy() const { return sharpen_job_.active(); }
  bool busy() const { return load_job_.active() || sharpen_job_.active(); }

  /// Collects a finished load (keeping a successful one in memory), if any.
  std::optional<Finished> poll();

  /// Makes `renderer` show what `settings` asks for, as far as it is available: uploads a probe
  /// kept in memory, starts a reload for one that is not, and a sharpen job when the sharpened
  /// copy is wanted. Returns an error message when an upload failed, else "".
  std::string sync(const ViewerSettings& settings, PanoramaRenderer& renderer);

  /// The probe on screen (null before the first load).
  const LoadedProbe* shown() const { return shown_.get(); }

  /// Stops the jobs (joins their threads).
  void stop();

 private:
  struct Sharpened {
    std::shared_ptr<const LoadedProbe> probe;
    float amount = 0.0f;
    Image image;
  };
  std::shared_ptr<const LoadedProbe> find(const ProbeSource& source) const;

  static constexpr size_t kKeptProbes = 4;
  std::vector<std::shared_ptr<const LoadedProbe>> kept_;  // most recent last
  std::shared_ptr<const LoadedProbe> shown_;
  std::optional<ProbeSource> failed_;  // do not retry a restore that failed

  BackgroundJob<std::shared_ptr<const LoadedProbe>> load_job_;
  ProbeSource loading_;
  Intent loading_intent_ = Intent::kOpen;

  BackgroundJob<std::shared_ptr<const Sharpened>> sharpen_job_;
  std::shared_ptr<const Sharpened> sharpened_;

  // What the renderer holds now.
  // (shared, so that an address is never reused while compared)
  std::shared_ptr<const LoadedProbe> uploaded_probe_;
  std::shared_ptr<const Sharpened> uploaded_sharpened_;
};

}  // namespace relume
