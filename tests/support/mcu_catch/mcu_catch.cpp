// mcu_catch runner: main() of the Cortex-M7 test image (see catch2/catch.hpp for what it
// supports). Runs every registered test case in registration order (the order of the sources
// on the link line, then of the file), each as often as its SECTIONs need, and prints
//   a line per test case (ok / FAILED, its assertions), every failed assertion with its
//   expansion, INFO messages and section path, and a summary of test cases and assertions;
// returns 0 only if every assertion passed (the image's exit status becomes QEMU's).
// No allocation of its own, no exceptions: state is static, a fatal failure returns to the
// runner by longjmp.
#include <catch2/catch.hpp>

#include <csetjmp>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <exception>

extern "C" void* sbrk(std::ptrdiff_t);  // newlib (unistd.h declares it only for GNU or XSI)

// libstdc++'s own static objects (iostreams, error categories: pulled in by the test sources'
// std::ifstream) register their destructors with __cxa_atexit(..., &__dso_handle); crtbegin.o,
// which defines it, is not linked (-nostartfiles). One static image: a null handle.
extern "C" {
void* __dso_handle = nullptr;
}

namespace mcu_catch {

void Text::appendf(const char* fmt, ...) {
  if (len_ >= kTextSize - 1) return;
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf_ + len_, static_cast<std::size_t>(kTextSize - len_), fmt, ap);
  va_end(ap);
  if (n > 0) len_ = (len_ + n < kTextSize - 1) ? len_ + n : kTextSize - 1;
}

void Text::append_int(unsigned long long magnitude, bool negative) {
  char d[24];
  int n = 0;
  do {
    d[n++] = static_cast<char>('0' + magnitude % 10u);
    magnitude /= 10u;
  } while (magnitude != 0u);
  if (negative) d[n++] = '-';
  char out[24];
  for (int i = 0; i < n; ++i) out[i] = d[n - 1 - i];
  out[n] = '\0';
  append(out);
}

void Text::append_double(double v, int digits) {
  if (std::isnan(v)) {
    append("nan");
  } else if (std::isinf(v)) {
    append(v > 0 ? "inf" : "-inf");
  } else {
    appendf("%.*g", digits, v);
  }
}

namespace {

TestCase* g_first = nullptr;
TestCase* g_last = nullptr;

// ---- state of the current run of a test case ----
std::jmp_buf g_abort;
const TestCase* g_case = nullptr;
int g_depth = 0;                       // sections entered now
std::uint32_t g_path[kMaxDepth];       // their identities (hash of the path)
const char* g_path_names[kMaxDepth];   // and names
bool g_entered_at[kMaxDepth + 1];      // a section was entered at this depth in this run
bool g_unfinished[kMaxDepth + 1];      // something below depth d is left for another run
std::uint32_t g_done[kMaxSections];    // finished sections of this test case
int g_done_count = 0;
bool g_internal_error = false;
const ScopedInfo* g_info[kMaxInfo];
int g_info_count = 0;

// ---- totals ----
long g_asserts_passed = 0, g_asserts_failed = 0;
int g_case_failures = 0;  // failed assertions of the current test case

std::uint32_t hash_str(std::uint32_t h, const char* s) {
  for (; *s != '\0'; ++s) h = (h ^ static_cast<unsigned char>(*s)) * 16777619u;
  return h;
}

bool is_done(std::uint32_t id) {
  for (int i = 0; i < g_done_count; ++i)
    if (g_done[i] == id) return true;
  return false;
}

void mark_done(std::uint32_t id) {
  if (is_done(id)) return;
  if (g_done_count == kMaxSections) {
    g_internal_error = true;
    return;
  }
  g_done[g_done_count++] = id;
}

void print_case_name(const TestCase& tc) {
  std::printf("%s", tc.name);
  if (tc.type_list == nullptr) return;
  // TEMPLATE_TEST_CASE: "name - <the type>", the type cut from the stringified list.
  const char* p = tc.type_list;
  for (int i = 0; i < tc.type_index && *p != '\0'; ++p)
    if (*p == ',') ++i;
  while (*p == ' ') ++p;
  const char* e = p;
  while (*e != '\0' && *e != ',') ++e;
  std::printf(" - %.*s", static_cast<int>(e - p), p);
}

void report_failure_context(const char* file, int line) {
  std::printf("  %s:%d: in test case \"", file, line);
  print_case_name(*g_case);
  std::printf("\"");
  for (int d = 0; d < g_depth; ++d) std::printf(" / section \"%s\"", g_path_names[d]);
  std::printf("\n");
  for (int i = 0; i < g_info_count; ++i) std::printf("    info: %s\n", g_info[i]->text());
}

[[noreturn]] void abort_run() { std::longjmp(g_abort, 1); }

}  // namespace

