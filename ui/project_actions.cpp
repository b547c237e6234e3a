#include "ui/project_actions.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdio>

#include "ui/prompts.h"

namespace relume {

namespace {

// ", 2 objects" for the log lines of open and save; nothing without render mode's objects.
std::string objectCount(const DocumentState& doc) {
  const size_t n = doc.augmentation.objects.size();
  return n == 0 ? std::string() : ", " + std::to_string(n) + (n == 1 ? " object" : " objects");
}

// Ctrl+S / Ctrl+Shift+S pressed this frame (outside text fields' own shortcuts).
struct SaveKeys {
  bool save = false, save_as = false;
};
SaveKeys saveKeys(const std::vector<InputEvent>& events) {
  SaveKeys keys;
  for (const InputEvent& e : events) {
    if (e.kind != InputEvent::Kind::kKey || e.action != GLFW_PRESS || e.key != GLFW_KEY_S) continue;
    if ((e.mods & GLFW_MOD_CONTROL) == 0) continue;
    if ((e.mods & GLFW_MOD_SHIFT) != 0) {
      keys.save_as = true;
    } else {
      keys.save = true;
    }
  }
  return keys;
}

}  // namespace

ProjectActions::ProjectActions(DocumentState& doc, UndoStack<DocumentState>& undo,
                               ProbeDisplay& display, EventLog& log, PanelVisibility& visible,
                               std::filesystem::path folder, std::function<void()> replaced)
    : doc_(doc),
      undo_(undo),
      display_(display),
      log_(log),
      visible_(visible),
      folder_(std::move(folder)),
      replaced_(std::move(replaced)) {
  dialog_.browser.enter(folder_);
}

std::string ProjectActions::statusField() const {
  return projectName(session_) + (unsaved() ? "*" : "");
}

void ProjectActions::autosave(const char* why) {
  const Status written = writeAutosave(session_, doc_, folder_);
  const std::filesystem::path file = autosaveFileFor(session_, folder_);
  if (written) {
    log_.line("autosaved " + file.string() + why);
    message_.set("autosaved unsaved work to " + file.filename().string(), false);
  } else {
    message_.set(written.message(), true);
    log_.error(written.message());
  }
}

bool ProjectActions::open(const std::string& path) {
  Expected<OpenedProject> opened = openProjectFile(path, doc_.settings);
  if (!opened) {
    dialog_.message = opened.error().message;
    dialog_.message_is_error = true;
    message_.set(opened.error().message, true);
    log_.error(opened.error().message);
    return false;
  }
  if (autosaveDue(session_, doc_, /*force=*/true)) autosave(" before opening a project");
  session_ = opened->session;
  doc_ = opened->doc;
  undo_ = UndoStack<DocumentState>(doc_);
  replaced_();
  if (!doc_.settings.probe.path.empty()) {
    display_.requestLoad(doc_.settings.probe, ProbeDisplay::Intent::kInitial);
  }
  std::string line = "opened project " + path + " (" + std::to_string(doc_.model.lines.size()) +
                     " lines, " + std::to_string(doc_.model.primitives.size()) + " primitives" +
                     objectCount(doc_) + ")";
  log_.line(line);
  for (const std::string& note : opened->notes) {
    log_.line("project: " + note);
    line += "; " + note;
  }
  dialog_.message = line;
  dialog_.message_is_error = false;
  message_.set(line, false);
  return true;
}

bool ProjectActions::save(const std::string& path) {
  const Status saved = saveProjectTo(session_, doc_, path);
  dialog_.message = saved ? "saved " + path : saved.message();
  dialog_.message_is_error = !saved;
  message_.set(dialog_.message, !saved);
  if (saved) {
    log_.line("saved project " + path + " (" + std::to_string(doc_.model.lines.size()) +
              " lines, " + std::to_string(doc_.model.primitives.size()) + " primitives" +
              objectCount(doc_) + ")");
  } else {
    log_.error(saved.message());
  }
  return saved.ok();
}

void ProjectActions::showDialog(ProjectDialogState::Mode mode) {
  dialog_.mode = mode;
  visible_.project_dialog = true;
  dialog_.focus_path = true;
  dialog_.message.clear();
  if (!session_.path.empty()) {
    dialog_.path = session_.path.string();
    dialog_.browser.enter(session_.path.parent_path());
  }
}

void ProjectActions::openProbe(const ProbeSource& source) {
  std::error_code ec;
  const bool replaces = !session_.path.empty() && !session_.base.probe.path.empty() &&
                        std::filesystem::absolute(source.path, ec) != session_.base.probe.path;
  if (replaces) {
    pending_probe_ = source;
    replace_prompt_ = true;
    log_.line("asking before replacing the project's probe");
    return;
  }
  display_.requestLoad(source, ProbeDisplay::Intent::kOpen);
}

void ProjectActions::probeLoaded(const ProbeDisplay::Finished& done) {
  if (!done.probe) {
    message_.set(done.error, true);
    log_.error(done.error);
    return;
  }
  if (done.intent != ProbeDisplay::Intent::kRestore) {
    doc_.settings.probe = done.source;
    // The project keeps the mapping as resolved, so reopening it detects nothing again. A new
    // probe starts at its automatic exposure; a project's keeps the saved one.
    if (session_.path.empty() || done.intent == ProbeDisplay::Intent::kOpen) {
      session_.base.probe = projectProbeOf(done.source, done.probe.get());
      doc_.settings.tone.exposure_stops = done.probe->auto_exposure.exposure_stops;
    }
    if (done.intent == ProbeDisplay::Intent::kInitial) {
      undo_ = UndoStack<DocumentState>(doc_);
    } else {
      undo_.push(doc_);
      undo_.endMerge();
    }
    log_.line("loaded " + done.source.path.string());
  }
  char line[256];
  std::snprintf(line, sizeof line, "loaded %s in %.2f s",
                done.source.path.filename().string().c_str(), done.probe->seconds);
  if (done.intent == ProbeDisplay::Intent::kInitial && !session_.path.empty() &&
      !message_.text().empty()) {
    // A project's own probe: keep what opening the project said (a restored autosave).
    message_.set(message_.text() + "; " + line, message_.error());
  } else {
    message_.set(line, false);
  }
}

void ProjectActions::actions(Frame& frame) {
  const MenuActions& menu = frame.menu;
  // Ctrl+S saves the project once there is one (a file, or modelling work); before that it
  // keeps its viewer meaning, "Save view as".
  const SaveKeys keys = saveKeys(frame.events);
  const bool typing = frame.capture.text_input;
  const bool key_save_project = keys.save && (!session_.path.empty() || unsaved()) && !typing;
  if (key_save_project || keys.save_as) frame.save_view = false;
  if (menu.new_project) {
    if (autosaveDue(session_, doc_, /*force=*/true)) autosave(" before a new project");
    session_ = newProjectSession(doc_.settings.probe, display_.shown());
    doc_.model = ModelState{};
    doc_.augmentation = Augmentation{};
    undo_ = UndoStack<DocumentState>(doc_);
    replaced_();
    frame.edited = doc_;
    message_.set("new project for " + doc_.settings.probe.path.filename().string(), false);
    log_.line("new project");
  }
  if (menu.open_project) showDialog(ProjectDialogState::Mode::kOpen);
  if (menu.save_project_as || (keys.save_as && !typing)) {
    showDialog(ProjectDialogState::Mode::kSaveAs);
  } else if (menu.save_project || key_save_project) {
    if (session_.path.empty()) {
      showDialog(ProjectDialogState::Mode::kSaveAs);
    } else {
      save(session_.path.string());
    }
  }
  bool enter = false, escape = false;
  for (const InputEvent& e : frame.events) {
    if (e.kind != InputEvent::Kind::kKey || e.action != GLFW_PRESS) continue;
    enter |= e.key == GLFW_KEY_ENTER || e.key == GLFW_KEY_KP_ENTER;
    escape |= e.key == GLFW_KEY_ESCAPE;
  }
  switch (DrawReplaceProbePrompt(&replace_prompt_, projectName(session_),
                                 session_.base.probe.path.filename().string(),
                                 pending_probe_.path.filename().string(), enter, escape)) {
    case ReplaceProbeChoice::kReplace:
      log_.line("replacing the project's probe with " + pending_probe_.path.string());
      display_.requestLoad(pending_probe_, ProbeDisplay::Intent::kOpen);
      break;
    case ReplaceProbeChoice::kCancel:
      log_.line("kept the project's probe");
      message_.set("kept the project's probe " + session_.base.probe.path.filename().string(),
                   false);
      break;
    case ReplaceProbeChoice::kNone:
      break;
  }
  switch (DrawQuitPrompt(&quit_prompt_, projectName(session_), enter, escape)) {
    case QuitChoice::kSave:
      if (session_.path.empty()) {
        showDialog(ProjectDialogState::Mode::kSaveAs);
        message_.set("save the project, then quit", false);
      } else if (save(session_.path.string())) {
        quit_ = true;
      }
      break;
    case QuitChoice::kQuitWithoutSaving:
      quit_ = true;
      break;
    case QuitChoice::kCancel:
      log_.line("quit cancelled");
      break;
    case QuitChoice::kNone:
      break;
  }
  if (visible_.project_dialog && DrawProjectDialog(&visible_.project_dialog, dialog_)) {
    const std::string path = dialog_.path;
    const bool done = dialog_.mode == ProjectDialogState::Mode::kOpen ? open(path) : save(path);
    if (done) visible_.project_dialog = false;
    frame.edited = doc_;  // an opened project replaced the document
  }
}

void ProjectActions::tick(double seconds) {
  session_.seconds_since_autosave += seconds;
  if (autosaveDue(session_, doc_)) autosave("");
}

void ProjectActions::askBeforeQuitting() {
  quit_prompt_ = true;
  log_.line("unsaved changes: asking before quitting");
}

bool ProjectActions::closeRequested() {
  if (quit_ || !unsaved()) return true;
  if (!quit_prompt_) askBeforeQuitting();
  return false;
}

void ProjectActions::quitRequested() {
  if (quit_prompt_ || !unsaved()) {
    quit_ = true;
  } else {
    askBeforeQuitting();
  }
}

void ProjectActions::autosaveOnQuit() {
  if (autosaveDue(session_, doc_, /*force=*/true)) autosave(" on quit");
}

}  // namespace relume
