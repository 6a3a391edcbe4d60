// `motionflow synth`: writes synthetic interacting demonstrations (docs/synth.md).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include "common/command.hpp"
#include "common/demos_csv.hpp"
#include "synth/synth.hpp"

namespace mf::apps {
namespace {

struct SynthArgs {
  mf::synth::SynthOptions opt;
  std::string out_dir;
  std::string out_all;
};

[[noreturn]] void fail(const std::string& msg) {
  std::fprintf(stderr, "motionflow synth: error: %s\n", msg.c_str());
  throw CommandExit{2};
}

std::string fmt_g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Accepts a non-negative decimal integer <= max (given as digits) and strips its leading zeros, so
// that CLI11 never reads "010" as octal or "0x10" as hex.
CLI::Validator decimal(const std::string& name, const std::string& max, const std::string& desc) {
  return CLI::Validator(
      [name, max](std::string& v) -> std::string {
        const bool digits = !v.empty() && v.find_first_not_of("0123456789") == std::string::npos;
        const std::string t = digits ? v.substr(std::min(v.find_first_not_of('0'), v.size() - 1)) : v;
        if (!digits || t.size() > max.size() || (t.size() == max.size() && t > max))
          return name + " must be a non-negative decimal integer, at most " + max + ", got '" + v + "'";
        v = t;
        return std::string();
      },
      desc, name);
}

std::size_t count_rows(const std::vector<Demo>& demos) {
  std::size_t n = 0;
  for (const Demo& d : demos) n += d.t.size();
  return n;
}

void write_file(const std::string& path, const std::vector<Demo>& demos) {
  try {
    write_demos_csv(path, demos);
  } catch (const std::exception& e) {
    fail(std::string(e.what()) + " (is the directory writable?)");
  }
  std::printf("wrote %s: %zu demos, %zu samples\n", path.c_str(), demos.size(), count_rows(demos));
}

void run(const SynthArgs& a) {
  using namespace mf::synth;
  if (a.out_dir.empty() && a.out_all.empty()) fail("nothing to write: give -o DIR and/or --out-all FILE");
  try {
    validate(a.opt);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  const int n_test = test_count(a.opt);
  if (!a.out_dir.empty() && (n_test == 0 || n_test == a.opt.per_mode))
    fail("--test-fraction " + fmt_g(a.opt.test_fraction) + " with --per-mode " +
         std::to_string(a.opt.per_mode) + " leaves " + (n_test == 0 ? "test.csv" : "train.csv") +
         " empty (it needs at least one demo per mode; use --out-all for a single file)");

  const std::vector<SynthDemo> demos = synthesize_detailed(a.opt);
  if (!a.out_dir.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path dir(a.out_dir);
    if (!fs::is_directory(dir, ec)) {
      fs::create_directories(dir, ec);
      if (ec || !fs::is_directory(dir)) fail("cannot create output directory '" + a.out_dir + "': " + ec.message());
    }
    const TrainTest tt = split_train_test(demos, a.opt);
    write_file((dir / "train.csv").string(), tt.train);
    write_file((dir / "test.csv").string(), tt.test);
  }
  if (!a.out_all.empty()) {
    std::vector<Demo> all;
    all.reserve(demos.size());
    for (const SynthDemo& s : demos) all.push_back(s.demo);
    write_file(a.out_all, all);
  }
}

}  // namespace

void register_synth_command(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* sub = app.add_subcommand(
      "synth",
      "Generate synthetic interacting human-robot demonstrations (demonstrations CSV: "
      "demo,label,t,hx,hy,hz,rx,ry,rz) in the paper's four modes: center_handover, right_handover, "
      "right_swipe, left_swipe. Human right hand and robot (Baxter right arm) end-effector in the Baxter "
      "base frame (x forward, y left, z up; m). Deterministic: the same options give byte-identical files. "
      "The generative model is documented in docs/synth.md.");
  sub->add_option("-o,--out-dir", args->out_dir,
                  "Write DIR/train.csv and DIR/test.csv (DIR is created if missing). Per mode, the first "
                  "demos (by index) go to train.csv and the last round(test-fraction * per-mode) to test.csv")
      ->type_name("DIR");
  sub->add_option("--out-all", args->out_all, "Also (or instead) write every demo into one file FILE")
      ->type_name("FILE");
  sub->add_option("--rate", args->opt.rate, "Sample rate in Hz (1..1000); sample k is at t = k / rate")
      ->type_name("HZ")
      ->capture_default_str();
  sub->add_option("--per-mode", args->opt.per_mode, "Number of demos per mode (1..1000)")
      ->type_name("N")
      ->capture_default_str()
      ->transform(decimal("--per-mode", "1000", ""));
  sub->add_option("--seed", args->opt.seed, "Random seed (unsigned 64-bit); same seed, same files")
      ->type_name("S")
      ->capture_default_str()
      ->transform(decimal("--seed", "18446744073709551615", ""));
  sub->add_option("--test-fraction", args->opt.test_fraction,
                  "Fraction of each mode's demos that go to test.csv, in [0, 1] (rounded half up per mode; "
                  "with -o both files must get at least one demo per mode)")
      ->type_name("F")
      ->capture_default_str();
  sub->add_option("--noise", args->opt.noise_sd,
                  "Sensor noise: Gaussian standard deviation per axis in m, in [0, 0.05] (0 = noise-free)")
      ->type_name("SD")
      ->capture_default_str();
  sub->callback([args]() { run(*args); });
}

}  // namespace mf::apps
