// `motionflow recognize MODEL DEMOS.csv [--ratios 0.2,0.4,0.6,0.8,1.0] [-o OUT.csv]`: early
// recognition of every demo at every observation ratio with the core's streaming Recognizer, the
// model loaded exactly as the controller loads it (mf::port::load_model_file: mmap + core
// validation). Writes one CSV row per (demo, ratio) (format in recognize/early_recognition.hpp; the goldens
// under fixtures/golden/ are its output) and prints the accuracy per ratio.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/command.hpp"
#include "common/demos_csv.hpp"
#include "common/model_io.hpp"
#include "motionflow/config.hpp"
#include "motionflow/model_format.hpp"
#include "motionflow/port/model_file.hpp"
#include "motionflow/recognizer.hpp"
#include "recognize/early_recognition.hpp"
#include "recognize/model_config.hpp"

namespace mf::apps {
namespace {

constexpr const char* kCommand = "recognize";  // its refusals: "motionflow recognize: error: ...", exit 2

struct RecognizeArgs {
  std::string model, demos, out;
  std::vector<double> ratios = default_ratios();
  bool quiet = false;
};

template <class Cfg>
std::vector<RecognitionRow> run_model(const RecognizeArgs& a, const DemoSet& set, const char* preset) {
  port::ModelFile file;
  auto model = std::make_unique<Model<Cfg>>();
  std::string err;
  if (!port::load_model_file<Cfg>(a.model, &file, model.get(), &err)) throw Error(err, 2, kCommand);
  auto rec = std::make_unique<Recognizer<Cfg>>();
  if (rec->bind(*model) != Status::kOk) throw Error("cannot bind the model", 2, kCommand);
  if (!a.quiet)
    std::fprintf(stderr, "motionflow recognize: %s (preset %s, %s, %d clusters, %d training demos, id %016llx), %zu demos\n",
                 a.model.c_str(), preset, sizeof(typename Cfg::Scalar) == 8 ? "double" : "float", model->num_clusters,
                 model->num_demos, static_cast<unsigned long long>(model->id), set.demos.size());
  std::vector<RecognitionRow> rows;
  for (const Demo& d : set.demos)
    for (double r : a.ratios) rows.push_back(recognize_demo(*rec, *model, d, r));
  return rows;
}

void run(const RecognizeArgs& a) {
  for (double r : a.ratios)
    if (!(r > 0.0 && r <= 1.0)) throw Error("--ratios: every ratio must be in (0, 1], got " + std::to_string(r), 2, kCommand);
  if (a.ratios.empty()) throw Error("--ratios: give at least one ratio", 2, kCommand);
  const DemoSet set = read_demos_csv(a.demos, ReadOptions{false, 1});
  std::vector<RecognitionRow> rows;
  int clusters = 0;
  with_model_file_config(a.model, [&](auto cfg, const char* preset) { rows = run_model<decltype(cfg)>(a, set, preset); });
  if (!rows.empty()) clusters = static_cast<int>(rows.front().p.size());

  std::string csv = recognition_csv_header(clusters) + "\n";
  for (const RecognitionRow& r : rows) csv += format_recognition_row(r) + "\n";
  if (a.out.empty()) {
    std::fputs(csv.c_str(), stdout);
  } else {
    write_file(a.out, std::vector<unsigned char>(csv.begin(), csv.end()));
  }
  if (a.quiet) return;
  // The summary goes to stdout only when the rows went to a file.
  FILE* term = a.out.empty() ? stderr : stdout;
  if (!a.out.empty()) std::fprintf(term, "wrote %s: %zu rows\n", a.out.c_str(), rows.size());
  if (!set.has_labels) {
    std::fprintf(term, "no label column in %s: no accuracy\n", a.demos.c_str());
    return;
  }
  std::fprintf(term, "early recognition (most likely cluster's label == demo label):\n");
  for (const RatioAccuracy& acc : accuracy_by_ratio(rows))
    std::fprintf(term, "  ratio %4.2f: accuracy %.3f (%d/%d), mean confidence %.3f%s\n", acc.ratio, acc.accuracy(),
                 acc.correct, acc.demos, acc.mean_confidence,
                 acc.undecided ? (", " + std::to_string(acc.undecided) + " undecided (tied descriptor, first cluster counted)").c_str()
                               : "");
}

}  // namespace

bool model_file_preset(const std::string& path, std::string* preset, int* scalar_bytes) {
  port::ModelFile f;  // regular files only; the loader reports why another one is refused
  std::string ignored;
  if (!f.open(path, &ignored) || f.size() < format::kHeaderSize) return false;
  return header_preset(std::vector<unsigned char>(f.data(), f.data() + format::kHeaderSize), preset, scalar_bytes);
}

void register_recognize_command(CLI::App& app) {
  auto a = std::make_shared<RecognizeArgs>();
  CLI::App* c = app.add_subcommand(
      "recognize", "Early recognition of every demo at observation ratios with the controller's recognizer");
  c->add_option("model", a->model, "Model file (loaded as the controller loads it)")->required();
  c->add_option("demos", a->demos, "Demonstrations CSV (demo,label,t,hx,hy,hz,...)")->required();
  c->add_option("--ratios", a->ratios, "Observation ratios in (0, 1], comma separated")
      ->delimiter(',')
      ->capture_default_str();
  c->add_option("-o,--output", a->out, "CSV to write (default: standard output)");
  c->add_flag("-q,--quiet", a->quiet, "No summary");
  c->callback([a] { run(*a); });
}

}  // namespace mf::apps
