// Early recognition of recorded demonstrations with the core's streaming Recognizer: the part of
// `motionflow recognize` that the regression test (tests/regression) shares, so both feed a
// demo the same way and read / write the same golden CSV (docs/fixtures.md).
//
// Recognising a demo at observation ratio r: reset the recognizer, push the first
// observed_samples(r, n) raw samples (n = the demo's sample count) with their recorded times,
// read the descriptor, the most likely cluster and its confidence. Nothing else (no smoothing,
// no resampling here: the recognizer resamples onto the model grid itself, as on the controller).
//
// Golden / output CSV, one row per (demo, ratio), numbers that are results printed with %.17g
// (they read back to the same bits):
//   demo,label,ratio,samples,most_likely,cluster_label,confidence,p0,...,p{K-1}
// demo, label and cluster_label are quoted as RFC 4180 says when they hold a comma or a quote
// (csv_field); parse_recognition_csv reads them back.
// Header only; desktop and test code (allocates, throws DataError).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"
#include "motionflow/recognizer.hpp"
#include "motionflow/status.hpp"

namespace mf::apps {

/// Observation ratios of the goldens and the default of `motionflow recognize`.
inline std::vector<double> default_ratios() { return {0.2, 0.4, 0.6, 0.8, 1.0}; }

/// Raw samples observed at `ratio` of a demo with n samples: ceil(ratio * n), in [1, n]. A product
/// that is an integer up to rounding (0.6 * 35 = 21.000000000000004) counts as that integer.
inline int observed_samples(double ratio, std::size_t n) {
  if (n == 0) return 0;
  const double x = ratio * static_cast<double>(n);
  double c = std::ceil(x - 1e-9 * static_cast<double>(n));
  if (c < 1) c = 1;
  if (c > static_cast<double>(n)) c = static_cast<double>(n);
  return static_cast<int>(c);
}

struct RecognitionRow {
  std::string demo, label;
  double ratio = 0;
  int samples = 0;
  int most_likely = -1;
  std::string cluster_label;
  double confidence = 0;
  std::vector<double> p;  ///< descriptor, one value per model cluster
};

/// Resets `rec` (bound to a model) and pushes the first `count` samples of `d`. Throws DataError
/// if the recognizer rejects a sample.
template <class Cfg>
void push_prefix(Recognizer<Cfg>& rec, const Demo& d, int count) {
  rec.reset();
  for (int i = 0; i < count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Status s = rec.push_vec(d.t[k], d.h[k]);
    if (s != Status::kOk)
      throw DataError("demo " + d.id + ": sample " + std::to_string(i) + " rejected by the recognizer: " + status_name(s));
  }
}

/// One row: pushes the demo up to `ratio` and reads the recognizer's results.
template <class Cfg>
RecognitionRow recognize_demo(Recognizer<Cfg>& rec, const Model<Cfg>& model, const Demo& d, double ratio) {
  RecognitionRow r;
  r.demo = d.id;
  r.label = d.label;
  r.ratio = ratio;
  r.samples = observed_samples(ratio, d.t.size());
  push_prefix(rec, d, r.samples);
  r.most_likely = rec.most_likely();
  r.cluster_label = model.cluster_label(r.most_likely);
  r.confidence = static_cast<double>(rec.confidence());
  const auto* p = rec.descriptor();
  for (int k = 0; k < rec.clusters(); ++k) r.p.push_back(static_cast<double>(p[k]));
  return r;
}

/// A golden CSV header: the fixed columns, then prefix0 .. prefix{n-1}.
inline std::string numbered_header(std::string fixed, const char* prefix, int n) {
  for (int k = 0; k < n; ++k) fixed += "," + std::string(prefix) + std::to_string(k);
  return fixed;
}

inline std::string recognition_csv_header(int clusters) {
  return numbered_header("demo,label,ratio,samples,most_likely,cluster_label,confidence", "p", clusters);
}

inline std::string format_recognition_row(const RecognitionRow& r) {
  char buf[64];
  std::string s = csv_field(r.demo) + "," + csv_field(r.label) + ",";
  std::snprintf(buf, sizeof buf, "%.6g", r.ratio);  // an input: printed as given
  s += buf;
  s += "," + std::to_string(r.samples) + "," + std::to_string(r.most_likely) + "," + csv_field(r.cluster_label);
  std::snprintf(buf, sizeof buf, ",%.17g", r.confidence);
  s += buf;
  for (double v : r.p) {
    std::snprintf(buf, sizeof buf, ",%.17g", v);
    s += buf;
  }
  return s;
}

/// A number field of a golden CSV (strtod: a %.17g / %.9g field reads back to its bits). Throws
/// DataError "path:line: not a number: 'f'" for anything else (empty, trailing text, out of range).
inline double golden_number(const std::string& f, const std::string& path, int lineno) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(f.c_str(), &end);
  if (f.empty() || end != f.c_str() + f.size() || errno == ERANGE)
    throw DataError(path + ":" + std::to_string(lineno) + ": not a number: '" + f + "'");
  return v;
}

