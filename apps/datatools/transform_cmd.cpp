// `motionflow transform`: rewrites demonstrations the way recorded data from elsewhere differ
// from ours - another sample rate, another coordinate frame, very different lengths, longer rests -
// to test every tool on such data (tests/robustness) and to bring other data into a frame.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "common/command.hpp"
#include "common/demos_csv.hpp"

namespace mf::apps {

namespace {

struct Args {
  std::string in, out, frame = "x,y,z";
  double rate = 0, rest = 0;
  std::vector<double> translate = {0, 0, 0}, time_scale = {1.0};
};

// "x,z,-y": new x = old x, new y = old z, new z = -old y.
Eigen::Matrix3d parse_frame(const std::string& spec) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
  std::stringstream ss(spec);
  std::string tok;
  int row = 0;
  bool used[3] = {false, false, false};
  while (std::getline(ss, tok, ',')) {
    if (row >= 3) throw OptionError("--frame", "expects three axes like x,z,-y");
    double sign = 1;
    if (!tok.empty() && (tok[0] == '-' || tok[0] == '+')) {
      sign = tok[0] == '-' ? -1 : 1;
      tok = tok.substr(1);
    }
    if (tok.size() != 1 || tok[0] < 'x' || tok[0] > 'z') throw OptionError("--frame", "axis '" + tok + "' is not x, y or z");
    const int c = tok[0] - 'x';
    if (used[c]) throw OptionError("--frame", "axis " + tok + " used twice");
    used[c] = true;
    R(row++, c) = sign;
  }
  if (row != 3) throw OptionError("--frame", "expects three axes like x,z,-y");
  return R;
}

Eigen::Vector3d lerp(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& p, double tq) {
  if (tq <= t.front()) return p.front();
  if (tq >= t.back()) return p.back();
  std::size_t j = 0;
  while (j + 1 < t.size() && t[j + 1] < tq) ++j;
  const double f = (tq - t[j]) / (t[j + 1] - t[j]);
  return (1 - f) * p[j] + f * p[j + 1];
}

void run(const Args& a) {
  if (a.translate.size() != 3) throw OptionError("--translate", "expects x,y,z");
  for (double s : a.time_scale)
    if (!(s > 0)) throw OptionError("--time-scale", "factors must be positive");
  if (a.rate < 0 || a.rest < 0) throw OptionError("--rate/--rest", "must not be negative");
  const Eigen::Matrix3d R = parse_frame(a.frame);
  const Eigen::Vector3d T(a.translate[0], a.translate[1], a.translate[2]);
  const DemoSet in = read_demos_csv(a.in, ReadOptions{false, 2});
  std::vector<Demo> out;
  for (std::size_t i = 0; i < in.demos.size(); ++i) {
    const Demo& d = in.demos[i];
    const double s = a.time_scale[i % a.time_scale.size()];
    Demo o;
    o.id = d.id;
    o.label = d.label;
    std::vector<double> t;
    for (double x : d.t) t.push_back(d.t.front() + s * (x - d.t.front()));
    const double t0 = t.front() - a.rest, t1 = t.back() + a.rest;
    std::vector<double> times;
    if (a.rate > 0) {
      check_resample_span(in.path, d, t0, t1, 1.0 / a.rate);
      for (long k = 0; t0 + static_cast<double>(k) / a.rate <= t1 + 1e-9; ++k) times.push_back(t0 + static_cast<double>(k) / a.rate);
    } else {
      if (a.rest > 0) times.push_back(t0);
      times.insert(times.end(), t.begin(), t.end());
      if (a.rest > 0) times.push_back(t1);
    }
    for (double tq : times) {
      o.t.push_back(tq - t0);
      o.h.push_back(R * lerp(t, d.h, tq) + T);
      if (!d.r.empty()) o.r.push_back(R * lerp(t, d.r, tq) + T);
    }
    out.push_back(std::move(o));
  }
  write_demos_csv(a.out, out);
  std::printf("motionflow transform: %zu demos -> %s\n", out.size(), a.out.c_str());
}

}  // namespace

void register_transform_command(CLI::App& app) {
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("transform",
                                   "Rewrite demonstrations: resample, change the coordinate frame, stretch durations, add rest");
  c->add_option("input", a->in, "Demonstrations CSV")->required();
  c->add_option("-o,--output", a->out, "Output CSV")->required();
  c->add_option("--rate", a->rate, "Resample every demo to this rate (Hz); 0 keeps the samples");
  c->add_option("--frame", a->frame, "New axes in terms of the old, e.g. x,z,-y (y up)")->capture_default_str();
  c->add_option("--translate", a->translate, "Offset added after the rotation (m)")->delimiter(',');
  c->add_option("--time-scale", a->time_scale, "Duration factors, cycled over the demos, e.g. 1,2.5,0.7")->delimiter(',');
  c->add_option("--rest", a->rest, "Seconds of rest added at the start and the end of every demo");
  c->callback([a] { run(*a); });
}

}  // namespace mf::apps
