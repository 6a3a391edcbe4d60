// Regression against the fixtures (docs/fixtures.md).
//
// 1. Each default-preset fixture model (fixtures/models/{baxter,manipulator-x}-sbc-{double,float}.mfm)
//    is loaded exactly as the controller loads it at boot (mf::port::load_model_file: mmap + the
//    core's validation), every test demo (fixtures/demos/test.csv) is replayed through the core's
//    streaming Recognizer at the golden observation ratios, and the results are compared with
//    fixtures/golden/<model>-recognition.csv: same observed sample count, same most likely
//    cluster (and its label), same descriptor and confidence.
// 2. The same models' plans: every test demo observed to the golden's ratio, predicted and planned
//    from the rest posture with the golden's seed and reward weight (recognize/plan_golden.hpp),
//    compared with fixtures/golden/<model>-plans.csv (the model's weight) and -plans-w1.csv
//    (weight 1: sampled and scored): same statuses, same ESS and every q.
//    "Same" is bit for bit (==) when the core is built with MF_DETERMINISTIC (the goldens are made
//    in that configuration), otherwise within the tolerances below. Runs on every target (native,
//    aarch64 and armhf under qemu-user); prints the max difference and the number of mismatches.
// 3. A model trained in-process from fixtures/demos/train.csv with K = 4 clusters the four modes
//    (adjusted Rand index >= 0.9) and recognizes test.csv early; accuracy per ratio is printed.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"
#include "motionflow/config.hpp"
#include "motionflow/model.hpp"
#include "motionflow/port/model_file.hpp"
#include "motionflow/recognizer.hpp"
#include "recognize/early_recognition.hpp"
#include "recognize/plan_golden.hpp"
#include "support/synthetic_model.hpp"
#include "train/model_writer.hpp"
#include "train/trainer.hpp"

