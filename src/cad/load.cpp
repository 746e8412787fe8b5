// load_cad: read STEP/IGES, heal, sew, make solids (placeholder until step 2).
#include "curvemesh/cad/occt_model.h"
#include "curvemesh/core/error.h"

namespace curvemesh {
CadModel load_cad(const std::string& path, const CadOptions& options, const Log& log) {
  throw Error(Stage::cad, ExitCode::input, "cad: load_cad not implemented yet: " + path);
}
}  // namespace curvemesh
