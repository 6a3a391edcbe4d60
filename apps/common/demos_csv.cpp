#include "demos_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "atomic_file.hpp"
#include "bounded_read.hpp"
#include "text.hpp"

namespace mf::apps {
namespace {

std::string where(const std::string& path, std::size_t line, std::size_t col) {
  std::string s = path + ":" + std::to_string(line);
  if (col) s += ":" + std::to_string(col);
  return s;
}

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

double parse_number(const std::string& field, const std::string& name, const std::string& path, std::size_t line,
                    std::size_t col) {
  std::string f = trim(field);
  if (f.empty()) throw DataError(where(path, line, col) + ": column '" + name + "' is empty, expected a number");
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(f.c_str(), &end);
  if (end == f.c_str() || *end != '\0')
    throw DataError(where(path, line, col) + ": column '" + name + "' is '" + f + "', expected a number");
  if (!std::isfinite(v))
    throw DataError(where(path, line, col) + ": column '" + name + "' is '" + f + "', expected a finite number");
  return v;
}

}  // namespace

std::vector<std::string> split_csv_line(const std::string& line, const std::string& path, std::size_t lineno,
                                        std::vector<std::size_t>* columns) {
  std::vector<std::string> out;
  std::vector<std::size_t> scratch;
  std::vector<std::size_t>& cols = columns ? *columns : scratch;
  cols.clear();
  std::string cur;
  bool quoted = false;
  std::size_t start = 1;
  for (std::size_t i = 0; i < line.size(); ++i) {
    char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cols.push_back(start);
      cur.clear();
      start = i + 2;
    } else {
      cur += c;
    }
  }
  if (quoted) throw DataError(where(path, lineno, start) + ": unterminated quoted field");
  out.push_back(cur);
  cols.push_back(start);
  return out;
}


DemoSet parse_demos_csv(const std::string& text, const std::string& path, const ReadOptions& opt) {
  DemoSet set;
  set.path = path;
  std::istringstream in(text);
  std::string line;
  std::size_t lineno = 0;
  std::vector<std::size_t> cols;
  // Header: first non-blank line.
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++lineno;
    if (trim(line).empty()) continue;
    if (lineno == 1 && line.size() >= 3 && static_cast<unsigned char>(line[0]) == 0xEF) line = line.substr(3);  // BOM
    header = split_csv_line(line, path, lineno, &cols);
    break;
  }
  if (header.empty()) throw DataError(path + ": file is empty, expected a header line 'demo,label,t,hx,hy,hz,rx,ry,rz'");
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < header.size(); ++i) {
    std::string name = trim(header[i]);
    if (index.count(name)) throw DataError(where(path, lineno, cols[i]) + ": header repeats column '" + name + "'");
    index[name] = i;
  }
  auto col_of = [&](const char* name, bool required) -> long {
    auto it = index.find(name);
    if (it == index.end()) {
      if (required)
        throw DataError(where(path, lineno, 0) + ": header has no column '" + name +
                        "' (expected demo,label,t,hx,hy,hz,rx,ry,rz; label optional)");
      return -1;
    }
    return static_cast<long>(it->second);
  };
  const long c_demo = col_of("demo", true), c_label = col_of("label", false), c_t = col_of("t", true);
  const long c_h[3] = {col_of("hx", true), col_of("hy", true), col_of("hz", true)};
  long c_r[3] = {-1, -1, -1};
  bool any_r = index.count("rx") || index.count("ry") || index.count("rz");
  if (opt.require_robot || any_r)
    for (int k = 0; k < 3; ++k) c_r[k] = col_of(k == 0 ? "rx" : k == 1 ? "ry" : "rz", true);
  set.has_labels = c_label >= 0;
  set.has_robot = c_r[0] >= 0;

  std::map<std::string, std::size_t> seen;  // demo id -> index in set.demos
  std::vector<std::size_t> first_line;
  while (std::getline(in, line)) {
    ++lineno;
    if (trim(line).empty()) continue;
    std::vector<std::string> f = split_csv_line(line, path, lineno, &cols);
    if (f.size() != header.size())
      throw DataError(where(path, lineno, 0) + ": row has " + std::to_string(f.size()) + " fields, expected " +
                      std::to_string(header.size()) + " (as many as the header)");
    auto field = [&](long c) { return f[static_cast<std::size_t>(c)]; };
    auto colno = [&](long c) { return cols[static_cast<std::size_t>(c)]; };
    std::string id = trim(field(c_demo));
    if (id.empty()) throw DataError(where(path, lineno, colno(c_demo)) + ": column 'demo' is empty, expected an id");
    if (set.demos.empty() || set.demos.back().id != id) {
      auto it = seen.find(id);
      if (it != seen.end())
        throw DataError(where(path, lineno, colno(c_demo)) + ": demo '" + id + "' continues here after other demos (first row at line " +
                        std::to_string(first_line[it->second]) + "); rows of one demo must be contiguous");
      seen[id] = set.demos.size();
      first_line.push_back(lineno);
      Demo d;
      d.id = id;
      if (c_label >= 0) d.label = trim(field(c_label));
      set.demos.push_back(std::move(d));
    }
    Demo& d = set.demos.back();
    if (c_label >= 0 && trim(field(c_label)) != d.label)
      throw DataError(where(path, lineno, colno(c_label)) + ": demo '" + id + "' changes label from '" + d.label + "' to '" +
                      trim(field(c_label)) + "'");
    double t = parse_number(field(c_t), "t", path, lineno, colno(c_t));
    if (!d.t.empty() && !(t > d.t.back()))
      throw DataError(where(path, lineno, colno(c_t)) + ": t = " + trim(field(c_t)) + " in demo '" + id +
                      "' is not after the previous sample (expected strictly increasing time)");
    Eigen::Vector3d h, r;
    static const char* hn[3] = {"hx", "hy", "hz"};
    static const char* rn[3] = {"rx", "ry", "rz"};
    for (int k = 0; k < 3; ++k) h[k] = parse_number(field(c_h[k]), hn[k], path, lineno, colno(c_h[k]));
    d.t.push_back(t);
    d.h.push_back(h);
    if (set.has_robot) {
      for (int k = 0; k < 3; ++k) r[k] = parse_number(field(c_r[k]), rn[k], path, lineno, colno(c_r[k]));
      d.r.push_back(r);
    }
  }
  if (set.demos.empty()) throw DataError(path + ": no data rows after the header");
  for (std::size_t i = 0; i < set.demos.size(); ++i)
    if (set.demos[i].t.size() < opt.min_samples)
      throw DataError(where(path, first_line[i], 0) + ": demo '" + set.demos[i].id + "' has " +
                      std::to_string(set.demos[i].t.size()) + " samples, expected at least " +
                      std::to_string(opt.min_samples));
  return set;
}

