#include "curvemesh/core/error.h"

namespace curvemesh {

const char* stage_name(Stage stage) {
  switch (stage) {
    case Stage::cli: return "cli";
    case Stage::cad: return "cad";
    case Stage::surface: return "surface";
    case Stage::volume: return "volume";
    case Stage::curving: return "curving";
    case Stage::optimize: return "optimize";
    case Stage::quality: return "quality";
    case Stage::io: return "io";
  }
  return "unknown";
}

}  // namespace curvemesh
