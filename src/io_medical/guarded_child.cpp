// The guarded child process (see guarded_child.h). One fork per call: its cost is about a
// millisecond for the CLI, a few under AddressSanitizer (the fuzzers), where page tables of
// the shadow memory are copied.
#include "io_medical/guarded_child.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <algorithm>
#include <cstdio>
#include <new>
#include <utility>

#include "dasray/error.h"

// AddressSanitizer reserves terabytes of address space, so the child's RLIMIT_AS must stay off
// there; the fuzzers' -malloc_limit_mb (inherited by the child) bounds allocations instead.
#if defined(__SANITIZE_ADDRESS__)
#define DASRAY_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DASRAY_ASAN 1
#endif
#endif
#if defined(DASRAY_ASAN)
#include <sanitizer/common_interface_defs.h>
#endif

// gcov's counters are written by exit(), which the child's _exit skips: in the coverage build
// the child starts from zero and writes its own before leaving (libgcov's; a weak reference
// would not pull them out of the static libgcov.a).
#if defined(DASRAY_COVERAGE)
extern "C" void __gcov_reset();
extern "C" void __gcov_dump();
#endif

namespace dasray::medical {

namespace {

[[noreturn]] void child_exit(int code) {
#if defined(DASRAY_COVERAGE)
  __gcov_dump();
#endif
  ::_exit(code);
}

// Memory the child may use beyond what it inherits and the pixels it is asked to decode:
// GDCM's own structures and one file's encoded bytes (files larger than this get their size
// added, see working_on).
constexpr std::size_t kAllowance = std::size_t(256) << 20;
// Seconds per file before the child is taken for hung.
constexpr unsigned kSecondsPerStep = 60;
// A sanitizer report in the child (our code misbehaving there): the parent re-raises it.
constexpr int kSanitizerExit = 86;
// The parent stops reading a reply larger than this (a runaway child).
constexpr std::size_t kMaxReply = std::size_t(64) << 20;

enum Record : char { kWorkingOn = 'W', kReply = 'R', kError = 'X' };

std::size_t mapped_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0;
  return statm >> pages ? pages * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)) : 0;
}

void set_memory_allowance([[maybe_unused]] std::size_t extra) {
#if !defined(DASRAY_ASAN)
  const std::size_t mapped = mapped_bytes();
  if (mapped == 0) return;
  rlimit rl{};
  if (::getrlimit(RLIMIT_AS, &rl) != 0) return;
  std::size_t limit = 0;
  if (__builtin_add_overflow(mapped, extra, &limit) || __builtin_add_overflow(limit, kAllowance, &limit)) return;
  rl.rlim_cur = rl.rlim_max == RLIM_INFINITY ? limit : std::min<rlim_t>(limit, rl.rlim_max);
  ::setrlimit(RLIMIT_AS, &rl);
#endif
}

void write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(4);  // the parent went away
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

class PipeSink final : public ChildSink {
 public:
  PipeSink(int pipe_fd, int pixel_fd) : pipe_fd_(pipe_fd), pixel_fd_(pixel_fd) {}

  std::size_t pixel_room(std::size_t bytes, char** out) override {
    unmap();
    const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    const std::size_t offset = (used_ + page - 1) / page * page;
    std::size_t end = 0;
    if (__builtin_add_overflow(offset, bytes, &end) || end > static_cast<std::size_t>(INT64_MAX)) throw std::bad_alloc();
    // The mapping, plus as much again for a codec's scratch copy.
    set_memory_allowance(2 * bytes);
    if (::ftruncate(pixel_fd_, static_cast<off_t>(end)) != 0) throw std::bad_alloc();
    if (bytes > 0) {
      void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_POPULATE, pixel_fd_, static_cast<off_t>(offset));
      if (p == MAP_FAILED) throw std::bad_alloc();
      map_ = static_cast<char*>(p);
      map_bytes_ = bytes;
    }
    used_ = end;
    *out = map_;
    return offset;
  }

  void working_on(const std::string& what) override {
    ::alarm(kSecondsPerStep);
    send(kWorkingOn, what);
  }

  void reply(const std::string& bytes) override { send(kReply, bytes); }

  void send(Record type, const std::string& bytes) {
    const std::uint64_t size = bytes.size();
    char head[1 + sizeof size];
    head[0] = type;
    std::memcpy(head + 1, &size, sizeof size);
    write_all(pipe_fd_, head, sizeof head);
    write_all(pipe_fd_, bytes.data(), bytes.size());
  }

  void unmap() {
    if (map_) ::munmap(map_, map_bytes_);
    map_ = nullptr;
  }

 private:
  int pipe_fd_, pixel_fd_;
  std::size_t used_ = 0;
  char* map_ = nullptr;
  std::size_t map_bytes_ = 0;
};

#if defined(DASRAY_ASAN)
void on_sanitizer_death() { ::_exit(kSanitizerExit); }
#endif

