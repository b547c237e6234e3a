#pragma once
// Render mode's meshes of the objects' sources: read off the UI thread (a 1-million-triangle
// file must not freeze the window), one file at a time, then uploaded to the GPU on the UI
// thread (render/render_scene.h ObjectGpuMesh; ui/ makes no GL calls itself). Built-in shapes
// are made at once. A source that failed keeps its error, so it is not read again every frame.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "reconstruct/scene/augmentation.h"
#include "reconstruct/scene/object_placement.h"
#include "render/render_scene.h"
#include "ui/background_job.h"

namespace relume {

class ObjectMeshes {
 public:
  struct Entry {
    ObjectSource source;
    bool ready = false;   // bounds and gpu set
    std::string error;    // the import's or upload's error (not ready)
    ObjectBounds bounds;  // object frame
    int triangles = 0;
    std::unique_ptr<ObjectGpuMesh> gpu;
  };
  struct Loaded {
    std::string message;  // "loaded armchair2.obj (2400 triangles, 0.3 s)" or the error
    bool ok = false;
  };

  ~ObjectMeshes() { stop(); }

  /// What is known of `source` (null: never requested).
  const Entry* find(const ObjectSource& source) const;
  /// Starts reading `source` unless it is known or queued; a built-in shape is made now (needs
  /// the GL context: call on the UI thread).
  void request(const ObjectSource& source);
  /// A finished read, uploaded (UI thread), with its message; nothing when none finished.
  std::optional<Loaded> poll();
  bool busy() const { return job_.active() || !queue_.empty(); }
  float progress() const { return job_.progress(); }
  std::string phase() const { return job_.phase(); }
  /// The file being read ("" when none).
  std::string loadingName() const;
  void stop() { job_.stop(); }

 private:
  Entry& add(const ObjectSource& source);
  void finish(Entry& entry, Expected<ObjectMesh> mesh);
  void startNext();

  std::vector<std::unique_ptr<Entry>> entries_;
  std::vector<ObjectSource> queue_;
  std::optional<ObjectSource> loading_;
  BackgroundJob<ObjectMesh> job_;
};

}  // namespace relume
