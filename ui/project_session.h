#pragma once
// The scene project open in the window (the window half of "Scene projects"): its file, what was
// last saved (so the title can say "*" when there are unsaved changes), the autosave schedule,
// and the probe a project stores for the one the viewer shows. Headless: the
// viewer calls these and shows their messages.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "reconstruct/base/result.h"
#include "reconstruct/scene/project.h"
#include "ui/modelling_document.h"
#include "ui/viewer_settings.h"

namespace relume {

struct LoadedProbe;

/// Autosave at most this often while there are unsaved changes.
inline constexpr double kAutosaveIntervalS = 60.0;

struct ProjectSession {
  std::filesystem::path path;  // empty: untitled (never saved)
  /// What the document does not hold: the format version, the probe's mapping details.
  Project base;
  ModelState saved_model;                               // as last opened or saved
  Augmentation saved_augmentation;                      // render mode's edits, likewise
  ProbeSource saved_probe = defaultProjectProbe();      // base.probe as last opened or saved
  std::optional<ModelState> autosaved;                  // as last autosaved (since the last save)
  Augmentation autosaved_augmentation;                  // with it
  ProbeSource autosaved_probe = defaultProjectProbe();  // base.probe as last autosaved
  double seconds_since_autosave = 0.0;                  // advanced by the viewer each frame
};

/// The name shown in the title: the project file's name, else "untitled".
std::string projectName(const ProjectSession& session);
/// True when the document's model or augmentation, or a saved project's probe (another image opened
/// inside it), differs from the one last saved; view changes are not unsaved work.
bool hasUnsavedChanges(const ProjectSession& session, const DocumentState& doc);
/// "Relume - room.relume.json*" (project), "Relume - interior.exr" (untitled, nothing modelled),
/// "Relume - untitled (interior.exr)*".
std::string windowTitle(const ProjectSession& session, const DocumentState& doc,
                        const std::string& probe_file_name);

/// The probe a project stores for the probe the viewer shows: `loaded`'s source as it resolved
/// (resolvedSource: nothing left to guess or detect on reopening), else `source` itself; the path
/// made absolute.
ProbeSource projectProbeOf(const ProbeSource& source, const LoadedProbe* loaded);

/// The project as it would be written now: base + the document's model, augmentation, probe and
/// view.
Project projectOf(const ProjectSession& session, const DocumentState& doc);

/// A new untitled project for the probe shown (`loaded` may be null: the source alone).
ProjectSession newProjectSession(const ProbeSource& source, const LoadedProbe* loaded);

struct OpenedProject {
  ProjectSession session;
  DocumentState doc;               // the document the project restores
  std::vector<std::string> notes;  // "opened the autosave, newer than ...", field warnings
  bool from_autosave = false;
};
/// Opens `path` (the newer autosave when there is one, loadNewest); errors name the field.
/// `current` provides the view settings a project does not store (sharpening).
Expected<OpenedProject> openProjectFile(const std::filesystem::path& path,
                                        const ViewerSettings& current);

/// Saves to `path` (atomic) and makes it the session's file; the autosave beside it is removed.
Status saveProjectTo(ProjectSession& session, const DocumentState& doc,
                     const std::filesystem::path& path);

/// Where the autosave goes: beside the project, or for an untitled one in `folder`.
std::filesystem::path autosaveFileFor(const ProjectSession& session,
                                      const std::filesystem::path& folder);
/// True when an autosave is due: unsaved changes not yet autosaved and the interval has passed
/// (or `force`, on quit).
bool autosaveDue(const ProjectSession& session, const DocumentState& doc, bool force = false);
/// Writes the autosave (atomically) and records it.
Status writeAutosave(ProjectSession& session, const DocumentState& doc,
                     const std::filesystem::path& folder);

}  // namespace relume
