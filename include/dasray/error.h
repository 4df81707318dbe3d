#pragma once
// The one exception type the library throws; the CLI maps it to exit codes.
#include <stdexcept>
#include <string>

namespace dasray {

enum class ErrorKind { io, format, argument, unsupported, memory };

// A std::runtime_error that also says which kind of failure it is, so callers can tell a
// missing file (io) from a malformed header (format) or a bad render parameter (argument).
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

}  // namespace dasray

// Debug-only invariant check for hot loops (release builds compile it away).
#ifndef NDEBUG
#include <cassert>
#define DASRAY_DCHECK(cond) assert(cond)
#else
#define DASRAY_DCHECK(cond) ((void)0)
#endif
