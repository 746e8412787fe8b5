// Internal to the cad module: OpenCASCADE's faults (signals) as Standard_Failure exceptions.
//
// Damaged files make OCCT's readers and healers dereference null handles (seen: SIGSEGV in
// StepToTopoDS_TranslateFace::Init on STEP files with a few bytes changed). With OSD's signal
// handlers installed, OCC_CATCH_SIGNALS turns such a signal on this thread into an OSD_SIGSEGV
// (a Standard_Failure) thrown from the guarded call, which the caller reports as a bad input.
// The cad target is compiled with OCC_CONVERT_SIGNALS, as OCCT itself is on Linux.
#pragma once

#include <OSD.hxx>
#include <Standard_ErrorHandler.hxx>
#include <Standard_Failure.hxx>

#include <csignal>
#include <utility>
#include <vector>

namespace curvemesh::cad_detail {

/// Installs OSD's signal handlers (no floating-point traps) while alive and gives back the
/// previous handlers of every signal afterwards, so that the rest of the program keeps its own.
/// SIGSEGV and SIGBUS are handled on an alternate stack: a damaged STEP file can make OCCT recurse
/// without end (seen: an ORIENTED_EDGE that refers to itself, StepShape_OrientedEdge::EdgeStart /
/// EdgeEnd), and the overflow's SIGSEGV has no stack of its own to run the handler on.
class OcctSignalScope {
 public:
  OcctSignalScope() : alt_stack_(kAltStackBytes) {
    for (int s = 1; s < kSignals; ++s) ::sigaction(s, nullptr, &saved_[s]);
    stack_t stack = {};
    stack.ss_sp = alt_stack_.data();
    stack.ss_size = alt_stack_.size();
    ::sigaltstack(&stack, &saved_stack_);
    OSD::SetSignal(OSD_SignalMode_Set, Standard_False);
    for (int s : {SIGSEGV, SIGBUS}) {
      struct sigaction action;
      ::sigaction(s, nullptr, &action);
      action.sa_flags |= SA_ONSTACK;
      ::sigaction(s, &action, nullptr);
    }
  }
  ~OcctSignalScope() {
    for (int s = 1; s < kSignals; ++s)
      if (s != SIGKILL && s != SIGSTOP) ::sigaction(s, &saved_[s], nullptr);
    ::sigaltstack(&saved_stack_, nullptr);
  }
  OcctSignalScope(const OcctSignalScope&) = delete;
  OcctSignalScope& operator=(const OcctSignalScope&) = delete;

 private:
  static constexpr int kSignals = 32;
  static constexpr size_t kAltStackBytes = 1 << 18;
  std::vector<char> alt_stack_;
  stack_t saved_stack_ = {};
  struct sigaction saved_[kSignals] = {};
};

/// Runs `fn` on this thread with its signals turned into Standard_Failure (see above).
template <typename Fn>
auto guarded_occt_call(Fn&& fn) {
  OcctSignalScope scope;
  OCC_CATCH_SIGNALS
  return std::forward<Fn>(fn)();
}

}  // namespace curvemesh::cad_detail