/// Calls f(lineno, line, fields) for every non-empty line of a golden CSV (header included; a
/// trailing CR dropped; fields split as RFC 4180 says, DataError naming path:line otherwise).
template <class F>
void for_each_golden_line(const std::string& text, const std::string& path, F&& f) {
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    f(lineno, line, split_csv_line(line, path, static_cast<std::size_t>(lineno)));
  }
}

/// Parses a recognition CSV as written by format_recognition_row (header first). Throws DataError
/// naming path:line.
inline std::vector<RecognitionRow> parse_recognition_csv(const std::string& text, const std::string& path) {
  std::vector<RecognitionRow> rows;
  int clusters = -1;
  for_each_golden_line(text, path, [&](int lineno, const std::string& line, const std::vector<std::string>& f) {
    auto fail = [&](const std::string& what) { throw DataError(path + ":" + std::to_string(lineno) + ": " + what); };
    auto num = [&](const std::string& v) { return golden_number(v, path, lineno); };
    if (clusters < 0) {
      if (f.size() < 8 || f[0] != "demo" || f[6] != "confidence") fail("expected the header " + recognition_csv_header(1) + ",...");
      clusters = static_cast<int>(f.size()) - 7;
      if (line != recognition_csv_header(clusters)) fail("expected the header " + recognition_csv_header(clusters));
      return;
    }
    if (static_cast<int>(f.size()) != 7 + clusters) fail("expected " + std::to_string(7 + clusters) + " fields");
    RecognitionRow r;
    r.demo = f[0];
    r.label = f[1];
    r.ratio = num(f[2]);
    r.samples = static_cast<int>(num(f[3]));
    r.most_likely = static_cast<int>(num(f[4]));
    r.cluster_label = f[5];
    r.confidence = num(f[6]);
    for (int k = 0; k < clusters; ++k) r.p.push_back(num(f[static_cast<std::size_t>(7 + k)]));
    rows.push_back(std::move(r));
  });
  if (clusters < 0) throw DataError(path + ": empty file (no header)");
  return rows;
}

struct RatioAccuracy {
  double ratio = 0;
  int demos = 0;
  int correct = 0;               ///< most likely cluster's label == demo label
  int undecided = 0;             ///< the top two clusters tie exactly (no evidence yet, e.g. only rest)
  double mean_confidence = 0;
  double accuracy() const { return demos > 0 ? static_cast<double>(correct) / demos : 0.0; }
};

/// Accuracy per ratio over rows (ratios in first-seen order).
inline std::vector<RatioAccuracy> accuracy_by_ratio(const std::vector<RecognitionRow>& rows) {
  std::vector<RatioAccuracy> acc;
  for (const RecognitionRow& r : rows) {
    std::size_t i = 0;
    while (i < acc.size() && acc[i].ratio != r.ratio) ++i;
    if (i == acc.size()) {
      acc.emplace_back();
      acc.back().ratio = r.ratio;
    }
    ++acc[i].demos;
    acc[i].correct += (!r.label.empty() && r.label == r.cluster_label) ? 1 : 0;
    int at_max = 0;
    for (double v : r.p) at_max += (r.most_likely >= 0 && v == r.p[static_cast<std::size_t>(r.most_likely)]) ? 1 : 0;
    acc[i].undecided += at_max > 1 ? 1 : 0;
    acc[i].mean_confidence += r.confidence;
  }
  for (RatioAccuracy& a : acc)
    if (a.demos > 0) a.mean_confidence /= a.demos;
  return acc;
}

}  // namespace mf::apps
