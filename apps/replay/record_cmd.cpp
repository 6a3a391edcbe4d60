// `motionflow record`: subscribes to motionflow-node's intentions, plans and status over DDS and
// writes them to CSV files (docs/node.md): DIR/intentions.csv, DIR/plans.csv, DIR/status.csv.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/command.hpp"
#include "motionflow/config.hpp"
#include "motionflow/dds/dds.hpp"
#include "motionflow/model.hpp"
#include "motionflow/port/clock.hpp"
#include "motionflow/port/model_file.hpp"
#include "motionflow/port/stop_signal.hpp"

namespace mfd = mf::dds;

namespace mf::apps {
namespace {

// Takes every sample the reader holds, skips (and counts) those that fail validate(), and hands
// each valid one to write(message, receipt time).
template <class Reader, class Write>
void drain(Reader& r, std::size_t& invalid, Write&& write) {
  for (;;) {
    if (!r.take().ok() || r.count() == 0) return;
    const double recv = mf::port::realtime_s();
    for (std::size_t i = 0; i < r.count(); ++i) {
      if (!mf::dds::validate(r[i]).ok()) {
        ++invalid;
        continue;
      }
      write(r[i], recv);
    }
    if (r.count() < r.capacity()) return;
  }
}

struct RecordArgs {
  std::string out;
  double duration_s = 0;
  int domain = 0;
  std::string ns;
  std::string intention_topic, plan_topic, status_topic;
  std::string model;
  double flush_s = 0.1;
  bool loopback = false;
  std::string security;  // --security DIR ("" = none)
};

std::string dds_topic_name(const std::string& v, const char* what) {
  std::string out;
  const mfd::Result r = mfd::dds_topic_name(v, &out);
  if (!r.ok()) throw Error(std::string(what) + " '" + v + "': " + r.message());
  return out;
}

// Cluster labels and id of a model file (any scalar of the sbc preset).
struct ModelInfo {
  std::vector<std::string> labels;
  std::string id;
};

ModelInfo load_info(const std::string& path) {
  mf::port::ModelFile f;
  std::string err;
  ModelInfo info;
  const bool ok = mf::port::with_sbc_model_file(
      path, &f,
      [&](const auto& m) {
        for (int k = 0; k < m.num_clusters; ++k) info.labels.emplace_back(m.cluster_label(k));
        char id[17];
        std::snprintf(id, sizeof id, "%016llx", static_cast<unsigned long long>(m.id));
        info.id = id;
      },
      &err);
  if (!ok) throw Error(err);
  return info;
}

std::FILE* open_csv(const std::filesystem::path& p) {
  std::string err;
  std::FILE* f = open_stream_output(p.string(), &err);
  if (!f) throw Error(err);
  return f;
}

void csv_string(std::FILE* f, const char* s) {
  std::fputc('"', f);
  for (; s && *s; ++s) {
    if (*s == '"') std::fputc('"', f);
    std::fputc(*s, f);
  }
  std::fputc('"', f);
}

void run(const RecordArgs& a) {
  ModelInfo info;
  if (!a.model.empty()) info = load_info(a.model);
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw Error("cannot create --out " + a.out + ": " + ec.message());
  // Every name checked before any is opened (and before DDS starts): a refused one leaves the
  // others as they were.
  for (const char* name : {"intentions.csv", "plans.csv", "status.csv"})
    if (const std::string err = output_target_error((std::filesystem::path(a.out) / name).string()); !err.empty()) throw Error(err);

  mfd::Result ns_status;
  mfd::TopicNames topics = mfd::TopicNames::in_namespace(a.ns.c_str(), &ns_status);
  if (!ns_status.ok()) throw Error("--namespace '" + a.ns + "': " + ns_status.message());
  if (!a.intention_topic.empty()) topics.intention = dds_topic_name(a.intention_topic, "--intention-topic");
  if (!a.plan_topic.empty()) topics.plan = dds_topic_name(a.plan_topic, "--plan-topic");
  if (!a.status_topic.empty()) topics.status = dds_topic_name(a.status_topic, "--status-topic");

  mfd::Participant p;  // CYCLONEDDS_URI kept, then loopback, then the secure profile
  std::string dds_error, dds_warnings;
  const int dds_code = mfd::open_tool_participant(a.domain, a.loopback, a.security.c_str(), &p, &dds_error, &dds_warnings);
  std::fputs(mf::dds::warning_lines("motionflow record", dds_warnings).c_str(), stderr);
  if (dds_code) throw Error(dds_error, dds_code);
  // Deep histories: the recorder must not lose what the node sends while it writes files.
  mfd::Reader<mfd::msg::Intention> ri(p, topics.intention.c_str(), mfd::QosProfile::reliable_latest(1000), 64);
  mfd::Reader<mfd::msg::JointTrajectory> rp(p, topics.plan.c_str(), mfd::QosProfile::reliable_latest(100), 8);
  mfd::QosProfile sq = mfd::status_qos();
  sq.depth = 64;
  mfd::Reader<mfd::msg::NodeStatus> rs(p, topics.status.c_str(), sq, 16);
  if (!ri) throw Error("intention reader: " + std::string(ri.status().message()), 3);
  if (!rp) throw Error("plan reader: " + std::string(rp.status().message()), 3);
  if (!rs) throw Error("status reader: " + std::string(rs.status().message()), 3);
  mfd::WaitSet ws;
  if (!ws.attach(ri, 1).ok() || !ws.attach(rp, 2).ok() || !ws.attach(rs, 3).ok()) throw Error("waitset attach failed", 3);

  const std::filesystem::path dir(a.out);
  std::FILE* fi = open_csv(dir / "intentions.csv");
  std::FILE* fp = open_csv(dir / "plans.csv");
  std::FILE* fs = open_csv(dir / "status.csv");
  bool intention_header = false, plan_header = false;
  std::fprintf(fs,
               "recv_time,stamp,state,state_name,model_id,samples_received,rejected_samples,dropped_samples,"
               "deadline_misses,intentions_published,plans_published,stats_window,last_recognise_us,"
               "median_recognise_us,p99_recognise_us,max_recognise_us,last_plan_us,median_plan_us,p99_plan_us,"
               "max_plan_us,message\n");
  std::fflush(fs);

  mf::port::install_stop_signals();

  std::printf("motionflow record: recording '%s', '%s', '%s' (domain %d) into %s\n", topics.intention.c_str(),
              topics.plan.c_str(), topics.status.c_str(), a.domain, a.out.c_str());
  std::fflush(stdout);

  std::size_t n_int = 0, n_plan = 0, n_status = 0, n_invalid = 0;
  bool warned_id = false;
  const std::int64_t t_begin = mf::port::monotonic_ns();
  const std::int64_t t_end = a.duration_s > 0 ? t_begin + static_cast<std::int64_t>(a.duration_s * 1e9) : 0;
  std::int64_t next_flush = t_begin;
  char st[48];
  while (!mf::port::stop_requested()) {
    std::intptr_t tok[4];
    std::size_t n = 0;
    (void)ws.wait(50'000'000, tok, 4, n);
    // Intentions.
    drain(ri, n_invalid, [&](const mfd::msg::Intention& m, double recv) {
      const std::uint32_t K = m.probabilities_._length;
      if (!intention_header) {
        std::fprintf(fi,
                     "recv_time,stamp,sequence,sample_count,most_likely,label,confidence,goal_valid,goal_x,goal_y,"
                     "goal_z,model_id");
        for (std::uint32_t k = 0; k < K; ++k) std::fprintf(fi, ",p%u", k);  // as many as each row has
        std::fputc('\n', fi);
        intention_header = true;
      }
      if (!warned_id && !info.id.empty() && info.id != m.model_id_) {
        std::fprintf(stderr, "motionflow record: warning: intentions come from model %s, --model is %s\n",
                     m.model_id_, info.id.c_str());
        warned_id = true;
      }
      const char* label = "";
      if (m.most_likely_ >= 0 && static_cast<std::size_t>(m.most_likely_) < info.labels.size())
        label = info.labels[static_cast<std::size_t>(m.most_likely_)].c_str();
      mfd::format_time(m.header_.stamp_, st, sizeof st);
      std::fprintf(fi, "%.6f,%s,%u,%u,%d,%s,%.6f,%d,%.6f,%.6f,%.6f,%s", recv, st, m.sequence_number_,
                   m.sample_count_, m.most_likely_, label, m.confidence_, m.goal_valid_ ? 1 : 0, m.goal_.x_, m.goal_.y_,
                   m.goal_.z_, m.model_id_);
      for (std::uint32_t k = 0; k < K; ++k) std::fprintf(fi, ",%.6g", m.probabilities_._buffer[k]);
      std::fputc('\n', fi);
      ++n_int;
    });
    // Plans: one row per point.
    drain(rp, n_invalid, [&](const mfd::msg::JointTrajectory& m, double recv) {
      const std::uint32_t J = m.joint_names_._length;
      if (!plan_header) {
        std::fprintf(fp, "recv_time,stamp,plan,point,time_from_start");
        for (std::uint32_t j = 0; j < J; ++j) std::fprintf(fp, ",q%u", j);
        std::fputc('\n', fp);
        std::fprintf(fp, "# joints:");
        for (std::uint32_t j = 0; j < J; ++j) std::fprintf(fp, " %s", m.joint_names_._buffer[j]);
        std::fprintf(fp, "; frame_id: %s\n", m.header_.frame_id_);
        plan_header = true;
      }
      mfd::format_time(m.header_.stamp_, st, sizeof st);
      for (std::uint32_t k = 0; k < m.points_._length; ++k) {
        const mfd::msg::JointTrajectoryPoint& pt = m.points_._buffer[k];
        std::fprintf(fp, "%.6f,%s,%zu,%u,%.6f", recv, st, n_plan, k, mfd::to_seconds(pt.time_from_start_));
        for (std::uint32_t j = 0; j < pt.positions_._length; ++j) std::fprintf(fp, ",%.9g", pt.positions_._buffer[j]);
        std::fputc('\n', fp);
      }
      ++n_plan;
    });
    // Status.
    drain(rs, n_invalid, [&](const mfd::msg::NodeStatus& m, double recv) {
      mfd::format_time(m.header_.stamp_, st, sizeof st);
      std::fprintf(fs, "%.6f,%s,%u,%s,%s,%llu,%llu,%llu,%llu,%llu,%llu,%u,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,",
                   recv, st, static_cast<unsigned>(m.state_), mfd::to_string(static_cast<mfd::NodeState>(m.state_)),
                   m.model_id_, static_cast<unsigned long long>(m.samples_received_),
                   static_cast<unsigned long long>(m.rejected_samples_),
                   static_cast<unsigned long long>(m.dropped_samples_),
                   static_cast<unsigned long long>(m.deadline_misses_),
                   static_cast<unsigned long long>(m.intentions_published_),
                   static_cast<unsigned long long>(m.plans_published_), m.stats_window_, m.last_recognise_us_,
                   m.median_recognise_us_, m.p99_recognise_us_, m.max_recognise_us_, m.last_plan_us_, m.median_plan_us_,
                   m.p99_plan_us_, m.max_plan_us_);
      csv_string(fs, m.message_);
      std::fputc('\n', fs);
      ++n_status;
    });
    const std::int64_t now = mf::port::monotonic_ns();
    if (now >= next_flush) {
      std::fflush(fi);
      std::fflush(fp);
      std::fflush(fs);
      next_flush = now + static_cast<std::int64_t>(a.flush_s * 1e9);
    }
    if (t_end && now >= t_end) break;
  }
  bool write_ok = true;
  for (std::FILE* f : {fi, fp, fs}) write_ok = !std::ferror(f) && std::fclose(f) == 0 && write_ok;
  if (!write_ok) throw Error("writing the CSV files in " + a.out + " failed (disk full?): the record is incomplete", 1);
  std::printf("motionflow record: %zu intentions, %zu plans, %zu status messages%s%s into %s\n", n_int, n_plan,
              n_status, n_invalid ? ", invalid skipped: " : "", n_invalid ? std::to_string(n_invalid).c_str() : "",
              a.out.c_str());
  std::fflush(stdout);
}

}  // namespace

void register_record_command(CLI::App& app) {
  auto a = std::make_shared<RecordArgs>();
  CLI::App* sub = app.add_subcommand(
      "record",
      "Record motionflow-node's intentions, plans and status from DDS into DIR/intentions.csv, DIR/plans.csv, "
      "DIR/status.csv (docs/node.md)");
  name_errors(sub, 2);  // "motionflow <name>: error: ...", exit 2
  sub->add_option("-o,--out", a->out,
                  "output directory (created); intentions.csv, plans.csv and status.csv in it are overwritten if they "
                  "are regular files, refused (nothing written) if one is a symlink or any other kind of file")->required()->type_name("DIR");
  sub->add_option("--duration", a->duration_s, "stop after S s (0 = until SIGINT/SIGTERM)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e9));
  sub->add_option("--domain", a->domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, mfd::kMaxDomainId));
  sub->add_option("--namespace", a->ns, "ROS 2 namespace of the default topics");
  sub->add_option("--intention-topic", a->intention_topic, "DDS or ROS 2 topic of the intentions");
  sub->add_option("--plan-topic", a->plan_topic, "DDS or ROS 2 topic of the plans");
  sub->add_option("--status-topic", a->status_topic, "DDS or ROS 2 topic of the status");
  sub->add_option("--model", a->model, "model file: fills the label column (cluster labels)")->type_name("FILE");
  sub->add_option("--flush", a->flush_s, "flush the files at least every S s")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 60.0));
  sub->add_flag("--loopback", a->loopback, "add the loopback-only Cyclone DDS configuration to CYCLONEDDS_URI's");
  sub->add_option("--security", a->security,
                  "DDS Security with the files in DIR (as toolchains/make-security.sh writes them; docs/transport.md)")
      ->type_name("DIR");
  sub->callback([a]() { run(*a); });
}

}  // namespace mf::apps
