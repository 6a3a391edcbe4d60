// Uses the installed headers and library: a status message (library code) and a GP prediction
// plus a recognizer bound to nothing (header templates).
#include <motionflow/gp.hpp>
#include <motionflow/recognizer.hpp>
#include <motionflow/status.hpp>

#include <cstdio>
#include <cstring>

int main() {
  // One point at the origin with weights (1, 0, 0) and factor 1.
  double block[mf::gp_block_size(1, 3)];
  mf::gp_write_block<double, 3>(
      1, 1, [](int, int) { return 0.0; }, [](int, int c) { return c == 0 ? 1.0 : 0.0; }, [](int, int) { return 1.0; }, block);
  const mf::GpView<double, 3> g = mf::gp_bind_block<double, 3>(block, 1, 1, 0.5, 1.0);
  const double x[3] = {0, 0, 0};
  double mean[3], var, scratch[mf::gp_scratch_size(1)];
  mf::gp_predict(g, x, mean, &var, scratch);
  static mf::Recognizer<mf::McuFloat> rec;
  const float p[3] = {0, 0, 0};
  const bool ok = mean[0] == 1.0 && var == 0.0 && rec.push(0.0, p) == mf::Status::kNotReady &&
                  std::strcmp(mf::status_name(mf::Status::kModelBadCrc), "kModelBadCrc") == 0;
  std::printf("consumer: %s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
