#include "curvemesh/core/file_name.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace curvemesh {

std::string lower_case(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string lower_extension(const std::string& path) {
  return lower_case(std::filesystem::path(path).extension().string());
}

}  // namespace curvemesh
