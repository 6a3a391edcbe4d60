// ProMP: the normalised Gaussian basis over phase, the ridge fit of one trajectory's weights, a
// demo's joint human-robot weight vector (docs/mip.md).
#include "mip/mip.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "mip/mip_internal.hpp"

namespace mf::mip {

using namespace detail;

MatrixXd basis_matrix(const std::vector<double>& phase, int n_basis, double width) {
  if (n_basis < 1) bad("n_basis must be >= 1");
  if (!(width > 0.0)) bad("basis width must be > 0");
  const Eigen::Index B = n_basis;
  const double spacing = B > 1 ? 1.0 / static_cast<double>(B - 1) : 1.0;
  const double h = width * spacing;
  MatrixXd phi(static_cast<Eigen::Index>(phase.size()), B);
  for (std::size_t j = 0; j < phase.size(); ++j) {
    const double z = std::clamp(phase[j], 0.0, 1.0);
    Eigen::RowVectorXd l(B);
    for (Eigen::Index b = 0; b < B; ++b) {
      const double c = B > 1 ? static_cast<double>(b) * spacing : 0.5;
      const double u = (z - c) / h;
      l(b) = -0.5 * u * u;
    }
    l = (l.array() - l.maxCoeff()).exp().matrix();
    phi.row(static_cast<Eigen::Index>(j)) = l / l.sum();
  }
  return phi;
}

MatrixXd fit_promp(const std::vector<double>& phase, const std::vector<Eigen::Vector3d>& y, int n_basis,
                   double width, double ridge) {
  if (phase.size() != y.size() || phase.empty()) bad("fit_promp: phases and positions must be non-empty and equal in number");
  if (!(ridge >= 0.0)) bad("fit_promp: ridge must be >= 0");
  const MatrixXd phi = basis_matrix(phase, n_basis, width);
  const auto n = static_cast<Eigen::Index>(y.size());
  const Eigen::Index B = n_basis;
  MatrixXd Y(n, 3);
  for (Eigen::Index j = 0; j < n; ++j) Y.row(j) = y[static_cast<std::size_t>(j)].transpose();
  const Eigen::RowVector3d mean = Y.colwise().mean();
  const MatrixXd Yc = Y.rowwise() - mean;
  MatrixXd A = phi.transpose() * phi;
  const double lambda = std::max(ridge, 1e-10) * A.trace() / static_cast<double>(B);
  A.diagonal().array() += lambda;
  const Eigen::LLT<MatrixXd> llt = robust_llt(A, "ProMP fit");
  MatrixXd W = llt.solve(phi.transpose() * Yc);
  W.rowwise() += mean;  // the normalised basis sums to one: adding c to every weight adds c
  return W;
}

VectorXd demo_weights(const apps::Demo& d, int n_basis, double width, double ridge) {
  validate_demo(d, 0);
  const std::vector<double> z = demo_phase(d);
  const MatrixXd wh = fit_promp(z, d.h, n_basis, width, ridge);
  const MatrixXd wr = fit_promp(z, d.r, n_basis, width, ridge);
  const Eigen::Index B = n_basis;
  VectorXd w(6 * B);
  for (Eigen::Index k = 0; k < 3; ++k) {
    w.segment(k * B, B) = wh.col(k);
    w.segment((3 + k) * B, B) = wr.col(k);
  }
  return w;
}

}  // namespace mf::mip