void register_test(TestCase* tc) {
  tc->next = nullptr;
  if (g_last == nullptr)
    g_first = tc;
  else
    g_last->next = tc;
  g_last = tc;
}

void handle(const AssertionSite& site, const Expression& e, bool negate, bool fatal) {
  const bool ok = e.result() != negate;
  if (ok) {
    ++g_asserts_passed;
    return;
  }
  ++g_asserts_failed;
  ++g_case_failures;
  report_failure_context(site.file, site.line);
  std::printf("    FAILED: %s( %s )\n", site.macro, site.expr);
  Text t;
  e.expand(t);
  std::printf("    with expansion: %s%s\n", negate ? "!" : "", t.c_str());
  if (fatal) abort_run();
}

void handle_message(const char* macro, const char* file, int line, const Message& m, bool ok, bool fatal) {
  if (ok) {
    ++g_asserts_passed;
    return;
  }
  ++g_asserts_failed;
  ++g_case_failures;
  report_failure_context(file, line);
  std::printf("    %s: %s\n", macro, m.text.c_str());
  if (fatal) abort_run();
}

Section::Section(const char* name, const char* /*file*/, int line) : entered_(false) {
  const std::uint32_t parent = g_depth > 0 ? g_path[g_depth - 1] : 2166136261u;
  const std::uint32_t id = hash_str((parent ^ static_cast<std::uint32_t>(line)) * 16777619u, name);
  if (is_done(id)) return;
  if (g_entered_at[g_depth] || g_depth == kMaxDepth) {
    // A sibling was entered in this run (or too deep): this one waits for another run.
    g_unfinished[g_depth] = true;
    if (g_depth == kMaxDepth) g_internal_error = true;
    return;
  }
  g_entered_at[g_depth] = true;
  g_path[g_depth] = id;
  g_path_names[g_depth] = name;
  ++g_depth;
  g_entered_at[g_depth] = false;
  g_unfinished[g_depth] = false;
  entered_ = true;
}

Section::~Section() {
  if (!entered_) return;
  --g_depth;
  if (g_unfinished[g_depth + 1])
    g_unfinished[g_depth] = true;  // a child section is left: come back to this one
  else
    mark_done(g_path[g_depth]);
}

ScopedInfo::ScopedInfo(const Message& m) : text_(m.text) {
  if (g_info_count < kMaxInfo)
    g_info[g_info_count] = this;
  else
    g_internal_error = true;
  ++g_info_count;
}

ScopedInfo::~ScopedInfo() { --g_info_count; }

namespace {

// One test case, run until every section has been entered. Returns its failed assertions.
int run_case(const TestCase& tc) {
  g_case = &tc;
  g_done_count = 0;
  g_case_failures = 0;
  const long before = g_asserts_passed + g_asserts_failed;
  for (volatile int run = 0;; run = run + 1) {
    g_depth = 0;
    g_info_count = 0;
    g_entered_at[0] = false;
    g_unfinished[0] = false;
    if (setjmp(g_abort) == 0) {
      tc.fn();
    } else {
      // A fatal failure: the innermost section entered is finished (never re-run); if it was
      // inside a section, the test case runs again for the others.
      if (g_depth == 0) break;
      mark_done(g_path[g_depth - 1]);
      g_unfinished[0] = true;
    }
    if (!g_unfinished[0]) break;
    if (run > 10 * kMaxSections || g_internal_error) {
      std::printf("  mcu_catch: internal limit reached in this test case (sections, INFO depth)\n");
      ++g_asserts_failed;
      ++g_case_failures;
      break;
    }
  }
  if (g_internal_error) {
    g_internal_error = false;
    ++g_asserts_failed;
    ++g_case_failures;
  }
  std::printf("%s ", g_case_failures == 0 ? "ok    " : "FAILED");
  print_case_name(tc);
  std::printf(" (%ld assertions)\n", g_asserts_passed + g_asserts_failed - before);
  return g_case_failures;
}

}  // namespace

}  // namespace mcu_catch

