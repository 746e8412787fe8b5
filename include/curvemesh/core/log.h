// A small logger passed explicitly to every stage (no global state).
// The library never prints to stdout; the sink decides where messages go.
#pragma once

#include <chrono>
#include <functional>
#include <sstream>
#include <string>

namespace curvemesh {

enum class LogLevel { quiet = 0, info = 1, verbose = 2 };

/// `sink` receives every message at or below `level`; the default sink writes to stderr.
struct Log {
  LogLevel level = LogLevel::info;
  std::function<void(LogLevel, const std::string&)> sink;

  void info(const std::string& message) const { emit(LogLevel::info, message); }
  void verbose(const std::string& message) const { emit(LogLevel::verbose, message); }
  void emit(LogLevel at, const std::string& message) const;
  bool enabled(LogLevel at) const { return at != LogLevel::quiet && at <= level; }
};

/// A logger that drops everything (for tests).
Log silent_log();

/// Wall-clock stopwatch in seconds.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace curvemesh
