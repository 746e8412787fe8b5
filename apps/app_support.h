// Small helpers shared by the command-line tools: output checks before any work, and plots.
#pragma once

#include <string>

namespace curvemesh::app {

/// Throws Error(Stage::cli, ExitCode::input) unless `path` can be created: its directory exists and
/// is writable and `path` is not a directory. `what` names the file in the message ("output", ...).
void check_writable(const std::string& path, const char* what);

/// Full path of program `name` on $PATH, or "" when absent.
std::string find_program(const std::string& name);

/// Checks a --plot path before any work: .svg, or .png when rsvg-convert (Debian librsvg2-bin) is
/// installed; Error(Stage::cli, ExitCode::usage) otherwise. Returns the converter for PNG, else "".
std::string check_plot_path(const std::string& path);

/// Writes the SVG document `svg` atomically to `path` (.svg), or converts it to PNG with
/// `converter` (from check_plot_path) and writes that atomically.
void write_plot(const std::string& path, const std::string& svg, const std::string& converter);

}  // namespace curvemesh::app
