// SPDX-License-Identifier: Apache-2.0
// Errors as values: every library call that can fail on user input returns a Status or a
// StatusOr<T> whose message is one line naming the offending item (file, key, point).
// The library never prints, throws, or aborts on user input.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <new>
#include <optional>
#include <string>
#include <utility>

namespace p4pcal {

// A broken programming contract (not bad input): says what on stderr and aborts, in every build.
[[noreturn]] inline void ContractViolation(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "p4pcal: contract violation: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::abort();
}

// What kind of failure a Status is, for callers that map it onto their own errors (Python's
// ValueError, FileNotFoundError, OSError, KeyboardInterrupt; the CLI's exit codes); the message
// says the rest.
enum class StatusKind {
  kOk,
  kInvalidInput,  // a value, key, point or option the call cannot use
  kFileNotFound,  // a path that names nothing
  kFileError,     // a file that exists but cannot be read or written
  kInterrupted,   // the caller asked the call to stop (options' `cancel`)
  kUndetermined,  // valid input that cannot determine what was asked (a degenerate set of views)
};

class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Failure(StatusKind::kInvalidInput, std::move(message)); }
  static Status FileNotFound(std::string message) { return Failure(StatusKind::kFileNotFound, std::move(message)); }
  static Status FileError(std::string message) { return Failure(StatusKind::kFileError, std::move(message)); }
  static Status Interrupted(std::string message) { return Failure(StatusKind::kInterrupted, std::move(message)); }
  static Status Undetermined(std::string message) { return Failure(StatusKind::kUndetermined, std::move(message)); }
  static Status Failure(StatusKind kind, std::string message) {
    Status status;
    status.kind_ = kind == StatusKind::kOk ? StatusKind::kInvalidInput : kind;
    status.message_ = std::move(message);
    return status;
  }
  bool ok() const { return kind_ == StatusKind::kOk; }
  StatusKind kind() const { return kind_; }
  const std::string& message() const { return message_; }
  // Returns a copy whose message is prefixed by `context: ` (e.g. a file name), of the same kind.
  Status WithContext(const std::string& context) const {
    return ok() ? *this : Failure(kind_, context + ": " + message_);
  }

 private:
  StatusKind kind_ = StatusKind::kOk;
  std::string message_;
};

// A value or the reason there is none.
template <typename T>
class StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT
    if (status_.ok()) ContractViolation("StatusOr made from an OK status without a value");
  }
  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  // The value; on an error a contract violation (abort naming the error), in every build.
  const T& value() const& { return Checked(), *value_; }
  T& value() & { return Checked(), *value_; }
  // By value from a temporary, so that `for (auto& x : F().value())` does not dangle.
  T value() && { return Checked(), std::move(*value_); }
  const T& operator*() const& { return Checked(), *value_; }
  T& operator*() & { return Checked(), *value_; }
  const T* operator->() const { return Checked(), &*value_; }
  T* operator->() { return Checked(), &*value_; }

 private:
  void Checked() const {
    if (!value_.has_value()) ContractViolation("StatusOr::value() on an error", status_.message());
  }

  Status status_;
  std::optional<T> value_;
};

// Runs `body` (which returns a Status or a StatusOr) and returns what it throws as an error: an
// allocation that cannot be met ("<what>: out of memory") or a third-party library's exception
// ("<what>: internal error: ..."). The heavy public entries (Calibrate, Simulate, the budgets,
// CompareTargets, EstimatePose) run through it, so that no exception leaves the library.
template <typename F>
auto NoThrow(const char* what, F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return Status::Error(std::string(what) + ": out of memory");
  } catch (const std::exception& e) {
    return Status::Error(std::string(what) + ": internal error: " + e.what());
  }
}

}  // namespace p4pcal