[[noreturn]] void child_main(const std::function<void(ChildSink&)>& work, int pipe_fd, int pixel_fd) {
#if defined(DASRAY_COVERAGE)
  __gcov_reset();  // the parent counts what ran before the fork
#endif
  // A failed assert or a crash inside the library must end this process quickly and quietly:
  // default actions, no core file, and no crash handler (libFuzzer's would symbolise a stack
  // and save an artifact for what the parent reports as a refused file).
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP, SIGALRM}) ::signal(sig, SIG_DFL);
  const rlimit no_core{0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
#if defined(DASRAY_ASAN)
  // A sanitizer report here is a bug in our code (the library is not instrumented): keep its
  // stderr and tell the parent, which aborts so the fuzzer records it.
  __sanitizer_set_death_callback(on_sanitizer_death);
#else
  // The library's assert text would be a second, confusing line: the parent reports instead.
  const int null_fd = ::open("/dev/null", O_WRONLY);
  if (null_fd >= 0) ::dup2(null_fd, STDERR_FILENO);
#endif
  set_memory_allowance(0);
  ::alarm(kSecondsPerStep);
  PipeSink sink(pipe_fd, pixel_fd);
  std::string error;
  try {
    work(sink);
    sink.unmap();
    child_exit(0);
  } catch (const Error& e) {
    error = std::string(1, static_cast<char>(e.kind())) + e.what();
  } catch (const std::bad_alloc&) {
    error = std::string(1, static_cast<char>(ErrorKind::memory));
  } catch (const std::exception& e) {
    error = std::string(1, static_cast<char>(ErrorKind::format)) + e.what();
  } catch (...) {
    error = std::string(1, static_cast<char>(ErrorKind::format));
  }
  sink.send(kError, error);
  child_exit(0);
}

std::string describe_death(int status) {
  if (!WIFSIGNALED(status)) return "failed (exit " + std::to_string(WEXITSTATUS(status)) + ")";
  const int sig = WTERMSIG(status);
  if (sig == SIGALRM) return "did not finish within " + std::to_string(kSecondsPerStep) + " s";
  if (sig == SIGABRT) return "aborted (a failed assert, signal 6)";
  if (sig == SIGKILL) return "was killed (signal 9)";
  return "crashed (signal " + std::to_string(sig) + ")";
}

class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() { reset(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

}  // namespace

ChildOutput::~ChildOutput() {
  if (pixels_) ::munmap(const_cast<char*>(pixels_), pixel_bytes_);
}

ChildOutput& ChildOutput::operator=(ChildOutput&& other) noexcept {
  if (this != &other) {
    if (pixels_) ::munmap(const_cast<char*>(pixels_), pixel_bytes_);
    reply_ = std::move(other.reply_);
    pixels_ = std::exchange(other.pixels_, nullptr);
    pixel_bytes_ = std::exchange(other.pixel_bytes_, 0);
  }
  return *this;
}

ChildOutput run_guarded(const std::function<void(ChildSink&)>& work, const std::string& where,
                        const std::string& library) {
  const auto cannot_start = [&](const char* what) {
    return Error(ErrorKind::io, where + ": cannot start the " + library + " reader process (" + what + ": " +
                                    std::strerror(errno) + ")");
  };
  const Fd pixels(::memfd_create("dasray-pixels", MFD_CLOEXEC));
  if (pixels.get() < 0) throw cannot_start("memfd_create");
  int ends[2];
  if (::pipe2(ends, O_CLOEXEC) != 0) throw cannot_start("pipe");
  Fd read_end(ends[0]), write_end(ends[1]);
  const pid_t pid = ::fork();
  if (pid < 0) throw cannot_start("fork");
  if (pid == 0) {
    read_end.reset();
    child_main(work, write_end.get(), pixels.get());
  }
  write_end.reset();

  // Read everything (the child blocks on a full pipe otherwise), then reap it.
  std::string stream;
  char buffer[65536];
  bool runaway = false;
  for (;;) {
    const ssize_t n = ::read(read_end.get(), buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    stream.append(buffer, static_cast<std::size_t>(n));
    if (stream.size() > kMaxReply) {
      runaway = true;
      ::kill(pid, SIGKILL);
      break;
    }
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw cannot_start("waitpid");
  }
#if defined(DASRAY_ASAN)
  if (WIFEXITED(status) && WEXITSTATUS(status) == kSanitizerExit) {
    std::fprintf(stderr, "%s: sanitizer report in the %s reader process (above)\n", where.c_str(), library.c_str());
    std::abort();
  }
#endif

  // Records: type, 8-byte size, bytes.
  std::string working_on = where, reply, error;
  bool replied = false, failed = false;
  for (std::size_t at = 0; at + 9 <= stream.size();) {
    std::uint64_t size = 0;
    std::memcpy(&size, stream.data() + at + 1, sizeof size);
    if (size > stream.size() - at - 9) break;
    std::string bytes = stream.substr(at + 9, size);
    switch (stream[at]) {
      case kWorkingOn: working_on = std::move(bytes); break;
      case kReply: reply = std::move(bytes), replied = true; break;
      case kError: error = std::move(bytes), failed = true; break;
      default: break;
    }
    at += 9 + size;
  }
  if (runaway) throw Error(ErrorKind::format, working_on + ": " + library + " reader process sent too much; stopped it");
  if (failed && !error.empty()) {
    const auto kind = static_cast<ErrorKind>(error[0]);
    std::string message = error.substr(1);
    if (kind == ErrorKind::memory && message.empty())
      message = working_on + ": " + library +
                " ran out of its memory allowance: a length or size field in the file is larger than the data";
    if (message.empty()) message = working_on + ": " + library + " failed reading it";
    throw Error(kind, message);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !replied)
    throw Error(ErrorKind::format, working_on + ": " + library + " " + describe_death(status) + " on a malformed file");

  struct stat st {};
  if (::fstat(pixels.get(), &st) != 0) throw cannot_start("fstat");
  const std::size_t pixel_bytes = static_cast<std::size_t>(st.st_size);
  if (pixel_bytes == 0) return ChildOutput(std::move(reply), nullptr, 0);
  void* p = ::mmap(nullptr, pixel_bytes, PROT_READ, MAP_SHARED | MAP_POPULATE, pixels.get(), 0);
  if (p == MAP_FAILED) throw Error(ErrorKind::memory, where + ": cannot map the decoded pixels: " + std::strerror(errno));
  return ChildOutput(std::move(reply), static_cast<const char*>(p), pixel_bytes);
}

}  // namespace dasray::medical
