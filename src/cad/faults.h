// Internal to the cad module (the surface module uses it too): OpenCASCADE's faults (signals) as
// Standard_Failure exceptions, on every thread that calls OCCT.
//
// Damaged files make OCCT's readers and healers dereference null handles (seen: SIGSEGV in
// StepToTopoDS_TranslateFace::Init on STEP files with a few bytes changed), and a model that reads
// can still fault when it is evaluated. With OSD's signal handlers installed, OCC_CATCH_SIGNALS
// turns such a signal on *its own thread* into an OSD_SIGSEGV (a Standard_Failure) thrown from the
// guarded call, which the caller reports as an error. In OCCT 7.6 the handlers (sigaction) are
// process-wide, but the OCC_CATCH_SIGNALS frames are kept per thread (Standard_ErrorHandler holds
// the thread id): a fault on a TBB worker thread jumps to the innermost OCC_CATCH_SIGNALS of that
// worker, and on a thread with none, OSD's handler calls exit(1) ("*** Abort *** an exception was
// raised, but no catch was found"). Hence: the handlers are installed once for the process while
// any OcctFaultHandlers lives (every CadModel holds one), behind a filter that leaves a fault on an
// unguarded thread to the program's previous handler (by default: the process dies by the signal,
// as it would without OCCT's handlers); and every task that calls OCCT runs under
// catch_occt_signals on its own thread. The longjmp skips the destructors of the frames between
// the fault and that call, so a guarded call must not take a lock that outlives it (take the lock
// first, then catch_occt_signals inside it).
// The targets that include this are compiled with OCC_CONVERT_SIGNALS, as OCCT itself is on Linux.
#pragma once

#include <Standard_ErrorHandler.hxx>
#include <Standard_Failure.hxx>

#include <csignal>
#include <utility>
#include <vector>

namespace curvemesh::cad_detail {

/// While any instance is alive in the process: OSD's handlers for the fault signals (SIGSEGV,
/// SIGBUS, SIGFPE, SIGILL, SIGSYS; no floating-point traps) behind the filter above; the other
/// signals keep the program's handlers. The last instance to go gives the previous handlers back.
/// SIGSEGV and SIGBUS run on the faulting thread's alternate stack when it has one (AltSignalStack).
class OcctFaultHandlers {
 public:
  OcctFaultHandlers();
  ~OcctFaultHandlers();
  OcctFaultHandlers(const OcctFaultHandlers&) = delete;
  OcctFaultHandlers& operator=(const OcctFaultHandlers&) = delete;
};

/// An alternate signal stack for this thread while alive. A damaged STEP file can make OCCT
/// recurse without end (seen: an ORIENTED_EDGE that refers to itself, StepShape_OrientedEdge::
/// EdgeStart / EdgeEnd), and the overflow's SIGSEGV has no stack of its own to run the handler on.
class AltSignalStack {
 public:
  AltSignalStack() : stack_(kBytes) {
    stack_t stack = {};
    stack.ss_sp = stack_.data();
    stack.ss_size = stack_.size();
    ::sigaltstack(&stack, &saved_);
  }
  ~AltSignalStack() { ::sigaltstack(&saved_, nullptr); }
  AltSignalStack(const AltSignalStack&) = delete;
  AltSignalStack& operator=(const AltSignalStack&) = delete;

 private:
  static constexpr size_t kBytes = 1 << 18;
  std::vector<char> stack_;
  stack_t saved_ = {};
};

/// Runs `fn` with a fault on this thread turned into a Standard_Failure thrown from here (needs
/// live OcctFaultHandlers, e.g. a CadModel's).
template <typename Fn>
auto catch_occt_signals(Fn&& fn) {
  OCC_CATCH_SIGNALS
  return std::forward<Fn>(fn)();
}

/// catch_occt_signals with the handlers installed and an alternate stack, for the CAD read
/// (before any CadModel exists).
template <typename Fn>
auto guarded_occt_call(Fn&& fn) {
  OcctFaultHandlers handlers;
  AltSignalStack stack;
  return catch_occt_signals(std::forward<Fn>(fn));
}

}  // namespace curvemesh::cad_detail