namespace {

// fixtures/ of the source tree; MF_FIXTURE_DIR overrides it (to check that the test fails on a
// perturbed model or golden without touching the tree).
std::string fixtures() {
  const char* env = std::getenv("MF_FIXTURE_DIR");
  return (env && *env) ? std::string(env) : std::string(MF_SOURCE_DIR) + "/fixtures";
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) FAIL("cannot open " << path << " (regenerate with toolchains/regenerate-fixtures.sh)");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

#ifdef MF_DETERMINISTIC
constexpr bool kDeterministic = true;
#else
constexpr bool kDeterministic = false;
#endif

// Absolute tolerances (docs/fixtures.md, "Tolerances"). With MF_DETERMINISTIC every one is 0: the
// goldens are made in that configuration, and the test asks for the same bits (==).
//
// The default build (FMA contraction where the target has it, Eigen SIMD, libm) against those
// goldens, measured max |value - golden| over every test demo, both plan goldens (2026-12-18):
//                          x86-64    aarch64 (qemu)   armhf (qemu)
//   p, double              0         2.9e-13          1.3e-15   (aarch64: GCC contracts a * b + c
//   p, float               0         2.2e-4           0          into FMA; armhf: libm's last bits)
//   plan q, double (rad)   1.4e-14   9.6e-14          1.2e-14   (Eigen's SIMD sums, FMA, libm)
//   plan q, float (rad)    8.1e-6    6.2e-5           0
//   plan ESS, double       3.9e-14   5.0e-14          5.3e-14
//   plan ESS, float        2.5e-5    3.1e-5           0
// Float p: hand positions of ~1 m carry 1e-7 m; the first moving samples' velocities are
// differences of a few mm, so their directions, and with few samples in the window the
// descriptor, move by 1e-4. The tolerances leave >= 4x room on every target: p 1e-9 / 1e-3,
// q 1e-9 / 3e-4 rad, ESS 1e-9 / 1e-2. The double cases catch any change of behaviour
// (perturbations move p by 1e-4 .. 1e-1); the float cases catch changes of the float path
// (serialisation, float instantiation) above them.
template <class Cfg>
constexpr bool kIsDouble = sizeof(typename Cfg::Scalar) == 8;
template <class Cfg>
constexpr double kTol = kDeterministic ? 0.0 : kIsDouble<Cfg> ? 1e-9 : 1e-3;
template <class Cfg>
constexpr double kPlanTolQ = kDeterministic ? 0.0 : kIsDouble<Cfg> ? 1e-9 : 3e-4;
template <class Cfg>
constexpr double kPlanTolEss = kDeterministic ? 0.0 : kIsDouble<Cfg> ? 1e-9 : 1e-2;

// A golden value as the model's scalar: a %.9g float field read by strtod is the nearest double
// to the decimal, not the float; the cast gives the float's bits back (a no-op for doubles).
template <class Cfg>
double as_scalar(double golden) {
  return static_cast<double>(static_cast<typename Cfg::Scalar>(golden));
}

// Differences from a golden: how many values, how many outside the tolerance (bit-exact: any
// difference), the largest difference and where the first mismatch is.
struct Diffs {
  explicit Diffs(double tolerance) : tol(tolerance) {}
  double tol;
  int values = 0, mismatches = 0;
  double max_diff = 0;
  std::string first;
  void add(double got, double golden, const std::string& where) {
    ++values;
    const double d = std::fabs(got - golden);
    if (!(d <= tol)) {  // NaN included
      if (mismatches++ == 0) {
        char buf[160];
        std::snprintf(buf, sizeof buf, ": got %.17g, golden %.17g (difference %.3g)", got, golden, d);
        first = where + buf;
      }
    }
    if (!(d <= max_diff)) max_diff = d;
  }
  std::string summary(const char* unit) const {
    char buf[200];
    char rule[64] = "bit-exact, MF_DETERMINISTIC";
    if (!kDeterministic) std::snprintf(rule, sizeof rule, "tolerance %g", tol);
    std::snprintf(buf, sizeof buf, "%d values, max difference %.3g%s, %d mismatching (%s)", values, max_diff, unit,
                  mismatches, rule);
    return buf;
  }
};

// The fixture model, mapped and validated as the controller does at boot.
template <class Cfg>
void load_fixture_model(const std::string& model_name, mf::port::ModelFile* file, mf::Model<Cfg>* model) {
  const std::string model_path = fixtures() + "/models/" + model_name + ".mfm";
  std::string err;
  if (!mf::port::load_model_file<Cfg>(model_path, file, model, &err))
    FAIL(err << " (a changed model format needs new fixtures: toolchains/regenerate-fixtures.sh)");
}

std::map<std::string, const mf::apps::Demo*> by_id(const mf::apps::DemoSet& set) {
  std::map<std::string, const mf::apps::Demo*> m;
  for (const auto& d : set.demos) m[d.id] = &d;
  return m;
}

// Top-two margin of a descriptor.
double margin(const std::vector<double>& p) {
  std::vector<double> s = p;
  std::sort(s.rbegin(), s.rend());
  return s.size() > 1 ? s[0] - s[1] : 1.0;
}

template <class Cfg>
void check_against_golden(const std::string& model_name) {
  const std::string golden_path = fixtures() + "/golden/" + model_name + "-recognition.csv";
  INFO("model " << model_name << ", golden " << golden_path);
  mf::port::ModelFile file;
  auto model = std::make_unique<mf::Model<Cfg>>();
  load_fixture_model<Cfg>(model_name, &file, model.get());
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  REQUIRE(rec->bind(*model) == mf::Status::kOk);

  const mf::apps::DemoSet set = mf::apps::read_demos_csv(fixtures() + "/demos/test.csv", mf::apps::ReadOptions{false, 1});
  const std::vector<mf::apps::RecognitionRow> golden = mf::apps::parse_recognition_csv(read_text(golden_path), golden_path);
  const auto demos = by_id(set);

  // The goldens cover every test demo at every default ratio.
  const std::vector<double> ratios = mf::apps::default_ratios();
  REQUIRE(golden.size() == set.demos.size() * ratios.size());
  std::map<std::string, int> rows_per_demo;
  for (const auto& g : golden) ++rows_per_demo[g.demo];
  CHECK(rows_per_demo.size() == set.demos.size());

  const double tol = kTol<Cfg>;
  Diffs dp(tol), dconf(tol);
  double min_margin = 1.0;
  int checked = 0, near_ties = 0, exact_ties = 0;
  for (const auto& g : golden) {
    INFO("demo " << g.demo << " ratio " << g.ratio);
    REQUIRE(demos.count(g.demo) == 1);
    REQUIRE(std::find(ratios.begin(), ratios.end(), g.ratio) != ratios.end());
    const mf::apps::RecognitionRow r = mf::apps::recognize_demo(*rec, *model, *demos.at(g.demo), g.ratio);
    CHECK(r.label == g.label);
    CHECK(r.samples == g.samples);
    REQUIRE(r.p.size() == g.p.size());
    const double m = margin(g.p);
    if (m > 0) min_margin = std::min(min_margin, m);
    if (m == 0) ++exact_ties;  // no evidence yet (e.g. only rest observed): uniform descriptor
    if (m > 2 * tol || kDeterministic) {
      CHECK(r.most_likely == g.most_likely);
      CHECK(r.cluster_label == g.cluster_label);
    } else {
      // The golden's top two are within the tolerance: either may win on another target (an
      // exact tie is decided the same way everywhere: the first cluster).
      if (m > 0) ++near_ties;
      REQUIRE(r.most_likely >= 0);
      CHECK(std::fabs(g.p[static_cast<std::size_t>(r.most_likely)] - g.p[static_cast<std::size_t>(g.most_likely)]) <= 2 * tol);
    }
    const std::string where = g.demo + " at " + std::to_string(g.ratio);
    for (std::size_t k = 0; k < r.p.size(); ++k) dp.add(r.p[k], as_scalar<Cfg>(g.p[k]), where + " p" + std::to_string(k));
    dconf.add(r.confidence, as_scalar<Cfg>(g.confidence), where + " confidence");
    ++checked;
  }
  std::printf("regression %s: %d rows; p: %s; confidence: %s; %d exact ties, smallest other top-two margin %.3g, %d "
              "within 2 x tolerance\n",
              model_name.c_str(), checked, dp.summary("").c_str(), dconf.summary("").c_str(), exact_ties, min_margin,
              near_ties);
  INFO("first descriptor mismatch: " << dp.first);
  CHECK(dp.mismatches == 0);
  INFO("first confidence mismatch: " << dconf.first);
  CHECK(dconf.mismatches == 0);
}

// One plan golden of the model: <model>-<kind>.csv (kind "plans": the model's reward weight, as
// on the controller; "plans-w1": the paper's weight 1, so the sampled scores and their weights).
template <class Cfg>
void check_plans_against_golden(const std::string& model_name, const std::string& kind) {
  const std::string golden_path = fixtures() + "/golden/" + model_name + "-" + kind + ".csv";
  INFO("model " << model_name << ", golden " << golden_path);
  mf::port::ModelFile file;
  auto model = std::make_unique<mf::Model<Cfg>>();
  load_fixture_model<Cfg>(model_name, &file, model.get());
  mf::apps::PlanWorkspace<Cfg> w;
  REQUIRE(w.bind(*model));

  const mf::apps::DemoSet set = mf::apps::read_demos_csv(fixtures() + "/demos/test.csv", mf::apps::ReadOptions{false, 1});
  const std::vector<mf::apps::PlanRow> golden = mf::apps::parse_plan_csv(read_text(golden_path), golden_path);
  const auto demos = by_id(set);
  REQUIRE(golden.size() == set.demos.size());  // one plan per test demo

  Diffs dq(kPlanTolQ<Cfg>), dess(kPlanTolEss<Cfg>);
  int status_mismatches = 0, ok = 0;
  for (const auto& g : golden) {
    INFO("demo " << g.demo << " ratio " << g.ratio << " seed " << g.seed << " reward weight " << g.reward_weight);
    REQUIRE(demos.count(g.demo) == 1);
    REQUIRE(g.q.size() == static_cast<std::size_t>(Cfg::kSteps));
    const mf::apps::PlanRow r = mf::apps::plan_demo(w, *demos.at(g.demo), g.ratio, g.seed, g.reward_weight);
    CHECK(r.samples == g.samples);
    CHECK(r.predict_status == g.predict_status);
    CHECK(r.plan_status == g.plan_status);
    status_mismatches += (r.predict_status != g.predict_status || r.plan_status != g.plan_status) ? 1 : 0;
    ok += r.plan_status == "kOk" ? 1 : 0;
    dess.add(r.ess, as_scalar<Cfg>(g.ess), g.demo + " ESS");
    REQUIRE(r.q.size() == g.q.size());
    for (std::size_t t = 0; t < g.q.size(); ++t) {
      REQUIRE(r.q[t].size() == g.q[t].size());
      for (std::size_t j = 0; j < g.q[t].size(); ++j)
        dq.add(r.q[t][j], as_scalar<Cfg>(g.q[t][j]), g.demo + " step " + std::to_string(t) + " q" + std::to_string(j));
    }
  }
  std::printf("regression %s %s: %zu plans (%d kOk, %d status mismatches); q: %s; ESS: %s\n", model_name.c_str(),
              kind.c_str(), golden.size(), ok, status_mismatches, dq.summary(" rad").c_str(), dess.summary("").c_str());
  INFO("first q mismatch: " << dq.first);
  CHECK(dq.mismatches == 0);
  INFO("first ESS mismatch: " << dess.first);
  CHECK(dess.mismatches == 0);
}

}  // namespace