namespace {

[[noreturn]] void stop(const char* why) {
  std::printf("mcu_catch: %s in test case \"", why);
  if (mcu_catch::g_case != nullptr) mcu_catch::print_case_name(*mcu_catch::g_case);
  std::printf("\"\nmcu_catch: FAIL\n");
  std::fflush(stdout);
  std::_Exit(2);
}

// An exception thrown by test code (the test support is built with exceptions; the runner
// catches none) ends the run here, naming the test case.
[[noreturn]] void on_terminate() { stop("std::terminate (an exception nobody catches)"); }

}  // namespace

// newlib's abort() (libstdc++-nano's failed allocations, assert) replaced by one that says so.
// The caller's address is printed for arm-none-eabi-addr2line.
extern "C" [[noreturn]] void abort(void) {
  char here;
  std::printf("mcu_catch: abort() called from %p; heap end %p, stack at %p\n", __builtin_return_address(0), sbrk(0),
              static_cast<void*>(&here));
  stop("abort() (a failed allocation or assertion)");
}

namespace {

// The image's command line (QEMU: -semihosting-config ...,arg=IMAGE,arg=--shard-count,arg=3,...)
// by the semihosting call SYS_GET_CMDLINE; empty if there is none.
int read_cmdline(char* buf, int size) {
  struct {
    char* buf;
    int len;
  } block = {buf, size};
  register int r0 __asm__("r0") = 0x15;  // SYS_GET_CMDLINE
  register void* r1 __asm__("r1") = &block;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  if (r0 != 0) return 0;
  return block.len;
}

// --shard-count N --shard-index I (as Catch2 v3): run only the test cases whose position in
// the registration order is I modulo N, so that N runs of the image in parallel cover every case.
bool parse_shards(int* count, int* index) {
  static char cmd[256];
  const int n = read_cmdline(cmd, static_cast<int>(sizeof cmd) - 1);
  cmd[n > 0 ? n : 0] = '\0';
  *count = 1;
  *index = 0;
  const char* tok[16];
  int ntok = 0;
  for (char* p = cmd; *p != '\0' && ntok < 16;) {
    while (*p == ' ') *p++ = '\0';
    if (*p == '\0') break;
    tok[ntok++] = p;
    while (*p != '\0' && *p != ' ') ++p;
  }
  for (int i = 0; i + 1 < ntok; ++i) {
    if (std::strcmp(tok[i], "--shard-count") == 0) *count = std::atoi(tok[i + 1]);
    if (std::strcmp(tok[i], "--shard-index") == 0) *index = std::atoi(tok[i + 1]);
  }
  if (*count < 1 || *index < 0 || *index >= *count) {
    std::printf("mcu_catch: bad shards in the command line \"%s\" (want --shard-count N --shard-index I, 0 <= I < N)\n",
                cmd);
    return false;
  }
  return true;
}

}  // namespace

// Optional hooks of an image (weak: absent unless linked): called before the first and after the
// last test case; a non-zero return of the second fails the run.
extern "C" void mcu_catch_image_begin(void) __attribute__((weak));
extern "C" int mcu_catch_image_end(void) __attribute__((weak));

int main() {
  using namespace mcu_catch;
  std::set_terminate(&on_terminate);
  int shards = 1, shard = 0;
  if (!parse_shards(&shards, &shard)) return 1;
  if (mcu_catch_image_begin != nullptr) mcu_catch_image_begin();
  int cases = 0, failed_cases = 0, position = 0;
  for (const TestCase* tc = g_first; tc != nullptr; tc = tc->next, ++position) {
    if (position % shards != shard) continue;
    ++cases;
    if (run_case(*tc) != 0) ++failed_cases;
  }
  std::printf("mcu_catch: shard %d of %d: %d test cases: %d passed, %d failed; %ld assertions: %ld passed, %ld failed\n",
              shard, shards, cases, cases - failed_cases, failed_cases, g_asserts_passed + g_asserts_failed,
              g_asserts_passed, g_asserts_failed);
  const int image = mcu_catch_image_end != nullptr ? mcu_catch_image_end() : 0;
  if (failed_cases == 0 && cases > 0 && image == 0) {
    std::printf("mcu_catch: PASS\n");
    return 0;
  }
  std::printf("mcu_catch: FAIL\n");
  return 1;
}
