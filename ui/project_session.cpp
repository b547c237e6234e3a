#include "ui/project_session.h"

#include <system_error>

#include "reconstruct/probe/probe_source.h"

namespace relume {

namespace fs = std::filesystem;

std::string projectName(const ProjectSession& session) {
  return session.path.empty() ? "untitled" : session.path.filename().string();
}

bool hasUnsavedChanges(const ProjectSession& session, const DocumentState& doc) {
  // An untitled session's probe is whatever is shown; a saved project's is part of its file.
  return !(doc.model == session.saved_model) || !(doc.augmentation == session.saved_augmentation) ||
         (!session.path.empty() && !(session.base.probe == session.saved_probe));
}

std::string windowTitle(const ProjectSession& session, const DocumentState& doc,
                        const std::string& probe_file_name) {
  const bool dirty = hasUnsavedChanges(session, doc);
  std::string title = "Relume";
  if (!session.path.empty()) {
    title += " - " + projectName(session);
  } else if (dirty) {
    title += " - untitled";
    if (!probe_file_name.empty()) title += " (" + probe_file_name + ")";
  } else if (!probe_file_name.empty()) {
    title += " - " + probe_file_name;
  }
  if (dirty) title += "*";
  return title;
}

ProbeSource projectProbeOf(const ProbeSource& source, const LoadedProbe* loaded) {
  // Nothing loaded: the source as it is (a project file holds a mapping still to guess, a circle
  // still to detect and an automatic width as well).
  ProbeSource p = loaded ? resolvedSource(*loaded) : source;
  std::error_code ec;
  p.path = source.path.empty() ? fs::path() : fs::absolute(source.path, ec);
  return p;
}

Project projectOf(const ProjectSession& session, const DocumentState& doc) {
  Project project = projectWithModel(session.base, doc.model);
  project.augmentation = doc.augmentation;
  project.view.camera = doc.settings.camera;
  project.view.tone = doc.settings.tone;
  return project;
}

ProjectSession newProjectSession(const ProbeSource& source, const LoadedProbe* loaded) {
  ProjectSession session;
  session.base.probe = projectProbeOf(source, loaded);
  session.saved_model = ModelState{};
  session.saved_probe = session.base.probe;
  return session;
}

Expected<OpenedProject> openProjectFile(const fs::path& path, const ViewerSettings& current) {
  OpenedProject opened;
  fs::path used;
  Expected<Project> loaded = loadNewest(path, &used, &opened.notes);
  if (!loaded) return loaded.error();
  Project& project = loaded.value();
  opened.from_autosave = used != path;
  if (opened.from_autosave) {
    opened.notes.insert(opened.notes.begin(), "restored the newer autosave " +
                                                  used.filename().string() + " (unsaved work)");
  }
  opened.session.path = path;
  opened.session.base = project;
  opened.doc.model = modelOfProject(project);
  opened.doc.augmentation = project.augmentation;
  // A restored autosave holds work the project file has not: it stays unsaved until saved.
  if (opened.from_autosave) {
    Expected<Project> on_disk = loadProject(path);
    opened.session.saved_model = on_disk ? modelOfProject(*on_disk) : ModelState{};
    opened.session.saved_augmentation = on_disk ? on_disk->augmentation : Augmentation{};
    opened.session.saved_probe = on_disk ? on_disk->probe : project.probe;
    opened.session.autosaved = opened.doc.model;
    opened.session.autosaved_augmentation = opened.doc.augmentation;
    opened.session.autosaved_probe = project.probe;
  } else {
    opened.session.saved_model = opened.doc.model;
    opened.session.saved_augmentation = opened.doc.augmentation;
    opened.session.saved_probe = project.probe;
  }
  opened.doc.settings = current;
  opened.doc.settings.camera = project.view.camera;
  opened.doc.settings.tone = project.view.tone;
  opened.doc.settings.probe = project.probe;
  return opened;
}

Status saveProjectTo(ProjectSession& session, const DocumentState& doc, const fs::path& path) {
  ProjectSession next = session;
  next.path = path;
  next.base.probe.path = projectProbeOf(doc.settings.probe, nullptr).path;
  const Status saved = saveProject(projectOf(next, doc), path);
  if (!saved) return saved;
  std::error_code ec;
  fs::remove(autosavePath(path), ec);  // older than the project now; nothing to restore
  next.saved_model = doc.model;
  next.saved_augmentation = doc.augmentation;
  next.saved_probe = next.base.probe;
  next.autosaved.reset();
  next.seconds_since_autosave = 0.0;
  session = std::move(next);
  return Status::success();
}

fs::path autosaveFileFor(const ProjectSession& session, const fs::path& folder) {
  return autosavePath(session.path.empty() ? folder / "untitled.relume.json" : session.path);
}

bool autosaveDue(const ProjectSession& session, const DocumentState& doc, bool force) {
  if (!hasUnsavedChanges(session, doc)) return false;
  if (session.autosaved && *session.autosaved == doc.model &&
      session.autosaved_augmentation == doc.augmentation &&
      session.autosaved_probe == session.base.probe) {
    return false;
  }
  return force || session.seconds_since_autosave >= kAutosaveIntervalS;
}

Status writeAutosave(ProjectSession& session, const DocumentState& doc, const fs::path& folder) {
  const fs::path file = autosaveFileFor(session, folder);
  Project project = projectOf(session, doc);
  project.probe.path = projectProbeOf(doc.settings.probe, nullptr).path;
  const Status saved = saveProject(project, file);
  session.seconds_since_autosave = 0.0;
  if (saved) {
    session.autosaved = doc.model;
    session.autosaved_augmentation = doc.augmentation;
    session.autosaved_probe = session.base.probe;
  }
  return saved;
}

}  // namespace relume
