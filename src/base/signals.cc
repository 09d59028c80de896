// SPDX-License-Identifier: Apache-2.0
// Termination signals and the writes they wait for (io.h: InstallTerminationHandlers,
// WriteFilesAtomically).
#include <atomic>
#include <csignal>
#include <cstring>

#include <pthread.h>
#include <unistd.h>

#include "p4pcal/base/io.h"
#include "base/write_phase.h"

namespace p4pcal {

namespace {

// The state a signal handler shares with the writer: process-wide by nature (a handler has no
// other way to reach it), lock-free atomics and a fixed buffer, all async-signal-safe.
std::atomic<int> g_writes_in_progress{0};
std::atomic<int> g_held_signal{0};
char g_program[64] = "p4pcal";

const char* SignalName(int sig) {
  switch (sig) {
    case SIGHUP: return "SIGHUP";
    case SIGINT: return "SIGINT";
    case SIGQUIT: return "SIGQUIT";
    case SIGTERM: return "SIGTERM";
    case SIGALRM: return "SIGALRM";
    case SIGUSR1: return "SIGUSR1";
    case SIGUSR2: return "SIGUSR2";
    case SIGXCPU: return "SIGXCPU";
    case SIGXFSZ: return "SIGXFSZ";
    case SIGVTALRM: return "SIGVTALRM";
    case SIGPROF: return "SIGPROF";
    default: return "a signal";
  }
}

// SIGPIPE is left to its default: `p4pcal budget | head` ends quietly, as other tools do (a write
// of output files blocks it in its thread and takes EPIPE as an error instead).
constexpr int kTerminationSignals[] = {SIGHUP,  SIGINT,  SIGQUIT, SIGTERM, SIGALRM,  SIGUSR1,
                                       SIGUSR2, SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF};

void WriteStderr(const char* text) {
  size_t n = 0;
  while (text[n] != '\0') ++n;
  while (n > 0) {
    const ssize_t w = ::write(STDERR_FILENO, text, n);
    if (w <= 0) return;
    text += w;
    n -= static_cast<size_t>(w);
  }
}

// One line, then the signal's default action (async-signal-safe: write, signal, raise). Raised
// inside the handler, the signal is blocked until the handler returns, and ends the process then.
void StopBySignal(int sig, bool after_write) {
  WriteStderr(g_program);
  WriteStderr(": stopped by ");
  WriteStderr(SignalName(sig));
  WriteStderr(after_write ? " after its write: every output is whole or as it was\n" : ": no output was changed\n");
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void TerminationHandler(int sig) {
  // Held first, then the count read (both sequentially consistent): either the writer sees the
  // held signal before it creates a temporary, or this handler sees the write and leaves the end
  // to the writer.
  // A second signal while one is held ends the process at once: a write that cannot finish (a
  // pipe nobody drains) must not make the process unstoppable.
  int none = 0;
  const bool first = g_held_signal.compare_exchange_strong(none, sig);
  if (g_writes_in_progress.load() == 0) {
    StopBySignal(sig, false);
  } else if (!first) {
    WriteStderr(g_program);
    WriteStderr(": a second signal during the write: stopping now (a temporary <output>.tmp.* may remain)\n");
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}

}  // namespace

namespace internal {

WritePhase::WritePhase() {
  ++g_writes_in_progress;
  if (const int sig = g_held_signal.load(); sig != 0) {  // the process is already ending
    --g_writes_in_progress;
    StopBySignal(sig, false);
  }
  sigemptyset(&own_);
  sigaddset(&own_, SIGXFSZ);
  sigaddset(&own_, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &own_, &previous_);
}

WritePhase::~WritePhase() {
  const timespec zero{0, 0};
  sigset_t pending;
  sigpending(&pending);
  for (int sig : {SIGXFSZ, SIGPIPE}) {
    if (sigismember(&pending, sig) && !sigismember(&previous_, sig)) {
      sigset_t one;
      sigemptyset(&one);
      sigaddset(&one, sig);
      sigtimedwait(&one, nullptr, &zero);
    }
  }
  pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  if (--g_writes_in_progress == 0) {
    if (const int sig = g_held_signal.load(); sig != 0) StopBySignal(sig, true);
  }
}

}  // namespace internal

void InstallTerminationHandlers(const char* program) {
  size_t n = 0;
  for (; program[n] != '\0' && n + 1 < sizeof(g_program); ++n) g_program[n] = program[n];
  g_program[n] = '\0';
  struct sigaction action {};
  action.sa_handler = TerminationHandler;
  sigemptyset(&action.sa_mask);
  for (int sig : kTerminationSignals) sigaddset(&action.sa_mask, sig);  // one handler at a time
  action.sa_flags = SA_RESTART;
  for (int sig : kTerminationSignals) {
    struct sigaction old {};
    sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // ignored by whoever started us (nohup): stays so
    sigaction(sig, &action, nullptr);
  }
}

}  // namespace p4pcal
