// relume: the panorama viewer window, or a command-line subcommand (app/cli.h).
//   relume                      open the window on the bundled sample probe; without a display,
//                               render the sample's standard views headless instead
//   relume PROBEFILE [options]  open the window on a probe; without a display, render its
//                               standard views headless instead
//   relume --project FILE       open the window on a scene project (its probe, view and model)
//   relume <command> ...        convert, view, info, views, help (no window)
// Window options: --size WxH, --frames N (quit after N frames; GL errors then fail the run),
// --screenshot PATH (save the last frame as PNG), --continuous (redraw without waiting for
// input, to measure frame times). F12 saves a screenshot at any time.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "app/cli.h"
#include "ui/viewer.h"

namespace {

namespace fs = std::filesystem;

constexpr const char* kSampleProbe = "samples/probes/interior.exr";

// The bundled sample: beside the executable or in one of its parent folders (build trees,
// installs), else under the current folder.
fs::path findSampleProbe() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (fs::path dir = exe.parent_path(); !dir.empty(); dir = dir.parent_path()) {
      if (fs::exists(dir / kSampleProbe, ec)) return dir / kSampleProbe;
      if (dir == dir.root_path()) break;
    }
  }
  if (fs::exists(kSampleProbe, ec)) return fs::absolute(kSampleProbe, ec);
  return {};
}

bool displayAvailable() {
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x11 && *x11) || (wayland && *wayland);
}

void printUsage() {
  std::cout
      << "usage: relume [PROBEFILE] [--project FILE] [--size WxH] [--frames N]\n"
         "              [--screenshot PATH] [--continuous]\n"
         "       relume <command> ...   (relume help lists the commands)\n"
         "In the window: drag to look around, scroll or +/- to zoom, arrows turn, R resets,\n"
         "Ctrl+Z / Ctrl+Shift+Z (Ctrl+Y) undo/redo, Ctrl+O open a probe, Ctrl+S save the project\n"
         "(the view before there is one), Ctrl+Shift+S save the project as, F12 screenshot,\n"
         "Ctrl+Q quit.\n"
         "Modelling tools: N navigate, L line (X/Y/Z axis; Shift: of the selected line), W wall, C "
         "ceiling, T rectangle,\n"
         "B box, M scale, S select; right or middle drag turns the view in any tool; Escape\n"
         "cancels, Delete removes the selection, V vanishing lines, G loupe.\n";
}

bool parseSize(const std::string& text, int* width, int* height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X')) {
    return false;
  }
  if (w < 64 || h < 64 || w > 16384 || h > 16384) return false;
  *width = w;
  *height = h;
  return true;
}

// A first word that is no command, no option and no file, and reads like a command ("veiw"),
// is a mistyped command, not a probe to open.
bool looksLikeCommand(const std::string& word) {
  std::error_code ec;
  if (word.empty() || word[0] == '-' || fs::exists(word, ec)) return false;
  return std::all_of(word.begin(), word.end(),
                     [](unsigned char c) { return std::islower(c) || c == '-'; });
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && relume::cli::isCommand(args[0])) return relume::cli::runCommand(args);
  if (!args.empty() && looksLikeCommand(args[0])) {
    // runCommand says "unknown command", with the nearest one, and exits 2.
    return relume::cli::runCommand(args);
  }

  relume::ViewerOptions options;
  // The window tests' hooks (widgets' places on stdout); not a user option.
  const char* test_hooks = std::getenv("RELUME_TEST_HOOKS");
  options.test_hooks = test_hooks && std::string(test_hooks) == "1";
  bool explicit_probe = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* name) -> const std::string* {
      if (i + 1 >= args.size()) {
        std::cerr << "relume: " << name << " needs a value\n";
        return nullptr;
      }
      return &args[++i];
    };
    if (a == "--help" || a == "-h") {
      printUsage();
      return 0;
    } else if (a == "--size") {
      const std::string* v = value("--size");
      if (!v) return 1;
      if (!parseSize(*v, &options.width, &options.height)) {
        std::cerr << "relume: --size wants WxH (64..16384), got '" << *v << "'\n";
        return 1;
      }
    } else if (a == "--frames") {
      const std::string* v = value("--frames");
      if (!v) return 1;
      char* end = nullptr;
      const long n = std::strtol(v->c_str(), &end, 10);
      if (end == v->c_str() || *end != '\0' || n < 1 || n > 100000000) {
        std::cerr << "relume: --frames wants a positive count, got '" << *v << "'\n";
        return 1;
      }
      options.max_frames = static_cast<int>(n);
    } else if (a == "--screenshot") {
      const std::string* v = value("--screenshot");
      if (!v) return 1;
      options.screenshot_path = *v;
    } else if (a == "--project") {
      const std::string* v = value("--project");
      if (!v) return 1;
      options.project_path = *v;
    } else if (a == "--continuous") {
      options.continuous = true;
    } else if (a == "--screenshot-on-key") {
      // F12 always saves a screenshot; accepted for scripts that name the key.
      if (!value("--screenshot-on-key")) return 1;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "relume: unknown option '" << a << "'\n";
      printUsage();
      return 1;
    } else if (explicit_probe) {
      std::cerr << "relume: one probe file at a time ('" << options.probe_path << "', '" << a
                << "')\n";
      return 1;
    } else {
      options.probe_path = a;
      explicit_probe = true;
    }
  }

  const fs::path sample = findSampleProbe();
  if (!explicit_probe && options.project_path.empty()) {
    if (sample.empty()) {
      std::cerr << "relume: the sample probe " << kSampleProbe
                << " was not found beside the executable or in the current folder\n";
    } else {
      options.probe_path = sample.string();
    }
  }

  std::string why_no_window = "no display (DISPLAY and WAYLAND_DISPLAY are not set)";
  if (displayAvailable()) {
    relume::Expected<int> ran = relume::runViewer(options);
    if (ran) return ran.value();
    why_no_window = ran.error().message;
  }
  if (!options.project_path.empty() || (!args.empty() && !explicit_probe)) {
    std::cerr << "relume: cannot open the window: " << why_no_window
              << "\n(use `relume view` or `relume convert` to work without one)\n";
    return 1;
  }
  if (explicit_probe) {
    // As for the sample: the probe's views, rendered headless.
    std::cerr << "relume: cannot open the window: " << why_no_window << "\n";
    std::cout << "relume: rendering the views of " << options.probe_path
              << " headless into relume-views/\n";
    return relume::cli::renderSampleViews(options.probe_path, "relume-views");
  }
  // The main job without a display: the sample's views, rendered headless.
  std::cerr << "relume: cannot open the window: " << why_no_window << "\n";
  if (sample.empty()) return 1;
  std::cout << "relume: rendering the sample probe's views headless into relume-views/\n";
  return relume::cli::renderSampleViews(sample, "relume-views");
}
