#pragma once
// Runs library code we cannot make safe (GDCM: Debian builds it with assert() on, and it sizes
// buffers from length fields in the file) in a forked child with a memory allowance, no core
// dumps and a time limit. The child sends a byte message back through a pipe and may fill
// a shared pixel buffer (a memfd both processes map), so decoded pixels are not copied.
// If the child dies, the parent throws one dasray::Error line instead of dying with it.
#include <cstddef>
#include <functional>
#include <string>

namespace dasray::medical {

// The child's side: what it sends and where it puts pixels.
class ChildSink {
 public:
  virtual ~ChildSink() = default;
  // Room for `bytes` more pixel bytes: their offset in the shared buffer and a pointer to write
  // them to (valid until the next call). Raises the child's memory allowance by about `bytes`.
  virtual std::size_t pixel_room(std::size_t bytes, char** out) = 0;
  // Names what the child works on now, for the parent's message if the child dies.
  virtual void working_on(const std::string& what) = 0;
  // The reply the parent's run_guarded returns (call once, at the end).
  virtual void reply(const std::string& bytes) = 0;
};

// What the child handed back: its reply and the shared pixel buffer (read-only, mapped).
class ChildOutput {
 public:
  ChildOutput() = default;
  ChildOutput(std::string reply, const char* pixels, std::size_t pixel_bytes)
      : reply_(std::move(reply)), pixels_(pixels), pixel_bytes_(pixel_bytes) {}
  ~ChildOutput();
  ChildOutput(ChildOutput&& other) noexcept { *this = std::move(other); }
  ChildOutput& operator=(ChildOutput&& other) noexcept;
  ChildOutput(const ChildOutput&) = delete;
  ChildOutput& operator=(const ChildOutput&) = delete;

  const std::string& reply() const { return reply_; }
  const char* pixels() const { return pixels_; }
  std::size_t pixel_bytes() const { return pixel_bytes_; }

 private:
  std::string reply_;
  const char* pixels_ = nullptr;
  std::size_t pixel_bytes_ = 0;
};

// Runs `work` in a child process. A dasray::Error the child throws is rethrown here with its
// kind and message; a child that dies (assert, signal, memory allowance, time limit) becomes
// Error(format, "<what it was working on>: <library> <how it died> ..."). `library` names the
// guarded code in messages ("GDCM"). Throws io if the child cannot be started.
ChildOutput run_guarded(const std::function<void(ChildSink&)>& work, const std::string& where,
                        const std::string& library);

}  // namespace dasray::medical
