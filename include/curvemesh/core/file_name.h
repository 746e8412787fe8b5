// File-name helpers shared by the readers, the writers and the command-line tools.
#pragma once

#include <string>

namespace curvemesh {

/// `text` in lower case (ASCII letters only).
std::string lower_case(std::string text);

/// The extension of `path` with its dot, in lower case ("" when none): "dir/Part.STEP" -> ".step".
std::string lower_extension(const std::string& path);

}  // namespace curvemesh
