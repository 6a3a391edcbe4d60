// motionflow on a Cortex-M7 (QEMU mps2-an500): the workload of the MCU image.
//
// This is the one file to change when the image should run something else: run_workload() is
// all the image does between reset and exit (startup.c, mps2_an500.ld and CMakeLists.txt stay
// as they are). It returns the number of failed checks; main() prints PASS/FAIL over
// semihosting and returns 0 only if it is 0, which becomes QEMU's exit status and the result of
// the ctest test `mcu_demo`.
//
// Today it exercises what the core has: the MCU preset, status messages, and a fixed-size Eigen
// computation in the preset's scalar type (a Cholesky factorisation and solve - the kernel the
// GP models use). Later: bind a compiled-in model and push samples through
// mf::Recognizer<mf::McuFloat>.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdio>
#include <cstring>

#include "motionflow/config.hpp"
#include "motionflow/status.hpp"

namespace {

using Cfg = mf::McuFloat;
using Scalar = Cfg::Scalar;

int g_failures = 0;

void check(bool cond, const char* what) {
  if (!cond) {
    ++g_failures;
    std::printf("  check failed: %s\n", what);
  }
}

// Prints a small non-negative value in units of 1e-9 (nano printf has no %f unless
// _printf_float is linked, and nothing else needs it).
void print_nano(const char* label, Scalar v) {
  const long nano = static_cast<long>(v * Scalar(1e9) + Scalar(0.5));
  std::printf("  %s = %ld e-9\n", label, nano);
}

void check_status_messages() {
  const mf::Status codes[] = {mf::Status::kOk, mf::Status::kModelBadCrc, mf::Status::kNotReady};
  for (mf::Status s : codes) {
    const char* m = mf::status_message(s);
    check(m != nullptr && std::strcmp(m, "unknown status code") != 0, "status_message knows the code");
    std::printf("  %s: %s\n", mf::status_name(s), m);
  }
  check(mf::ok(mf::Status::kOk) && !mf::ok(mf::Status::kNotReady), "ok()");
}

// A GP-style kernel matrix on kClusterPoints / 4 scalar inputs, Cholesky-factorised and solved.
void check_fixed_size_cholesky() {
  constexpr int N = Cfg::kClusterPoints / 4;  // 8 for McuCapacity
  using Mat = Eigen::Matrix<Scalar, N, N>;
  using Vec = Eigen::Matrix<Scalar, N, 1>;
  Mat K;
  Vec y;
  for (int i = 0; i < N; ++i) {
    const Scalar xi = static_cast<Scalar>(i) * Scalar(0.25);
    for (int j = 0; j < N; ++j) {
      const Scalar d = xi - static_cast<Scalar>(j) * Scalar(0.25);
      K(i, j) = Scalar(1) / (Scalar(1) + d * d);  // inverse-quadratic kernel: positive definite
    }
    K(i, i) += Scalar(0.1);                      // noise variance
    y(i) = Scalar(1) + xi;
  }
  const Eigen::LLT<Mat> llt(K);
  check(llt.info() == Eigen::Success, "LLT succeeds");
  const Vec alpha = llt.solve(y);
  const Scalar rel = (K * alpha - y).norm() / y.norm();
  print_nano("cholesky solve relative residual", rel);
  check(rel < Scalar(1e-4), "Cholesky solve residual < 1e-4");
}

int run_workload() {
  std::printf("motionflow MCU demo: preset window=%d clusters=%d cluster_points=%d, scalar=%s\n", Cfg::kWindow,
              Cfg::kClusters, Cfg::kClusterPoints, sizeof(Scalar) == 4 ? "float" : "double");
  check_status_messages();
  check_fixed_size_cholesky();
  return g_failures;
}

}  // namespace

int main() {
  const int failures = run_workload();
  if (failures == 0) {
    std::printf("mf_mcu_demo: PASS\n");
    return 0;
  }
  std::printf("mf_mcu_demo: FAIL (%d checks failed)\n", failures);
  return 1;
}
