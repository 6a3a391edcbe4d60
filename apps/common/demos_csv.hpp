// The demonstrations CSV format (docs/data-format.md), read and written by every desktop tool.
//
// Long format, one file holding many demos: header `demo,label,t,hx,hy,hz,rx,ry,rz` in any column
// order; `label` optional; extra columns ignored; rows of one demo contiguous with t strictly
// increasing. Apps only: allocates and throws mf::apps::DataError with file, line, column and what
// was expected.
#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/error.hpp"

namespace mf::apps {

struct Demo {
  std::string id;
  std::string label;                  ///< empty when the file has no label column
  std::vector<double> t;              ///< seconds, strictly increasing
  std::vector<Eigen::Vector3d> h;     ///< human hand position (m)
  std::vector<Eigen::Vector3d> r;     ///< robot / partner end-effector position (m); empty if absent
  double duration() const { return t.empty() ? 0.0 : t.back() - t.front(); }
};

struct DemoSet {
  std::vector<Demo> demos;
  bool has_labels = false;
  bool has_robot = false;
  std::string path;
};

struct ReadOptions {
  bool require_robot = true;  ///< rx,ry,rz columns must exist
  std::size_t min_samples = 2;
};

/// Splits one CSV line into fields; double-quoted fields with "" escapes. columns (optional):
/// each field's 1-based start column. Throws DataError naming path:line:column on an
/// unterminated quoted field.
std::vector<std::string> split_csv_line(const std::string& line, const std::string& path = "<line>",
                                        std::size_t lineno = 0, std::vector<std::size_t>* columns = nullptr);
/// A text field for any CSV the tools write (RFC 4180): as it is, unless it holds a comma, a
/// double quote, CR or LF; then in double quotes with each quote doubled. split_csv_line reads
/// it back to the same text (but for CR / LF: the readers take one line per row, so no field
/// they return holds one). Every id and label a tool writes to a CSV goes through this.
std::string csv_field(const std::string& v);
/// Reads a demonstrations CSV. Throws DataError naming file:line:column and the problem.
DemoSet read_demos_csv(const std::string& path, const ReadOptions& opt = {});
/// Parses CSV text (path used in messages only).
DemoSet parse_demos_csv(const std::string& text, const std::string& path, const ReadOptions& opt = {});
/// Writes demos in the canonical column order with 9 significant digits (%.9g): the label
/// column only if some demo has a label, rx,ry,rz only if the demos have robot samples (all or
/// none; mixed throws DataError); ids and labels with a comma or quote are quoted.
void write_demos_csv(const std::string& path, const std::vector<Demo>& demos);
std::string format_demos_csv(const std::vector<Demo>& demos);

/// Most grid samples one demo may be resampled to (28 h at 10 Hz): one stamp far off (t = 1e300)
/// would otherwise make resampling run and grow without bound.
constexpr double kMaxResampledSamples = 1e6;
/// Throws DataError naming the file and demo when d resampled at step dt over [t0, t1] would
/// exceed kMaxResampledSamples.
void check_resample_span(const std::string& path, const Demo& d, double t0, double t1, double dt);

}  // namespace mf::apps
