// Tuning the MIP by k-fold cross-validation on the training demos only (docs/mip.md, "Tuning").
#include "mip/mip.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <tuple>
#include <utility>
#include <vector>

#include "common/error.hpp"
#include "common/random.hpp"
#include "mip/mip_internal.hpp"

namespace mf::mip {

using namespace detail;

namespace {

template <class T>
T nearest_in(const std::vector<T>& grid, T v, bool logscale) {
  T best = grid.front();
  double bd = std::numeric_limits<double>::infinity();
  for (T g : grid) {
    const double a = static_cast<double>(g), b = static_cast<double>(v);
    const double dd = (logscale && a > 0.0 && b > 0.0) ? std::abs(std::log(a / b)) : std::abs(a - b);
    if (dd < bd) {
      bd = dd;
      best = g;
    }
  }
  return best;
}

struct Config {
  int nb;
  double ridge, noise, reg;
  int K;
  bool operator<(const Config& o) const {
    return std::tie(nb, ridge, noise, reg, K) < std::tie(o.nb, o.ridge, o.noise, o.reg, o.K);
  }
};

}  // namespace

TuneResult tune(const std::vector<apps::Demo>& demos, const MipOptions& base, const TuneGrid& grid) {
  const auto t_start = std::chrono::steady_clock::now();
  validate_options(base);
  if (demos.size() < 3) bad("tune: need at least 3 demos");
  for (std::size_t i = 0; i < demos.size(); ++i) validate_demo(demos[i], i);
  if (grid.n_basis.empty() || grid.ridge.empty() || grid.obs_noise.empty() || grid.gmm_reg.empty())
    bad("tune: every grid must have at least one value");
  if (grid.ratios.empty()) bad("tune: no observation ratios");
  for (double r : grid.ratios)
    if (!(r > 0.0 && r <= 1.0)) bad("tune: ratios must be in (0, 1]");
  for (int b : grid.n_basis)
    if (b < 1) bad("tune: n_basis values must be >= 1");
  for (double v : grid.ridge)
    if (!(v >= 0.0)) bad("tune: ridge values must be >= 0");
  for (double v : grid.obs_noise)
    if (!(v > 0.0)) bad("tune: obs_noise values must be > 0");
  for (double v : grid.gmm_reg)
    if (!(v > 0.0)) bad("tune: gmm_reg values must be > 0");
  for (int k : grid.n_components)
    if (k < 1) bad("tune: n_components values must be >= 1");
  if (grid.n_points < 2) bad("tune: n_points must be >= 2");

  const std::size_t N = demos.size();
  const std::size_t F = (grid.folds <= 1 || static_cast<std::size_t>(grid.folds) >= N) ? N : static_cast<std::size_t>(grid.folds);
  std::vector<std::size_t> perm(N);
  std::iota(perm.begin(), perm.end(), 0);
  apps::SplitMix64 rng(grid.fold_seed);
  for (std::size_t i = N - 1; i > 0; --i) std::swap(perm[i], perm[rng.index(i + 1)]);
  std::vector<std::size_t> fold_of(N);
  for (std::size_t i = 0; i < N; ++i) fold_of[perm[i]] = i % F;

  const std::vector<int> Ks = grid.n_components.empty() ? std::vector<int>{base.n_components} : grid.n_components;

  std::map<std::pair<int, double>, MatrixXd> wcache;  // (B, ridge) -> N x 6B weights
  std::map<std::tuple<int, double, double, int, std::size_t>, std::shared_ptr<Model>> mcache;
  std::map<Config, double> scores;
  TuneResult res;

  auto options_of = [&](const Config& c) {
    MipOptions o = base;
    o.n_basis = c.nb;
    o.ridge = c.ridge;
    o.obs_noise = c.noise;
    o.gmm_reg = c.reg;
    o.n_components = c.K;
    return o;
  };

  auto evaluate = [&](const Config& c) -> double {
    auto it = scores.find(c);
    if (it != scores.end()) return it->second;
    const MipOptions o = options_of(c);
    auto wk = std::make_pair(c.nb, c.ridge);
    if (!wcache.count(wk)) {
      MatrixXd W(static_cast<Eigen::Index>(N), 6 * static_cast<Eigen::Index>(c.nb));
      for (std::size_t i = 0; i < N; ++i)
        W.row(static_cast<Eigen::Index>(i)) = demo_weights(demos[i], c.nb, o.basis_width, c.ridge).transpose();
      wcache.emplace(wk, std::move(W));
    }
    const MatrixXd& Wall = wcache.at(wk);
    double sum = 0.0;
    std::size_t count = 0;
    bool failed = false;
    for (std::size_t f = 0; f < F && !failed; ++f) {
      auto mk = std::make_tuple(c.nb, c.ridge, c.reg, c.K, f);
      if (!mcache.count(mk)) {
        std::vector<apps::Demo> tr;
        std::vector<Eigen::Index> rows;
        for (std::size_t i = 0; i < N; ++i)
          if (fold_of[i] != f) {
            tr.push_back(demos[i]);
            rows.push_back(static_cast<Eigen::Index>(i));
          }
        MatrixXd W(static_cast<Eigen::Index>(rows.size()), Wall.cols());
        for (std::size_t r = 0; r < rows.size(); ++r) W.row(static_cast<Eigen::Index>(r)) = Wall.row(rows[r]);
        std::shared_ptr<Model> m;  // null: the fold cannot train this configuration (e.g. too few demos for K)
        if (fit_problem(tr.size(), W, o).empty()) m = std::make_shared<Model>(train_from_weights(tr, W, o));
        mcache.emplace(mk, m);
      }
      const std::shared_ptr<Model>& m = mcache.at(mk);
      if (!m) {
        failed = true;
        break;
      }
      for (std::size_t i = 0; i < N; ++i) {
        if (fold_of[i] != f) continue;
        for (double r : grid.ratios) {
          sum += rms_impl(*m, demos[i], r, grid.n_points, c.noise, base.robot_start_noise);
          ++count;
        }
      }
    }
    const double v = failed ? std::numeric_limits<double>::infinity() : sum / static_cast<double>(count);
    scores.emplace(c, v);
    res.evaluated.push_back({c.nb, c.ridge, c.noise, c.reg, c.K, v});
    return v;
  };

  Config cur{nearest_in(grid.n_basis, base.n_basis, true), nearest_in(grid.ridge, base.ridge, true),
             nearest_in(grid.obs_noise, base.obs_noise, true), nearest_in(grid.gmm_reg, base.gmm_reg, true),
             nearest_in(Ks, base.n_components, false)};
  double cur_v = std::numeric_limits<double>::infinity();

  if (grid.full_search) {
    for (int nb : grid.n_basis)
      for (double ri : grid.ridge)
        for (double no : grid.obs_noise)
          for (double rg : grid.gmm_reg)
            for (int K : Ks) {
              const Config c{nb, ri, no, rg, K};
              const double v = evaluate(c);
              if (v < cur_v) {
                cur_v = v;
                cur = c;
              }
            }
  } else {
    cur_v = evaluate(cur);
    const int passes = std::max(1, grid.coordinate_passes);
    for (int pass = 0; pass < passes; ++pass) {
      bool changed = false;
      auto sweep = [&](auto values, auto setter) {
        Config best = cur;
        double best_v = cur_v;
        for (auto v : values) {
          Config c = cur;
          setter(c, v);
          const double s = evaluate(c);
          if (s < best_v) {
            best_v = s;
            best = c;
          }
        }
        if (best < cur || cur < best) changed = true;
        cur = best;
        cur_v = best_v;
      };
      sweep(grid.gmm_reg, [](Config& c, double v) { c.reg = v; });
      sweep(grid.obs_noise, [](Config& c, double v) { c.noise = v; });
      sweep(grid.n_basis, [](Config& c, int v) { c.nb = v; });
      sweep(grid.ridge, [](Config& c, double v) { c.ridge = v; });
      if (Ks.size() > 1) sweep(Ks, [](Config& c, int v) { c.K = v; });
      if (!changed) break;
    }
  }
  if (!std::isfinite(cur_v)) throw apps::Error("mip: tune: no configuration could be trained on every fold");
  res.best = options_of(cur);
  res.best_rms = cur_v;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace mf::mip