DemoSet read_demos_csv(const std::string& path, const ReadOptions& opt) {
  std::string text, error;
  if (!read_bounded(path, kMaxCsvBytes, &text, &error)) throw DataError(error + " (demonstrations file)");
  return parse_demos_csv(text, path, opt);
}

std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string format_demos_csv(const std::vector<Demo>& demos) {
  bool labels = false, robot = !demos.empty();
  for (const Demo& d : demos) {
    labels = labels || !d.label.empty();
    robot = robot && !d.r.empty();
  }
  for (const Demo& d : demos)
    if (!d.r.empty() && !robot)
      throw DataError("demo '" + d.id + "' has robot samples but others have none: cannot write one file");
  std::string out = std::string("demo,") + (labels ? "label," : "") + "t,hx,hy,hz" + (robot ? ",rx,ry,rz" : "") + "\n";
  char buf[512];
  for (const Demo& d : demos) {
    const std::string head = csv_field(d.id) + (labels ? "," + csv_field(d.label) : std::string());
    for (std::size_t i = 0; i < d.t.size(); ++i) {
      int n = std::snprintf(buf, sizeof buf, ",%.9g,%.9g,%.9g,%.9g", d.t[i], d.h[i].x(), d.h[i].y(), d.h[i].z());
      if (robot)
        n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), ",%.9g,%.9g,%.9g", d.r[i].x(), d.r[i].y(),
                           d.r[i].z());
      out += head;
      out += buf;
      out += '\n';
    }
  }
  return out;
}

void write_demos_csv(const std::string& path, const std::vector<Demo>& demos) {
  const std::string text = format_demos_csv(demos);
  const std::string err = write_file_atomic(path, text.data(), text.size());
  if (!err.empty()) throw DataError(err);
}

void check_resample_span(const std::string& path, const Demo& d, double t0, double t1, double dt) {
  const double n = (t1 - t0) / dt;
  if (!(n <= kMaxResampledSamples))
    throw DataError(path + ": demo '" + d.id + "' spans " + fmt("%.6g", t1 - t0) + " s: " + fmt("%.3g", n) +
                    " samples at " + fmt("%g", 1.0 / dt) + " Hz, more than " + fmt("%.0f", kMaxResampledSamples) +
                    " (a stamp far off?)");
}

}  // namespace mf::apps
