// `motionflow split`: divides one demonstrations CSV (e.g. recorded data from elsewhere) into a
// train and a test file for `motionflow train` / `motionflow eval`: per label (all demos as one
// group when the file has no labels), a seeded shuffle, then the test fraction of each group
// (at least one demo each side when a group has two or more; a single demo goes to train).
// --max-train caps the train file (e.g. at a preset's demo capacity) keeping the groups'
// proportions; demos left out of both files are reported.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/command.hpp"
#include "common/demos_csv.hpp"
#include "motionflow/rng.hpp"

namespace mf::apps {

namespace {

struct Args {
  std::string in, out_dir;
  double test_fraction = 0.5;
  std::uint64_t seed = 1;
  int max_train = 0;
};

// Fisher-Yates with the core's portable generator: the same split on every platform.
void shuffle(std::vector<std::size_t>& v, Rng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng.next_u32() % static_cast<std::uint32_t>(i));
    std::swap(v[i - 1], v[j]);
  }
}

void run(const Args& a) {
  if (!(a.test_fraction > 0 && a.test_fraction < 1))
    throw OptionError("--test-fraction", "must lie strictly between 0 and 1");
  if (a.max_train < 0) throw OptionError("--max-train", "must not be negative");
  const DemoSet in = read_demos_csv(a.in, ReadOptions{false, 2});
  if (in.demos.size() < 2) throw DataError(a.in + ": " + std::to_string(in.demos.size()) + " demo(s); a split needs two or more");
  // Groups in order of first appearance (labels, or one group).
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < in.demos.size(); ++i) {
    const std::string& l = in.demos[i].label;
    if (!groups.count(l)) order.push_back(l);
    groups[l].push_back(i);
  }
  Rng rng(a.seed);
  std::vector<std::vector<std::size_t>> train_of(order.size()), test_of(order.size());
  std::size_t n_train = 0;
  for (std::size_t g = 0; g < order.size(); ++g) {
    std::vector<std::size_t> v = groups[order[g]];
    shuffle(v, rng);
    std::size_t nt = static_cast<std::size_t>(std::lround(a.test_fraction * static_cast<double>(v.size())));
    if (v.size() >= 2)
      nt = std::min(std::max<std::size_t>(nt, 1), v.size() - 1);
    else
      nt = 0;  // a single demo of an intention can only be learnt from: it goes to train
    test_of[g].assign(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(nt));
    train_of[g].assign(v.begin() + static_cast<std::ptrdiff_t>(nt), v.end());
    n_train += train_of[g].size();
  }
  std::size_t left_out = 0;
  if (a.max_train > 0 && n_train > static_cast<std::size_t>(a.max_train)) {
    // One train demo per group first, then the rest shared in proportion to the groups' train
    // sizes by largest remainder (ties to the group seen first).
    if (static_cast<std::size_t>(a.max_train) < order.size())
      throw OptionError("--max-train", std::to_string(a.max_train) + " is fewer than the " +
                                                    std::to_string(order.size()) + " labels (one train demo each)");
    const std::size_t spare = static_cast<std::size_t>(a.max_train) - order.size();
    const double f = static_cast<double>(spare) / static_cast<double>(n_train - order.size());
    std::vector<std::size_t> keep(order.size());
    std::vector<double> rest(order.size());
    std::size_t kept = 0;
    for (std::size_t g = 0; g < order.size(); ++g) {
      const double share = f * static_cast<double>(train_of[g].size() - 1);
      keep[g] = 1 + static_cast<std::size_t>(std::floor(share));
      rest[g] = share - std::floor(share);
      kept += keep[g];
    }
    std::vector<std::size_t> by_rest(order.size());
    for (std::size_t g = 0; g < order.size(); ++g) by_rest[g] = g;
    std::stable_sort(by_rest.begin(), by_rest.end(), [&](std::size_t x, std::size_t y) { return rest[x] > rest[y]; });
    for (std::size_t k = 0; kept < static_cast<std::size_t>(a.max_train) && k < by_rest.size(); ++k)
      if (keep[by_rest[k]] < train_of[by_rest[k]].size()) {
        ++keep[by_rest[k]];
        ++kept;
      }
    for (std::size_t g = 0; g < order.size(); ++g) {
      left_out += train_of[g].size() - keep[g];
      train_of[g].resize(keep[g]);
    }
  }
  // Each file keeps the input's order of demos.
  auto collect = [&](const std::vector<std::vector<std::size_t>>& parts) {
    std::vector<std::size_t> idx;
    for (const auto& p : parts) idx.insert(idx.end(), p.begin(), p.end());
    std::sort(idx.begin(), idx.end());
    std::vector<Demo> out;
    for (std::size_t i : idx) out.push_back(in.demos[i]);
    return out;
  };
  const std::vector<Demo> train = collect(train_of), test = collect(test_of);
  if (test.empty())
    throw DataError(a.in + ": no label has two or more demos, so nothing is left for the test file");
  std::error_code ec;
  std::filesystem::create_directories(a.out_dir, ec);
  if (ec) throw DataError(a.out_dir + ": cannot create directory: " + ec.message());
  write_demos_csv(a.out_dir + "/train.csv", train);
  write_demos_csv(a.out_dir + "/test.csv", test);
  std::printf("motionflow split: %zu demos from %s -> %s/train.csv (%zu), %s/test.csv (%zu)", in.demos.size(),
              a.in.c_str(), a.out_dir.c_str(), train.size(), a.out_dir.c_str(), test.size());
  if (left_out) std::printf(", %zu left out (--max-train %d)", left_out, a.max_train);
  std::printf("\n");
  for (std::size_t g = 0; g < order.size(); ++g)
    std::printf("  %s: %zu train, %zu test\n", order[g].empty() ? "(no label)" : order[g].c_str(), train_of[g].size(),
                test_of[g].size());
}

}  // namespace

void register_split_command(CLI::App& app) {
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("split", "Split one demonstrations CSV into train.csv and test.csv, per label, seeded");
  c->add_option("input", a->in, "Demonstrations CSV")->required();
  c->add_option("-o,--out", a->out_dir, "Output directory (train.csv, test.csv)")->required();
  c->add_option("--test-fraction", a->test_fraction, "Fraction of each label's demos for the test file")->capture_default_str();
  c->add_option("--seed", a->seed, "Shuffle seed")->capture_default_str();
  c->add_option("--max-train", a->max_train,
                "At most this many train demos (e.g. a preset's demo capacity: 128 for sbc), label proportions kept; 0: no cap")
      ->capture_default_str();
  c->callback([a] { run(*a); });
}

}  // namespace mf::apps
