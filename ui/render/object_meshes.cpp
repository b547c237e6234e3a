#include "ui/render/object_meshes.h"

#include <chrono>
#include <cstdio>

namespace relume {

const ObjectMeshes::Entry* ObjectMeshes::find(const ObjectSource& source) const {
  for (const std::unique_ptr<Entry>& e : entries_) {
    if (e->source == source) return e.get();
  }
  return nullptr;
}

ObjectMeshes::Entry& ObjectMeshes::add(const ObjectSource& source) {
  entries_.push_back(std::make_unique<Entry>());
  entries_.back()->source = source;
  return *entries_.back();
}

void ObjectMeshes::finish(Entry& entry, Expected<ObjectMesh> mesh) {
  if (!mesh) {
    entry.error = mesh.error().message;
    return;
  }
  Expected<std::unique_ptr<ObjectGpuMesh>> gpu = ObjectGpuMesh::upload(*mesh);
  if (!gpu) {
    entry.error = gpu.error().message;
    return;
  }
  entry.gpu = std::move(gpu.value());
  entry.bounds = boundsOf(*mesh);
  entry.triangles = entry.gpu->triangleCount();
  entry.ready = true;
}

void ObjectMeshes::request(const ObjectSource& source) {
  if (find(source)) return;
  if (loading_ && *loading_ == source) return;
  for (const ObjectSource& q : queue_) {
    if (q == source) return;
  }
  if (source.kind != ObjectSource::Kind::kFile) {
    finish(add(source), loadObjectMesh(source));  // a few thousand triangles: at once
    return;
  }
  queue_.push_back(source);
  startNext();
}

void ObjectMeshes::startNext() {
  if (job_.active() || queue_.empty()) return;
  loading_ = queue_.front();
  queue_.erase(queue_.begin());
  const ObjectSource source = *loading_;
  job_.start([source](JobControl& control) -> Expected<ObjectMesh> {
    control.setPhase("reading " + source.path.filename().string());
    return loadObjectMesh(source);
  });
}

std::string ObjectMeshes::loadingName() const {
  return loading_ ? loading_->path.filename().string() : std::string();
}

std::optional<ObjectMeshes::Loaded> ObjectMeshes::poll() {
  std::optional<Expected<ObjectMesh>> done = job_.take();
  if (!done || !loading_) return std::nullopt;
  const auto start = std::chrono::steady_clock::now();
  Entry& entry = add(*loading_);
  const std::string file = loading_->path.filename().string();
  loading_.reset();
  finish(entry, std::move(*done));
  startNext();
  Loaded loaded;
  loaded.ok = entry.ready;
  if (entry.ready) {
    char text[256];
    std::snprintf(
        text, sizeof text,
        "loaded %s (%d triangles, its shadows from %d within %.1f mm; uploaded in %.0f ms)",
        file.c_str(), entry.triangles, entry.gpu->shadowIndexCount() / 3,
        1e3 * entry.gpu->shadowProxyError(),
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    loaded.message = text;
  } else {
    loaded.message = entry.error;
  }
  return loaded;
}

}  // namespace relume
