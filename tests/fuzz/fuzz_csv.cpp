// libFuzzer target: arbitrary text as a demonstrations CSV (apps/common/demos_csv.hpp).
// parse_demos_csv must either return a well-formed DemoSet or throw DataError: any other
// exception (it escapes and aborts), crash or sanitizer report is a finding, and so is a returned
// set that breaks the reader's documented guarantees (checked below).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unordered_set>

#include "common/demos_csv.hpp"

namespace {

[[noreturn]] void finding(const char* what, std::size_t demo) {
  std::fprintf(stderr, "fuzz_csv: parse_demos_csv returned a set that breaks its contract: %s (demo %zu)\n", what, demo);
  std::abort();
}

void check(const mf::apps::DemoSet& set, const mf::apps::ReadOptions& opt) {
  if (set.demos.empty()) finding("no demos", 0);
  if (opt.require_robot && !set.has_robot) finding("robot columns required but absent", 0);
  std::unordered_set<std::string> ids;
  for (std::size_t i = 0; i < set.demos.size(); ++i) {
    const mf::apps::Demo& d = set.demos[i];
    if (!ids.insert(d.id).second) finding("demo id repeated", i);
    if (d.id.empty()) finding("empty id", i);
    if (d.t.size() < opt.min_samples) finding("fewer samples than min_samples", i);
    if (d.h.size() != d.t.size()) finding("hand samples != times", i);
    if (set.has_robot ? d.r.size() != d.t.size() : !d.r.empty()) finding("robot samples != times", i);
    if (!set.has_labels && !d.label.empty()) finding("label without a label column", i);
    for (std::size_t k = 0; k < d.t.size(); ++k) {
      if (!std::isfinite(d.t[k]) || !d.h[k].allFinite()) finding("non-finite value", i);
      if (k > 0 && !(d.t[k] > d.t[k - 1])) finding("time not strictly increasing", i);
      if (set.has_robot && !d.r[k].allFinite()) finding("non-finite robot value", i);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const mf::apps::ReadOptions options[] = {{true, 2}, {false, 1}};
  for (const mf::apps::ReadOptions& opt : options) {
    try {
      check(mf::apps::parse_demos_csv(text, "fuzz.csv", opt), opt);
    } catch (const mf::apps::DataError&) {
      // the documented way to reject bad input
    }
  }
  return 0;
}
