// Uses the installed headers and library: a status message (library code) and a GP prediction
// plus a recognizer bound to nothing (header templates).
#include <motionflow/gp.hpp>
#include <motionflow/recognizer.hpp>
#include <motionflow/status.hpp>

#include <cstdio>
#include <cstring>

int main() {
  const double X[3] = {0, 0, 0}, alpha[3] = {1, 0, 0}, L[1] = {1.0};
  mf::GpView<double, 3> g;
  g.n = 1;
  g.inv_two_l2 = 0.5;
  g.X = X;
  g.alpha = alpha;
  g.L = L;
  const double x[3] = {0, 0, 0};
  double mean[3], var, scratch[1];
  mf::gp_predict(g, x, mean, &var, scratch);
  static mf::Recognizer<mf::McuFloat> rec;
  const float p[3] = {0, 0, 0};
  const bool ok = mean[0] == 1.0 && var == 0.0 && rec.push(0.0, p) == mf::Status::kNotReady &&
                  std::strcmp(mf::status_name(mf::Status::kModelBadCrc), "kModelBadCrc") == 0;
  std::printf("consumer: %s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
