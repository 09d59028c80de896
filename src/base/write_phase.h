// SPDX-License-Identifier: Apache-2.0
// The signal side of writing output files (io.h): shared by io.cc, which writes, and
// signals.cc, which handles termination signals.
#pragma once

#include <csignal>

namespace p4pcal::internal {

// A write of output files: termination signals are held until it ends (see
// InstallTerminationHandlers), and SIGXFSZ and SIGPIPE from its own writes are blocked in this
// thread, so that write() fails with EFBIG or EPIPE instead, and are then consumed.
class WritePhase {
 public:
  WritePhase();
  ~WritePhase();
  WritePhase(const WritePhase&) = delete;
  WritePhase& operator=(const WritePhase&) = delete;

 private:
  sigset_t own_, previous_;
};

}  // namespace p4pcal::internal
