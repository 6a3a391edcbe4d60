// `motionflow synth`: writes synthetic interacting demonstrations (docs/synth.md).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include "common/atomic_file.hpp"
#include "common/command.hpp"
#include "common/demos_csv.hpp"
#include "common/text.hpp"
#include "synth/families.hpp"
#include "synth/synth.hpp"

namespace mf::apps {
namespace {

struct SynthArgs {
  mf::synth::SynthOptions opt;
  std::string out_dir;
  std::string out_all;
  std::string family = "default";
  // Which of --rate, --per-mode, --noise, --test-fraction were given (families have own defaults).
  bool rate_given = false, per_mode_given = false, noise_given = false, fraction_given = false;
};

std::string family_list() {
  std::string s = "  default       the paper's four modes (center/right hand-over, right/left swipe), 10 Hz, rests at both ends\n";
  for (const std::string& n : mf::synth::family_names()) {
    const mf::synth::FamilyInfo i = mf::synth::family_info(n);
    s += "  " + n + std::string(n.size() < 14 ? 14 - n.size() : 1, ' ') + i.summary + "\n";
  }
  return s;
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

// Every output checked before any is written: a refused one leaves the others as they were.
void check_outputs(const SynthArgs& a) {
  std::vector<std::string> paths;
  if (!a.out_dir.empty())
    for (const char* n : {"train.csv", "test.csv"}) paths.push_back((std::filesystem::path(a.out_dir) / n).string());
  if (!a.out_all.empty()) paths.push_back(a.out_all);
  for (const std::string& p : paths)
    if (const std::string err = output_target_error(p); !err.empty()) throw Error(err);
}

void write_file(const std::string& path, const std::vector<Demo>& demos) {
  write_demos_csv(path, demos);  // a DataError names the path and the reason (errno text, or what is in the way)
  std::printf("wrote %s: %zu demos, %zu samples\n", path.c_str(), demos.size(), count_rows(demos));
}

// Creates DIR if it is missing (or fails naming it).
std::filesystem::path output_dir(const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir(out_dir);
  if (!fs::is_directory(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) throw Error("cannot create output directory '" + out_dir + "': " + ec.message());
  }
  return dir;
}

void run_family(const SynthArgs& a) {
  using namespace mf::synth;
  FamilyOptions fo;
  fo.family = a.family;
  fo.seed = a.opt.seed;
  if (a.rate_given) fo.rate = a.opt.rate;
  if (a.per_mode_given) fo.per_mode = a.opt.per_mode;
  if (a.noise_given) fo.noise_sd = a.opt.noise_sd;
  if (a.fraction_given) fo.test_fraction = a.opt.test_fraction;
  validate(fo);
  if (a.rate_given && !(a.opt.rate >= 1.0)) throw Error("--rate must be between 1 and 1000 Hz, got " + fmt("%g", a.opt.rate));
  if (a.noise_given && a.opt.noise_sd < 0) throw Error("--noise must be in [0, 0.05] m, got " + fmt("%g", a.opt.noise_sd));
  if (a.fraction_given && a.opt.test_fraction < 0)
    throw Error("--test-fraction must be in [0, 1], got " + fmt("%g", a.opt.test_fraction));
  if (!a.out_dir.empty())
    for (int n : family_counts(fo)) {
      const int n_test = family_test_count(fo, n);
      if (n_test == 0 || n_test == n)
        throw Error("--test-fraction with " + std::to_string(n) + " demos in a mode of family " + a.family + " leaves " +
             (n_test == 0 ? "test.csv" : "train.csv") + " empty (it needs at least one demo per mode; use --out-all for a single file)");
    }
  check_outputs(a);
  const std::vector<FamilyDemo> demos = synthesize_family(fo);
  if (!a.out_dir.empty()) {
    const std::filesystem::path dir = output_dir(a.out_dir);
    const FamilySplit tt = split_family(demos, fo);
    write_file((dir / "train.csv").string(), tt.train);
    write_file((dir / "test.csv").string(), tt.test);
  }
  if (!a.out_all.empty()) {
    std::vector<Demo> all;
    for (const FamilyDemo& d : demos) all.push_back(d.demo);
    write_file(a.out_all, all);
  }
}

void run(const SynthArgs& a) {
  using namespace mf::synth;
  if (a.family == "list") {
    std::fputs(family_list().c_str(), stdout);
    return;
  }
  if (a.out_dir.empty() && a.out_all.empty()) throw Error("nothing to write: give -o DIR and/or --out-all FILE");
  if (a.family != "default") {
    run_family(a);
    return;
  }
  validate(a.opt);
  const int n_test = test_count(a.opt);
  if (!a.out_dir.empty() && (n_test == 0 || n_test == a.opt.per_mode))
    throw Error("--test-fraction " + fmt("%g", a.opt.test_fraction) + " with --per-mode " +
         std::to_string(a.opt.per_mode) + " leaves " + (n_test == 0 ? "test.csv" : "train.csv") +
         " empty (it needs at least one demo per mode; use --out-all for a single file)");

  check_outputs(a);
  const std::vector<SynthDemo> demos = synthesize_detailed(a.opt);
  if (!a.out_dir.empty()) {
    const std::filesystem::path dir = output_dir(a.out_dir);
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
      "The generative model is documented in docs/synth.md. --family NAME generates a family that behaves like "
      "recorded human motion instead (--family list):\n" + family_list());
  name_errors(sub, 2);  // "motionflow <name>: error: ...", exit 2
  sub->add_option("--family", args->family,
                  "default (the paper's four modes, as above) or a family: interaction, handover, cooperation, "
                  "writing, many; 'list' prints them. A family has its own rate, noise, demos per mode and test "
                  "fraction, used where --rate, --noise, --per-mode, --test-fraction are not given")
      ->type_name("NAME")
      ->capture_default_str();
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
  sub->callback([args, sub]() {
    args->rate_given = sub->get_option("--rate")->count() > 0;
    args->per_mode_given = sub->get_option("--per-mode")->count() > 0;
    args->noise_given = sub->get_option("--noise")->count() > 0;
    args->fraction_given = sub->get_option("--test-fraction")->count() > 0;
    run(*args);
  });
}

}  // namespace mf::apps