TEST_CASE("regression: Baxter sbc double fixture model reproduces the recognition goldens", "[regression]") {
  check_against_golden<mf::SbcDouble>("baxter-sbc-double");
}

TEST_CASE("regression: Baxter sbc float fixture model reproduces the recognition goldens", "[regression]") {
  check_against_golden<mf::SbcFloat>("baxter-sbc-float");
}

TEST_CASE("regression: Manipulator-X sbc double fixture model reproduces the recognition goldens", "[regression]") {
  check_against_golden<mf::SbcDouble>("manipulator-x-sbc-double");
}

TEST_CASE("regression: Manipulator-X sbc float fixture model reproduces the recognition goldens", "[regression]") {
  check_against_golden<mf::SbcFloat>("manipulator-x-sbc-float");
}

TEST_CASE("regression: Baxter sbc double fixture model reproduces the plan goldens", "[regression][plan]") {
  check_plans_against_golden<mf::SbcDouble>("baxter-sbc-double", "plans");
  check_plans_against_golden<mf::SbcDouble>("baxter-sbc-double", "plans-w1");
}

TEST_CASE("regression: Baxter sbc float fixture model reproduces the plan goldens", "[regression][plan]") {
  check_plans_against_golden<mf::SbcFloat>("baxter-sbc-float", "plans");
  check_plans_against_golden<mf::SbcFloat>("baxter-sbc-float", "plans-w1");
}

