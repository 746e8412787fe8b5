// Errors thrown at the library's API boundary, and the CLI exit codes they map to.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace curvemesh {

/// Documented process exit codes (README "Exit codes").
enum class ExitCode : int {
  ok = 0,
  usage = 2,           // bad command line or option value
  input = 3,           // input missing, unreadable, or with no closed solid; output not writable
  meshing = 4,         // surface or volume meshing failed
  curving = 5,         // curving did not converge, or the curved mesh is not certified valid
};

/// The pipeline stage that raised an error.
enum class Stage { cli, cad, surface, volume, curving, optimize, quality, io };

const char* stage_name(Stage stage);

/// One error type for the whole library. `entity` names the CAD entity involved, if any
/// (e.g. "face 12"), so the message can point at it.
class Error : public std::runtime_error {
 public:
  Error(Stage stage, ExitCode code, const std::string& message)
      : std::runtime_error(message), stage_(stage), code_(code) {}
  Stage stage() const { return stage_; }
  ExitCode code() const { return code_; }

 private:
  Stage stage_;
  ExitCode code_;
};

}  // namespace curvemesh

/// Always-on check: throws curvemesh::Error(stage, code, msg) when `cond` is false.
/// `msg` may use stream syntax: CURVEMESH_VERIFY(n > 0, Stage::cad, ExitCode::input, "n=" << n).
#define CURVEMESH_VERIFY(cond, stage, code, msg)                                 \
  do {                                                                           \
    if (!(cond)) {                                                               \
      std::ostringstream curvemesh_verify_os;                                    \
      curvemesh_verify_os << msg;                                                \
      throw ::curvemesh::Error((stage), (code), curvemesh_verify_os.str());      \
    }                                                                            \
  } while (0)
