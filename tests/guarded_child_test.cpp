// The guarded child process (src/io_medical/guarded_child.h) on purpose-built work: its reply
// and shared pixels arrive, a dasray::Error keeps its kind and message, and every way of dying
// (abort, a crash, an exit without a reply, an allocation past the allowance, a runaway reply)
// becomes one line naming what it was working on, with the parent alive.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "io_medical/guarded_child.h"
#include "io_test_support.h"

namespace dasray::medical {
namespace {

using Work = std::function<void(ChildSink&)>;

Error failure_of(const Work& work) {
  return test::error_from([&] { run_guarded(work, "/scan", "TestLib"); });
}

TEST(GuardedChild, ReplyAndPixelsArrive) {
  const ChildOutput out = run_guarded(
      [](ChildSink& sink) {
        char* p = nullptr;
        const std::size_t first = sink.pixel_room(3, &p);
        std::memcpy(p, "abc", 3);
        const std::size_t second = sink.pixel_room(5000, &p);
        std::memset(p, 'z', 5000);
        sink.reply(std::to_string(first) + "," + std::to_string(second));
      },
      "/scan", "TestLib");
  const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  // Each piece starts on a page, so each can be mapped on its own.
  EXPECT_EQ(out.reply(), "0," + std::to_string(page));
  ASSERT_EQ(out.pixel_bytes(), page + 5000);
  EXPECT_EQ(std::string(out.pixels(), 3), "abc");
  EXPECT_EQ(std::string(out.pixels() + page, 5000), std::string(5000, 'z'));

  const ChildOutput empty = run_guarded([](ChildSink& sink) { sink.reply(std::string("\0x", 2)); }, "/scan", "TestLib");
  EXPECT_EQ(empty.reply(), std::string("\0x", 2));
  EXPECT_EQ(empty.pixels(), nullptr);
  EXPECT_EQ(empty.pixel_bytes(), 0u);
}

TEST(GuardedChild, ErrorsThrownInTheChildKeepKindAndMessage) {
  Error e = failure_of([](ChildSink&) { throw Error(ErrorKind::unsupported, "/scan/x.dcm: JPEG 2000 is not read"); });
  EXPECT_EQ(e.kind(), ErrorKind::unsupported);
  EXPECT_STREQ(e.what(), "/scan/x.dcm: JPEG 2000 is not read");
  e = failure_of([](ChildSink&) { throw std::runtime_error("library said no"); });
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_STREQ(e.what(), "library said no");
  e = failure_of([](ChildSink& sink) {
    sink.working_on("/scan/big.dcm");
    throw std::bad_alloc();
  });
  EXPECT_EQ(e.kind(), ErrorKind::memory);
  EXPECT_STREQ(e.what(),
               "/scan/big.dcm: TestLib ran out of its memory allowance: a length or size field in the file is larger "
               "than the data");
  e = failure_of([](ChildSink&) { throw 42; });
  EXPECT_EQ(e.kind(), ErrorKind::format);
  EXPECT_STREQ(e.what(), "/scan: TestLib failed reading it");
}

TEST(GuardedChild, DeathsBecomeOneLineNamingTheFile) {
  const auto death = [](const Work& work) { return std::string(failure_of(work).what()); };
  EXPECT_EQ(death([](ChildSink& sink) {
              sink.working_on("/scan/a.dcm");
              std::abort();
            }),
            "/scan/a.dcm: TestLib aborted (a failed assert, signal 6) on a malformed file");
  EXPECT_EQ(death([](ChildSink& sink) {
              sink.working_on("/scan/b.dcm");
              std::raise(SIGSEGV);
            }),
            "/scan/b.dcm: TestLib crashed (signal 11) on a malformed file");
  EXPECT_EQ(death([](ChildSink&) { ::_exit(3); }), "/scan: TestLib failed (exit 3) on a malformed file");
  EXPECT_EQ(death([](ChildSink&) {}), "/scan: TestLib failed (exit 0) on a malformed file");  // no reply
  EXPECT_EQ(death([](ChildSink& sink) { sink.reply(std::string(65u << 20, 'r')); }),
            "/scan: TestLib reader process sent too much; stopped it");
}

TEST(GuardedChild, AnAllocationPastTheAllowanceFailsInTheChildOnly) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer: the child runs without its address-space allowance";
#else
  const Error e = failure_of([](ChildSink& sink) {
    sink.working_on("/scan/huge.dcm");
    volatile char* p = new char[std::size_t(2) << 30];  // 2 GiB: past the 256 MiB allowance
    p[0] = 1;
    sink.reply("allocated");
  });
  EXPECT_EQ(e.kind(), ErrorKind::memory);
  EXPECT_NE(std::string(e.what()).find("/scan/huge.dcm: TestLib ran out of its memory allowance"), std::string::npos)
      << e.what();
  // Pixel room is granted beyond the allowance: asking for it raises the limit.
  const ChildOutput out = run_guarded(
      [](ChildSink& sink) {
        char* p = nullptr;
        sink.pixel_room(std::size_t(300) << 20, &p);
        p[(std::size_t(300) << 20) - 1] = 'e';
        sink.reply("ok");
      },
      "/scan", "TestLib");
  EXPECT_EQ(out.reply(), "ok");
  EXPECT_EQ(out.pixels()[out.pixel_bytes() - 1], 'e');
#endif
}

}  // namespace
}  // namespace dasray::medical