TEST_CASE("regression: Manipulator-X sbc double fixture model reproduces the plan goldens", "[regression][plan]") {
  check_plans_against_golden<mf::SbcDouble>("manipulator-x-sbc-double", "plans");
  check_plans_against_golden<mf::SbcDouble>("manipulator-x-sbc-double", "plans-w1");
}

TEST_CASE("regression: Manipulator-X sbc float fixture model reproduces the plan goldens", "[regression][plan]") {
  check_plans_against_golden<mf::SbcFloat>("manipulator-x-sbc-float", "plans");
  check_plans_against_golden<mf::SbcFloat>("manipulator-x-sbc-float", "plans-w1");
}

TEST_CASE("regression: four-mode training clusters the modes and recognizes them early", "[regression][train]") {
  using Cfg = mf::SbcDouble;
  const mf::apps::DemoSet train = mf::apps::read_demos_csv(fixtures() + "/demos/train.csv", mf::apps::ReadOptions{false, 2});
  const mf::apps::DemoSet test = mf::apps::read_demos_csv(fixtures() + "/demos/test.csv", mf::apps::ReadOptions{false, 1});
  REQUIRE(train.has_labels);
  REQUIRE(test.has_labels);

  mf::apps::TrainOptions opt;
  opt.clusters = 4;
  opt.planning = false;  // recognition only: faster, and planning does not change the clusters
  const mf::apps::Capacities caps = mf::apps::preset_capacities("sbc");
  const mf::apps::TrainResult r = mf::apps::train_model(train, opt, caps);
  std::printf("regression training: %zu demos, K = %zu, adjusted Rand index %.3f, purity %.3f\n", train.demos.size(),
              r.report.clusters.size(), r.report.ari, r.report.purity);
  CHECK(r.report.clusters.size() == 4);
  CHECK(r.report.ari >= 0.9);

  // Through the model file and the core, as on the controller.
  const std::vector<unsigned char> bytes = mf::apps::serialize_model(r.model, caps, 8);
  mf::test::AlignedBytes aligned(bytes);
  auto model = std::make_unique<mf::Model<Cfg>>();
  REQUIRE(mf::load_model<Cfg>(aligned.data(), aligned.size, model.get()) == mf::Status::kOk);
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  REQUIRE(rec->bind(*model) == mf::Status::kOk);

  std::vector<mf::apps::RecognitionRow> rows;
  for (const auto& d : test.demos)
    for (double ratio : mf::apps::default_ratios()) rows.push_back(mf::apps::recognize_demo(*rec, *model, d, ratio));
  const auto acc = mf::apps::accuracy_by_ratio(rows);
  std::printf("early recognition accuracy on %zu test demos:", test.demos.size());
  for (const auto& a : acc) {
    std::printf("  %.0f%%: %.3f", 100 * a.ratio, a.accuracy());
    if (a.undecided) std::printf(" (%d undecided)", a.undecided);
  }
  std::printf("\n");
  REQUIRE(acc.size() == 5);
  CHECK(acc[4].ratio == 1.0);
  CHECK(acc[4].accuracy() >= 0.9);  // whole demos
  CHECK(acc[3].accuracy() >= 0.8);  // 80% observed
}

