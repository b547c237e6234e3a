#pragma once
// The Xvfb + xdotool harness of the window tests (header-only, as each test executable links
// only test_support.cpp): a child process killed and reaped when it goes out of scope, a
// private X server on a free display, xdotool runs on it, and the fixture that drives the real
// relume window there.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include "support/test_support.h"

namespace relume::test {

inline bool onPath(const std::string& tool) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && ::access((std::filesystem::path(dir) / tool).c_str(), X_OK) == 0) {
      return true;
    }
  }
  return false;
}

inline std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline bool waitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return done();
}

// A child process, killed (and reaped) when this goes out of scope, so nothing outlives a
// failing test.
class Child {
 public:
  struct Spec {
    std::vector<std::string> argv;
    std::string display;  // DISPLAY for the child (empty: leave)
    std::filesystem::path cwd;
    std::filesystem::path out, err;  // redirect stdout/stderr to these files (empty: /dev/null)
    int keep_fd = -1;                // left open across exec (Xvfb's -displayfd)
    std::vector<std::pair<std::string, std::string>> env;  // set in the child
  };
  explicit Child(const Spec& spec) {
    pid_ = ::fork();
    if (pid_ == 0) {
      if (!spec.cwd.empty() && ::chdir(spec.cwd.c_str()) != 0) _exit(126);
      if (!spec.display.empty()) ::setenv("DISPLAY", spec.display.c_str(), 1);
      for (const auto& [name, value] : spec.env) ::setenv(name.c_str(), value.c_str(), 1);
      const int out = ::open(spec.out.empty() ? "/dev/null" : spec.out.c_str(),
                             O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open(spec.err.empty() ? "/dev/null" : spec.err.c_str(),
                             O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (out < 0 || err < 0) _exit(126);
      ::dup2(out, 1);
      ::dup2(err, 2);
      const int in = ::open("/dev/null", O_RDONLY);
      if (in >= 0) ::dup2(in, 0);
      for (int fd = 3; fd < 256; ++fd) {
        if (fd != spec.keep_fd) ::close(fd);
      }
      std::vector<char*> argv;
      for (const std::string& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execvp(argv[0], argv.data());
      _exit(127);
    }
  }
  ~Child() { kill(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }
  /// The exit code once it exits within `timeout` (128 + signal when killed by one).
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    if (status_) return status_;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (pid_ > 0) {
      int status = 0;
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        pid_ = -1;
        break;
      }
      if (std::chrono::steady_clock::now() > end) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return status_;
  }
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    if (!wait(std::chrono::milliseconds(3000))) {
      ::kill(pid_, SIGKILL);
      wait(std::chrono::milliseconds(3000));
    }
  }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

/// A private X server (Xvfb picks a free display and reports it) and xdotool on it.
class XSession {
 public:
  /// Starts Xvfb with a `screen` ("1280x800x24") screen; logs go to `dir`. ok() says whether it
  /// came up.
  XSession(const std::filesystem::path& dir, const std::string& screen) : dir_(dir) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    Child::Spec spec;
    spec.argv = {"Xvfb", "-displayfd", std::to_string(fds[1]), "-screen", "0", screen, "-nolisten",
                 "tcp",  "-noreset"};
    spec.err = dir_ / "xvfb.log";
    spec.keep_fd = fds[1];
    xvfb_ = std::make_unique<Child>(spec);
    ::close(fds[1]);
    std::string number;
    pollfd p{fds[0], POLLIN, 0};
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (number.find('\n') == std::string::npos && std::chrono::steady_clock::now() < end) {
      if (::poll(&p, 1, 200) > 0) {
        char buf[32];
        const ssize_t n = ::read(fds[0], buf, sizeof buf);
        if (n <= 0) break;
        number.append(buf, static_cast<size_t>(n));
      }
    }
    ::close(fds[0]);
    if (number.find('\n') != std::string::npos) {
      display_ = ":" + number.substr(0, number.find('\n'));
    }
  }
  bool ok() const { return !display_.empty(); }
  const std::string& display() const { return display_; }
  std::string log() const { return readFile(dir_ / "xvfb.log"); }

  /// Runs xdotool with `args`; returns its stdout ("" on failure, which also fails the test).
  std::string xdotool(const std::vector<std::string>& args,
                      std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    Child::Spec spec;
    spec.argv = {"xdotool"};
    spec.argv.insert(spec.argv.end(), args.begin(), args.end());
    spec.display = display_;
    spec.out = dir_ / "xdotool.out";
    spec.err = dir_ / "xdotool.err";
    Child tool(spec);
    const std::optional<int> rc = tool.wait(timeout);
    EXPECT_TRUE(rc.has_value() && *rc == 0)
        << "xdotool " << args.front() << " failed: " << readFile(dir_ / "xdotool.err");
    return readFile(dir_ / "xdotool.out");
  }

 private:
  std::filesystem::path dir_;
  std::string display_;
  std::unique_ptr<Child> xvfb_;
};

/// A panel of the window's docked layout, as relume logs it with test hooks (window pixels).
struct PanelRect {
  std::string name;
  int x = 0, y = 0, w = 0, h = 0;
};

struct Layout {
  int width = 0, height = 0, status_top = 0;
  std::vector<PanelRect> panels;
  const PanelRect* find(const std::string& name) const {
    for (const PanelRect& p : panels) {
      if (p.name == name) return &p;
    }
    return nullptr;
  }
};

/// The last "layout WxH (status bar at S): NAME X,Y WxH; ..." line of `log`.
inline std::optional<Layout> lastLayout(const std::string& log) {
  const std::regex line("layout ([0-9]+)x([0-9]+) \\(status bar at ([0-9]+)\\):([^\n]*)");
  std::optional<Layout> found;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator();
       ++it) {
    Layout layout;
    layout.width = std::stoi((*it)[1]);
    layout.height = std::stoi((*it)[2]);
    layout.status_top = std::stoi((*it)[3]);
    const std::string panels = (*it)[4];
    const std::regex panel(" ([A-Za-z ]+) (-?[0-9]+),(-?[0-9]+) ([0-9]+)x([0-9]+);");
    for (auto p = std::sregex_iterator(panels.begin(), panels.end(), panel);
         p != std::sregex_iterator(); ++p) {
      layout.panels.push_back({(*p)[1], std::stoi((*p)[2]), std::stoi((*p)[3]), std::stoi((*p)[4]),
                               std::stoi((*p)[5])});
    }
    found = layout;
  }
  return found;
}

/// The fixture of the window tests: a private 1280x800 X server (the test is skipped without
/// Xvfb and xdotool), the test's output folder, and the real relume window (RELUME_BINARY)
/// started there and driven with real X input. What relume prints is how the tests follow it.
class WindowTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!onPath("Xvfb") || !onPath("xdotool")) {
      GTEST_SKIP() << "needs Xvfb and xdotool (Debian packages xvfb, xdotool) on PATH";
    }
    dir_ = outputDir();
    x_ = std::make_unique<XSession>(dir_, screen_);
    ASSERT_TRUE(x_->ok()) << "Xvfb did not start: " << x_->log();
  }

  /// Starts relume with `--size WxH` and `args` in the output folder (stdout and stderr to
  /// NAME.out and NAME.err there, which log() then reads), waits for its window, moves the
  /// pointer to `pointer` and focuses it. Returns the window's id, "" when it did not come up.
  std::string start(std::unique_ptr<Child>& child, const std::vector<std::string>& args,
                    const std::string& name, glm::ivec2 size, glm::ivec2 pointer) {
    Child::Spec spec;
    spec.argv = {RELUME_BINARY, "--size", std::to_string(size.x) + "x" + std::to_string(size.y)};
    spec.argv.insert(spec.argv.end(), args.begin(), args.end());
    spec.display = x_->display();
    spec.env = {{"RELUME_TEST_HOOKS", "1"}};  // widgets' places on stdout (ui/mode.h EventLog)
    spec.cwd = dir_;
    spec.out = dir_ / (name + ".out");
    spec.err = dir_ / (name + ".err");
    out_ = spec.out;
    err_ = spec.err;
    child = std::make_unique<Child>(spec);
    if (!child->started()) return "";
    const std::string found = x_->xdotool({"search", "--sync", "--onlyvisible", "--name", "Relume"},
                                          std::chrono::seconds(60));
    if (found.empty()) return "";
    const std::string window = found.substr(0, found.find('\n'));
    x_->xdotool(
        {"mousemove", "--window", window, std::to_string(pointer.x), std::to_string(pointer.y)});
    x_->xdotool({"windowfocus", window});
    return window;
  }

  /// The last started window's stdout so far.
  std::string log() const { return readFile(out_); }
  /// How often `text` stands in log().
  int count(const std::string& text) const {
    const std::string l = log();
    int n = 0;
    for (size_t at = l.find(text); at != std::string::npos; at = l.find(text, at + 1)) ++n;
    return n;
  }
  /// Waits until log() holds `text` (at least `n` times); a timeout fails the test, showing
  /// stdout and stderr.
  bool waitLog(const std::string& text) { return waitLog(text, wait_timeout_); }
  bool waitLog(const std::string& text, std::chrono::milliseconds timeout) {
    const bool found = waitUntil([&] { return log().find(text) != std::string::npos; }, timeout);
    EXPECT_TRUE(found) << "no '" << text << "' on stdout:\n"
                       << log() << "\nstderr:\n"
                       << readFile(err_);
    return found;
  }
  bool waitCount(const std::string& text, int n) { return waitCount(text, n, wait_timeout_); }
  bool waitCount(const std::string& text, int n, std::chrono::milliseconds timeout) {
    const bool found = waitUntil([&] { return count(text) >= n; }, timeout);
    EXPECT_TRUE(found) << "not " << n << " x '" << text << "' on stdout:\n"
                       << log() << "\nstderr:\n"
                       << readFile(err_);
    return found;
  }
  /// The last "NAME at X,Y" relume announced: where a widget the test clicks is drawn.
  std::optional<glm::ivec2> anchor(const std::string& name) const {
    const std::string l = log();
    const std::regex re(name + " at ([0-9]+),([0-9]+)");
    std::optional<glm::ivec2> found;
    for (auto it = std::sregex_iterator(l.begin(), l.end(), re); it != std::sregex_iterator();
         ++it) {
      found = glm::ivec2(std::stoi((*it)[1]), std::stoi((*it)[2]));
    }
    return found;
  }

  /// Clicks the close button of the docked panel `name` (from the last layout logged).
  void closePanel(const std::string& window, const std::string& name) {
    const std::optional<Layout> layout = lastLayout(log());
    const PanelRect* panel = layout ? layout->find(name) : nullptr;
    ASSERT_NE(panel, nullptr) << "no panel " << name << " in the layout:\n" << log();
    click(window, {panel->x + panel->w - 12, panel->y + 9});
  }

  /// A left click at window pixel `at`, with pauses so that a frame sees each event.
  void click(const std::string& window, glm::ivec2 at) {
    x_->xdotool({"mousemove", "--window", window, std::to_string(at.x), std::to_string(at.y),
                 "sleep", "0.2", "click", "1", "sleep", "0.2"});
  }
  /// A left-button drag from `from` to `to` in six steps, with pauses so that frames see each.
  void drag(const std::string& window, glm::ivec2 from, glm::ivec2 to) {
    std::vector<std::string> a = {"mousemove",
                                  "--window",
                                  window,
                                  std::to_string(from.x),
                                  std::to_string(from.y),
                                  "sleep",
                                  "0.15",
                                  "mousedown",
                                  "1",
                                  "sleep",
                                  "0.1"};
    for (int i = 1; i <= 6; ++i) {
      const glm::ivec2 p = from + (to - from) * i / 6;
      a.insert(a.end(), {"mousemove", "--window", window, std::to_string(p.x), std::to_string(p.y),
                         "sleep", "0.05"});
    }
    a.insert(a.end(), {"sleep", "0.15", "mouseup", "1", "sleep", "0.15"});
    x_->xdotool(a);
  }
  /// The keys (xdotool names: "o", "ctrl+z", "Left") one after another.
  void keys(const std::vector<std::string>& names) {
    std::vector<std::string> a;
    for (const std::string& k : names) a.insert(a.end(), {"key", k, "sleep", "0.15"});
    x_->xdotool(a);
  }

  /// True with RELUME_UPDATE_DOCS=1: the tests also write their pictures into docs/images.
  static bool updateDocs() {
    const char* update = std::getenv("RELUME_UPDATE_DOCS");
    return update && std::string(update) == "1";
  }
  /// F12 with the pointer at `pointer` (over the view); waits for relume's numbered file and
  /// copies it to `name` in the output folder (and to docs/images with `docs` and
  /// RELUME_UPDATE_DOCS=1).
  void screenshot(const std::string& window, const std::string& name, bool docs = true,
                  glm::ivec2 pointer = {1000, 650}) {
    const std::filesystem::path shot =
        dir_ / ("relume-screenshot-" + std::string(shot_ < 10 ? "00" : "0") +
                std::to_string(shot_) + ".png");
    ++shot_;
    x_->xdotool({"mousemove", "--window", window, std::to_string(pointer.x),
                 std::to_string(pointer.y), "sleep", "0.5", "key", "F12"});
    ASSERT_TRUE(waitUntil([&] { return std::filesystem::exists(shot); }, std::chrono::seconds(30)))
        << readFile(err_);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // written, then announced
    std::filesystem::copy_file(shot, dir_ / name,
                               std::filesystem::copy_options::overwrite_existing);
    if (docs && updateDocs()) {
      const std::filesystem::path images =
          std::filesystem::path(RELUME_SAMPLES).parent_path() / "docs" / "images";
      std::filesystem::create_directories(images);
      std::filesystem::copy_file(shot, images / name,
                                 std::filesystem::copy_options::overwrite_existing);
    }
  }

  /// Ctrl+Q (to the focused window), then the exit code must be 0 within `timeout`. With
  /// unsaved work relume asks first: a second Ctrl+Q quits without saving (the work stays in the
  /// autosave). Call it in ASSERT_NO_FATAL_FAILURE, so that the test stops when relume does not
  /// quit.
  void quit(std::unique_ptr<Child>& child,
            std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
    const int asked_before = count("unsaved changes: asking before quitting");
    keys({"ctrl+q"});
    std::optional<int> rc = child->wait(std::chrono::milliseconds(1500));
    if (!rc && count("unsaved changes: asking before quitting") > asked_before) {
      keys({"ctrl+q"});
    }
    if (!rc) rc = child->wait(timeout);
    ASSERT_TRUE(rc.has_value()) << "relume did not quit on Ctrl+Q";
    EXPECT_EQ(*rc, 0) << readFile(err_);
  }

  std::filesystem::path dir_, out_, err_;
  int shot_ = 0;                        // the next screenshot's number
  std::string screen_ = "1280x800x24";  // the X server's screen (set before SetUp)
  std::unique_ptr<XSession> x_;
  std::chrono::milliseconds wait_timeout_ = std::chrono::seconds(60);  // waitLog's default
};

}  // namespace relume::test
