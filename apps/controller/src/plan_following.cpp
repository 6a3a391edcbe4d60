#include "motionflow/controller/plan_following.hpp"

namespace mf::controller {

void interpolate_path(const double* q, int points, std::ptrdiff_t stride, int joints, double s, double* out) noexcept {
  if (points <= 0) return;
  if (!(s > 0)) s = 0;  // also NaN
  if (s > 1) s = 1;
  const double pos = s * static_cast<double>(points - 1);
  int lo = static_cast<int>(pos);
  if (lo > points - 2) lo = points > 1 ? points - 2 : 0;
  const double f = points > 1 ? pos - static_cast<double>(lo) : 0.0;
  const double* a = q + lo * stride;
  const double* b = points > 1 ? a + stride : a;
  for (int j = 0; j < joints; ++j) out[j] = (1.0 - f) * a[j] + f * b[j];
}

}  // namespace mf::controller