TEST_CASE("recognition CSV: ids and labels with a comma or a quote are quoted and read back", "[regression][csv]") {
  mf::apps::RecognitionRow r;
  r.demo = "d,1";
  r.label = "center,handover \"x\"";
  r.ratio = 0.2;
  r.samples = 6;
  r.most_likely = 1;
  r.cluster_label = "left \"swipe\"";
  r.confidence = 0.75;
  r.p = {0.25, 0.75};
  const std::string row = mf::apps::format_recognition_row(r);
  CHECK(row == "\"d,1\",\"center,handover \"\"x\"\"\",0.2,6,1,\"left \"\"swipe\"\"\",0.75,0.25,0.75");
  const auto back =
      mf::apps::parse_recognition_csv(mf::apps::recognition_csv_header(2) + "\n" + row + "\n", "quoted.csv");
  REQUIRE(back.size() == 1);
  CHECK(back[0].demo == r.demo);
  CHECK(back[0].label == r.label);
  CHECK(back[0].cluster_label == r.cluster_label);
  CHECK(back[0].p == r.p);
  // Plain labels are written as they are (the goldens' bytes).
  r.demo = "d1";
  r.label = "center_handover";
  r.cluster_label = "center_handover";
  CHECK(mf::apps::format_recognition_row(r) == "d1,center_handover,0.2,6,1,center_handover,0.75,0.25,0.75");
}
