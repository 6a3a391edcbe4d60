// Regression against the fixtures (docs/fixtures.md).
//
// 1. Each default-preset fixture model (fixtures/models/baxter-sbc-{double,float}.mfm) is loaded
//    exactly as the controller loads it at boot (mf::port::load_model_file: mmap + the core's
//    validation), every test demo (fixtures/demos/test.csv) is replayed through the core's
//    streaming Recognizer at the golden observation ratios, and the results are compared with
//    fixtures/golden/<model>-recognition.csv: same observed sample count, same most likely
//    cluster (and its label), descriptor and confidence within kTol (absolute). Runs on every
//    target (native, aarch64 and armhf under qemu-user).
// 2. A model trained in-process from fixtures/demos/train.csv with K = 4 clusters the four modes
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

// Absolute tolerances on the descriptor p_k and the confidence (docs/fixtures.md, "Tolerances").
// Measured max |p - golden| with goldens made on x86-64 (test.csv, 200 rows):
//   double: x86-64 0, armhf 5e-15, aarch64 2e-13   (GCC contracts a * b + c into FMA there)
//   float:  x86-64 0, armhf 0,     aarch64 2.2e-4  (float hand positions of ~1 m carry 1e-7 m;
//           the first moving samples' velocities are differences of a few mm, so their
//           directions, and with few samples in the window the descriptor, move by 1e-4)
// 1e-9 (double) and 1e-3 (float) leave >= 4x room on every target. The double case catches
// any change of behaviour (perturbations move p by 1e-4 .. 1e-1); the float case catches changes
// of the float path (serialisation, float instantiation) of 1e-3 and more.
template <class Cfg>
constexpr double kTol = sizeof(typename Cfg::Scalar) == 8 ? 1e-9 : 1e-3;

// Top-two margin of a descriptor.
double margin(const std::vector<double>& p) {
  std::vector<double> s = p;
  std::sort(s.rbegin(), s.rend());
  return s.size() > 1 ? s[0] - s[1] : 1.0;
}

template <class Cfg>
void check_against_golden(const std::string& model_name) {
  const std::string model_path = fixtures() + "/models/" + model_name + ".mfm";
  const std::string golden_path = fixtures() + "/golden/" + model_name + "-recognition.csv";
  INFO("model " << model_path << ", golden " << golden_path);

  // Boot: map and validate as the controller does.
  mf::port::ModelFile file;
  auto model = std::make_unique<mf::Model<Cfg>>();
  std::string err;
  if (!mf::port::load_model_file<Cfg>(model_path, &file, model.get(), &err))
    FAIL(err << " (a changed model format needs new fixtures: toolchains/regenerate-fixtures.sh)");
  auto rec = std::make_unique<mf::Recognizer<Cfg>>();
  REQUIRE(rec->bind(*model) == mf::Status::kOk);

  const mf::apps::DemoSet set = mf::apps::read_demos_csv(fixtures() + "/demos/test.csv", mf::apps::ReadOptions{false, 1});
  const std::vector<mf::apps::RecognitionRow> golden = mf::apps::parse_recognition_csv(read_text(golden_path), golden_path);
  std::map<std::string, const mf::apps::Demo*> by_id;
  for (const auto& d : set.demos) by_id[d.id] = &d;

  // The goldens cover every test demo at every default ratio.
  const std::vector<double> ratios = mf::apps::default_ratios();
  REQUIRE(golden.size() == set.demos.size() * ratios.size());
  std::map<std::string, int> rows_per_demo;
  for (const auto& g : golden) ++rows_per_demo[g.demo];
  CHECK(rows_per_demo.size() == set.demos.size());

  const double tol = kTol<Cfg>;
  double max_dp = 0.0, max_dconf = 0.0, min_margin = 1.0;
  int checked = 0, near_ties = 0, exact_ties = 0;
  for (const auto& g : golden) {
    INFO("demo " << g.demo << " ratio " << g.ratio);
    REQUIRE(by_id.count(g.demo) == 1);
    REQUIRE(std::find(ratios.begin(), ratios.end(), g.ratio) != ratios.end());
    const mf::apps::Demo& d = *by_id[g.demo];
    const mf::apps::RecognitionRow r = mf::apps::recognize_demo(*rec, *model, d, g.ratio);
    CHECK(r.label == g.label);
    CHECK(r.samples == g.samples);
    REQUIRE(r.p.size() == g.p.size());
    const double m = margin(g.p);
    if (m > 0) min_margin = std::min(min_margin, m);
    if (m == 0) ++exact_ties;  // no evidence yet (e.g. only rest observed): uniform descriptor
    if (m > 2 * tol) {
      CHECK(r.most_likely == g.most_likely);
      CHECK(r.cluster_label == g.cluster_label);
    } else {
      // The golden's top two are within the tolerance: either may win on another target (an
      // exact tie is decided the same way everywhere: the first cluster).
      if (m > 0) ++near_ties;
      REQUIRE(r.most_likely >= 0);
      CHECK(std::fabs(g.p[static_cast<std::size_t>(r.most_likely)] - g.p[static_cast<std::size_t>(g.most_likely)]) <= 2 * tol);
    }
    for (std::size_t k = 0; k < r.p.size(); ++k) {
      CHECK(std::isfinite(r.p[k]));
      CHECK(std::fabs(r.p[k] - g.p[k]) <= tol);
      max_dp = std::max(max_dp, std::fabs(r.p[k] - g.p[k]));
    }
    CHECK(std::fabs(r.confidence - g.confidence) <= tol);
    max_dconf = std::max(max_dconf, std::fabs(r.confidence - g.confidence));
    ++checked;
  }
  std::printf("regression %s: %d rows, max |dp| %.3g, max |dconfidence| %.3g (tolerance %g); %d exact ties, smallest "
              "other top-two margin %.3g, %d within 2 x tolerance\n",
              model_name.c_str(), checked, max_dp, max_dconf, tol, exact_ties, min_margin, near_ties);
}

}  // namespace

TEST_CASE("regression: sbc double fixture model reproduces the goldens", "[regression]") {
  check_against_golden<mf::SbcDouble>("baxter-sbc-double");
}

TEST_CASE("regression: sbc float fixture model reproduces the goldens", "[regression]") {
  check_against_golden<mf::SbcFloat>("baxter-sbc-float");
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
