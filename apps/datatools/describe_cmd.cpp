// `motionflow describe FILE.csv`: the aggregate figures of a demonstrations CSV (durations, rates,
// hand speeds, tracker jumps, noise, rests, partner extent and return, within-mode coupling) with
// the definitions of datatools/describe.hpp (docs/synth.md, "motionflow describe"), as plain text
// in the layout of the recorded-motion notes or, with --csv, as figure,value lines.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "common/demos_csv.hpp"
#include "datatools/describe.hpp"

namespace mf::apps {

void register_describe_command(CLI::App& app) {
  struct Args {
    std::string in;
    bool csv = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "describe",
      "Print the aggregate figures of a demonstrations CSV: demos, labels; duration, samples, rate (p10/p50/p90 "
      "over demos); hand speed p99; % demos with a sample-to-sample jump > 3 m/s; hand noise (RMS residual to a "
      "centred 5-sample mean, mm); % starting / ending at rest (median speed < 0.1 m/s over the first / last "
      "0.3 s); partner extent (largest distance from its first point) and end-to-start / extent; within a label, "
      "|corr| of the human's and partner's farthest-from-start points per axis. docs/synth.md");
  c->add_option("input", a->in, "Demonstrations CSV (demo,label,t,hx,hy,hz[,rx,ry,rz])")->required();
  c->add_flag("--csv", a->csv, "Print figure,value lines instead of text");
  c->callback([a] {
    const DemoSet set = read_demos_csv(a->in, ReadOptions{false, 2});
    const Description d = describe(set);
    const std::string out = a->csv ? format_description_csv(d) : format_description(d, a->in);
    std::fputs(out.c_str(), stdout);
  });
}

}  // namespace mf::apps
