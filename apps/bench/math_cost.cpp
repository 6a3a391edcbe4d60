// motionflow-bench-math: the cost of one call of the core's portable exp, log and sincos
// (core/include/motionflow/portable_math.hpp) beside the C library's, for docs/determinism.md.
//
//   motionflow-bench-math FUNCTION [CALLS]      FUNCTION: none exp log sincos expf
//                                                         libm-exp libm-log libm-sincos libm-expf
//
// Calls FUNCTION CALLS times (default 10^6) on arguments spread over a typical range (exp:
// [-20, 20], log: [1, 41], sincos: [-20, 20]) and prints the wall time per call. Instructions per
// call: run it under callgrind and subtract the loop ("none"):
//   valgrind --tool=callgrind --callgrind-out-file=/dev/null motionflow-bench-math exp
// ("Collected" / CALLS, minus the same figure for none). No allocation; exit 2 on a bad argument.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "motionflow/portable_math.hpp"

namespace {

double call(int which, double x) {
  double s = 0, c = 0;
  switch (which) {
    case 1: return mf::portable_exp(x);
    case 2: return mf::portable_log(x + 21.0);
    case 3: mf::portable_sincos(x, &s, &c); return s + c;
    case 4: return static_cast<double>(mf::portable_exp(static_cast<float>(x)));
    case 5: return std::exp(x);
    case 6: return std::log(x + 21.0);
    case 7: return std::sin(x) + std::cos(x);
    case 8: return static_cast<double>(std::exp(static_cast<float>(x)));
    default: return 0.0;
  }
}

}  // namespace

int main(int argc, char** argv) {
  const char* names[] = {"none", "exp", "log", "sincos", "expf", "libm-exp", "libm-log", "libm-sincos", "libm-expf"};
  const int count = static_cast<int>(sizeof names / sizeof names[0]);
  int which = -1;
  if (argc >= 2)
    for (int i = 0; i < count; ++i)
      if (std::strcmp(argv[1], names[i]) == 0) which = i;
  char* end = nullptr;
  const long calls = argc >= 3 ? std::strtol(argv[2], &end, 10) : 1000000;
  if (which < 0 || argc > 3 || (argc >= 3 && (*end != '\0' || calls < 1 || calls > 1000000000))) {
    std::fprintf(stderr,
                 "usage: motionflow-bench-math FUNCTION [CALLS]\n  FUNCTION: none exp log sincos expf libm-exp libm-log "
                 "libm-sincos libm-expf; CALLS: 1 .. 1e9 (default 1e6)\n");
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  double acc = 0;
  for (long i = 0; i < calls; ++i) acc += call(which, -20.0 + 40.0 * (static_cast<double>(i) / static_cast<double>(calls)));
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %ld calls, %.2f ns per call (loop included; sum %.17g)\n", names[which], calls,
              ns / static_cast<double>(calls), acc);
  return 0;
}
