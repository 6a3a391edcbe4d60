// `motionflow train` and `motionflow inspect`.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/command.hpp"
#include "common/demos_csv.hpp"
#include "motionflow/model.hpp"
#include "motionflow/port/model_file.hpp"
#include "robots/robots.hpp"
#include "common/model_io.hpp"
#include "train/trainer.hpp"

namespace mf::apps {

namespace {

struct TrainArgs {
  std::string demos, out, arm = "baxter", urdf, preset = "sbc", scalar;
  int clusters = 4;
  std::uint64_t seed = 1;
  double rate = 10.0, lengthscale = 0.0, ess = 0.1, window = 0.0;
  bool quiet = false, no_planning = false, no_rest_gate = false;
};

template <class Cfg>
void print_model(const std::vector<unsigned char>& bytes, const std::string& path, const char* preset) {
  std::vector<std::uint64_t> aligned(bytes.size() / 8 + 1);
  std::memcpy(aligned.data(), bytes.data(), bytes.size());
  auto m = std::make_unique<Model<Cfg>>();
  LoadDiagnostics d;
  const Status s = load_model<Cfg>(aligned.data(), bytes.size(), m.get(), &d);
  if (s != Status::kOk) throw Report(port::describe_load_error(path + ": REJECTED", s, d), 2);
  const auto* b = bytes.data();
  std::printf("%s: valid motionflow model\n", path.c_str());
  std::printf("  format version %u, %s, %zu bytes, CRC-32 %08x, model id %016llx\n", format::read_u32(b + format::kOffVersion),
              sizeof(typename Cfg::Scalar) == 8 ? "double" : "float", bytes.size(), format::read_u32(b + format::kOffCrc),
              static_cast<unsigned long long>(m->id));
  std::printf("  preset %s capacities:", preset);
  for (int i = 0; i < kCapacityFieldCount; ++i) std::printf(" %s=%u", capacity_name(i), Cfg::capacity(i));
  std::printf("\n  rate %g Hz, %d clusters, %d training demos, velocity window %d, dcos eps %.4g\n", m->rate,
              m->num_clusters, m->num_demos, m->vel_window, static_cast<double>(m->dcos_eps));
  std::printf("  flow GP: lengthscale %.4g, signal var %.3g, noise var %.3g\n", m->param(format::kGpLengthscale),
              m->param(format::kGpSignalVar), m->param(format::kGpNoiseVar));
  for (int k = 0; k < m->num_clusters; ++k) {
    int members = 0;
    for (int i = 0; i < m->num_demos; ++i) members += static_cast<int>(m->demo_cluster[i]) == k;
    std::printf("  cluster %d: %3d GP points, %2d demos, label '%s'\n", k, m->cluster[k].n, members, m->cluster_label(k));
  }
  // The demo GPs' actual sizes (the recognizer's work is proportional to them, not to the capacity).
  if (m->num_demos > 0) {
    std::vector<int> n;
    for (int i = 0; i < m->num_demos; ++i) n.push_back(m->demo[i].n);
    std::sort(n.begin(), n.end());
    int total = 0;
    for (int x : n) total += x;
    std::printf("  demo GPs: %d of %d / %d / %d points (min / median / max; %d in all, capacity %d each)\n", m->num_demos,
                n.front(), n[n.size() / 2], n.back(), total, Cfg::kDemoPoints);
  }
  if (m->has_planning) {
    static const char* arms[] = {"cartesian", "baxter", "manipulator-x", "urdf"};
    std::printf("  planning: arm %s, %d joints, %d frames, points hand/wrist/elbow/shoulder = frames %d/%d/%d/%d\n",
                arms[static_cast<int>(m->arm)], m->num_joints, m->num_frames, m->arm_points[0], m->arm_points[1],
                m->arm_points[2], m->arm_points[3]);
    std::printf("  reward: %d inducing points, bandwidths %.3g / %.3g; GRP eps %.3g; IK %d iterations, damping %.3g; ESS target %.2g S\n",
                m->num_inducing, m->param(format::kRewardLenPhi), m->param(format::kRewardLenX), static_cast<double>(m->grp_eps),
                m->ik_iterations, static_cast<double>(m->ik_damping), static_cast<double>(m->ess_fraction));
    std::printf("  data -> robot: scale %.4g, translation (%.4g, %.4g, %.4g)\n", m->param(format::kDataToRobotScale),
                m->param(format::kDataToRobotT), m->param(format::kDataToRobotT + 1), m->param(format::kDataToRobotT + 2));
  } else {
    std::printf("  planning: none (recognition-only model)\n");
  }
  std::printf("  sections:\n");
  const std::uint32_t n = format::read_u32(b + format::kOffSectionCount);
  for (std::uint32_t i = 0; i < n; ++i) {
    const unsigned char* e = b + format::kHeaderSize + i * format::kEntrySize;
    std::printf("    id %2u  elem %u  offset %8llu  size %8llu\n", format::read_u32(e), format::read_u32(e + 4),
                static_cast<unsigned long long>(format::read_u64(e + 8)),
                static_cast<unsigned long long>(format::read_u64(e + 16)));
  }
}

void run_train(const TrainArgs& a) {
  const Capacities caps = preset_capacities(a.preset);
  const std::string scalar = a.scalar.empty() ? (a.preset == "sbc" ? "double" : "float") : a.scalar;
  if (scalar != "float" && scalar != "double") throw DataError("--scalar must be float or double");
  const int sb = scalar == "float" ? 4 : 8;
  // The output is checked before training (which takes seconds to minutes), not only when written.
  if (const std::string err = output_target_error(a.out); !err.empty()) throw ModelError(err);
  TrainOptions opt;
  opt.clusters = a.clusters;
  opt.arm = a.arm;
  opt.seed = a.seed;
  opt.rate = a.rate;
  opt.lengthscale = a.lengthscale;
  opt.planning = !a.no_planning;
  opt.ess_fraction = a.ess;
  opt.window_s = a.window;
  opt.rest_gate = !a.no_rest_gate;
  if (!a.quiet) opt.log = [](const std::string& s) { std::printf("  %s\n", s.c_str()); };
  if (!a.urdf.empty())
    opt.robot = robot_from_urdf_file(a.urdf);
  else
    opt.robot = bundled_robot(a.arm);
  const DemoSet set = read_demos_csv(a.demos, ReadOptions{opt.planning, 2});
  if (!a.quiet) std::printf("motionflow train: %s -> %s (preset %s, %s)\n", a.demos.c_str(), a.out.c_str(), a.preset.c_str(), scalar.c_str());
  const TrainResult r = train_model(set, opt, caps);
  const std::vector<unsigned char> bytes = serialize_model(r.model, caps, sb);
  // Validate with the controller's own loader before writing.
  std::string preset;
  int sbytes = 0;
  header_preset(bytes, &preset, &sbytes);
  with_model_config(a.preset, sb, [&](auto cfg) {
    using Cfg = decltype(cfg);
    std::vector<std::uint64_t> aligned(bytes.size() / 8 + 1);
    std::memcpy(aligned.data(), bytes.data(), bytes.size());
    auto m = std::make_unique<Model<Cfg>>();
    const Status s = load_model<Cfg>(aligned.data(), bytes.size(), m.get());
    if (s != Status::kOk) throw ModelError(std::string("internal: the written model does not validate: ") + status_message(s));
  });
  write_file(a.out, bytes);
  if (a.quiet) return;
  const TrainReport& rep = r.report;
  std::printf("summary: %d demos, %d grid samples, %zu clusters (spectral sigma %.3g)\n", rep.demos, rep.grid_samples,
              rep.clusters.size(), rep.sigma);
  for (std::size_t k = 0; k < rep.clusters.size(); ++k)
    std::printf("  cluster %zu: %2d demos, %3d GP points%s%s%s\n", k, rep.clusters[k].size, rep.clusters[k].gp_points,
                set.has_labels ? ", majority '" : "", set.has_labels ? rep.clusters[k].label.c_str() : "",
                set.has_labels ? ("' purity " + std::to_string(rep.clusters[k].purity).substr(0, 4)).c_str() : "");
  if (set.has_labels) std::printf("  label purity %.3f, adjusted Rand index %.3f\n", rep.purity, rep.ari);
  std::printf("  hyperparameters: flow GP lengthscale %.4g (data scale %.4g), noise %.3g; velocity GP %.3g s, ratio %.3g\n",
              rep.gp_lengthscale, rep.data_scale, rep.gp_noise_var, rep.vel_lengthscale, rep.vel_ratio);
  std::printf("  model file %s: %zu bytes, trained in %.2f s\n", a.out.c_str(), bytes.size(), rep.seconds);
}

void run_inspect(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file(path);
  std::string preset;
  int sb = 0;
  if (bytes.size() < format::kHeaderSize)
    throw Report(path + ": REJECTED: kModelTooSmall: " + status_message(Status::kModelTooSmall) + " (" +
                     std::to_string(bytes.size()) + " bytes)",
                 2);
  if (!header_preset(bytes, &preset, &sb) ||
      !with_model_config(preset, sb, [&](auto cfg) { print_model<decltype(cfg)>(bytes, path, preset.c_str()); })) {
    // Not one of this build's presets: validate against the default preset for the exact reason.
    print_model<SbcDouble>(bytes, path, "sbc");
  }
}

}  // namespace

void register_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* c = app.add_subcommand("train", "Train a motion flow model from demonstrations and write a model file");
  c->add_option("demos", a->demos, "Demonstrations CSV (demo,label,t,hx,hy,hz,rx,ry,rz)")->required();
  c->add_option("-o,--output", a->out, "Model file to write")->required();
  c->add_option("--clusters,-k", a->clusters, "Number of clusters K")->capture_default_str();
  c->add_option("--arm", a->arm, "Robot arm: baxter | manipulator-x | cartesian")
      ->check(CLI::IsMember({"baxter", "manipulator-x", "cartesian"}))
      ->capture_default_str();
  c->add_option("--urdf", a->urdf, "URDF of another serial arm (chain from the root to its longest leaf)");
  c->add_option("--seed", a->seed, "Seed of the clustering")->capture_default_str();
  c->add_option("--preset", a->preset, "Compile-time preset the controller runs: sbc | mcu | fuzz (tests/fuzz)")
      ->check(CLI::IsMember({"sbc", "mcu", "fuzz"}))
      ->capture_default_str();
  c->add_option("--scalar", a->scalar, "Scalar type: float | double (default: double for sbc, float for mcu and fuzz)");
  c->add_option("--rate", a->rate, "Model rate in Hz (demos are resampled to it)")->capture_default_str();
  c->add_option("--lengthscale", a->lengthscale, "Flow GP lengthscale (default: maximum marginal likelihood)");
  c->add_option("--ess-fraction", a->ess, "Target effective sample size of the plan softmax, as a fraction of S")
      ->capture_default_str();
  c->add_option("--window", a->window, "Recognition window in seconds (default: chosen by leave-one-out with the final-pose temperature; the mean demo duration without robot data)");
  c->add_flag("--no-rest-gate", a->no_rest_gate, "Window every sample, also at rest (the paper's similarity)");
  c->add_flag("--no-planning", a->no_planning, "Recognition-only model (no robot columns needed)");
  c->add_flag("-q,--quiet", a->quiet, "No progress or summary");
  c->callback([a] { run_train(*a); });
}

void register_inspect_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* c = app.add_subcommand("inspect", "Validate a model file with the controller's loader and print its contents");
  c->add_option("model", *path, "Model file")->required();
  c->callback([path] { run_inspect(*path); });
}

}  // namespace mf::apps
