// The process-wide side of faults.h: OSD's fault handlers, counted, behind a per-thread filter.
// Signal dispositions belong to the process, so this state is too (one table, under a mutex).
#include "cad/faults.h"

#include <OSD.hxx>

#include <mutex>

namespace curvemesh::cad_detail {
namespace {

constexpr int kFaultSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGSYS};
constexpr int kSignals = 32;

struct Handlers {
  std::mutex mutex;
  int users = 0;
  struct sigaction previous[kSignals] = {};  // the program's, given back by the last user
  struct sigaction osd[kSignals] = {};       // OSD::SetSignal's, called by the filter
};

Handlers& handlers() {
  static Handlers h;
  return h;
}

// A fault on a thread inside OCC_CATCH_SIGNALS goes to OSD (which jumps there); any other is left
// to the previous handler: reinstalled, it runs when the faulting instruction faults again.
void filter(int signal, siginfo_t* info, void* context) {
  Handlers& h = handlers();
  if (Standard_ErrorHandler::IsInTryBlock()) {
    h.osd[signal].sa_sigaction(signal, info, context);
    return;
  }
  ::sigaction(signal, &h.previous[signal], nullptr);
}

}  // namespace

OcctFaultHandlers::OcctFaultHandlers() {
  Handlers& h = handlers();
  std::lock_guard<std::mutex> lock(h.mutex);
  if (h.users++ > 0) return;
  for (int s = 1; s < kSignals; ++s) ::sigaction(s, nullptr, &h.previous[s]);
  OSD::SetSignal(OSD_SignalMode_Set, Standard_False);
  for (int s = 1; s < kSignals; ++s) {  // OSD also takes SIGINT, SIGHUP, ...: give those back
    ::sigaction(s, nullptr, &h.osd[s]);
    if (s != SIGKILL && s != SIGSTOP) ::sigaction(s, &h.previous[s], nullptr);
  }
  for (int s : kFaultSignals) {
    if (!(h.osd[s].sa_flags & SA_SIGINFO)) continue;  // not OSD's (never seen): keep the program's
    struct sigaction action = h.osd[s];
    action.sa_sigaction = filter;
    action.sa_flags |= SA_ONSTACK;
    ::sigaction(s, &action, nullptr);
  }
}

OcctFaultHandlers::~OcctFaultHandlers() {
  Handlers& h = handlers();
  std::lock_guard<std::mutex> lock(h.mutex);
  if (--h.users > 0) return;
  for (int s : kFaultSignals) ::sigaction(s, &h.previous[s], nullptr);
}

}  // namespace curvemesh::cad_detail
