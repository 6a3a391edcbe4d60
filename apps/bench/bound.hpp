// motionflow-bench --bound (bound.cpp): the worst-case instruction bound of one recognizer update
// and one replan (docs/architecture.md "Cost"), counted by callgrind in a rerun of the bench
// under valgrind, next to the typical figures, the arithmetic work and the exact reference.
#pragma once

#include <string>

#include "bench/bench_common.hpp"

namespace mf::bench {

struct BoundOptions {
  double margin = 0.10;  // bound = formula x (1 + margin)
  bool check = false;
  std::string callgrind_base;  // set in the process under callgrind
};

/// The --bound report for the model at the preset; 0, 1 (--check failed) or 2 (bad input).
/// Must run under callgrind (opt.callgrind_base set): see rerun_under_callgrind.
int run_bound(Preset preset, const std::string& model_path, const mf::apps::DemoSet& demos, int pushes, int plans,
              const BoundOptions& opt);

/// Runs this program again under callgrind with the same arguments (the --bound regions need
/// it); returns its exit code, 77 if valgrind cannot be started.
int rerun_under_callgrind(int argc, char** argv);

}  // namespace mf::bench
