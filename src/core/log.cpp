#include "curvemesh/core/log.h"

#include <iostream>

namespace curvemesh {

void Log::emit(LogLevel at, const std::string& message) const {
  if (!enabled(at)) return;
  if (sink) {
    sink(at, message);
  } else {
    std::cerr << message << '\n';
  }
}

Log silent_log() {
  Log log;
  log.level = LogLevel::quiet;
  return log;
}

}  // namespace curvemesh
