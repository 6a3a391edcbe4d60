#include "train/model_writer.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "motionflow/gp.hpp"
#include "motionflow/math.hpp"

namespace mf::apps {

void pack_chain_frame(const ChainFrame& f, double* v) {
  using namespace format;
  for (int i = 0; i < kChainStride; ++i) v[i] = 0.0;
  for (int i = 0; i < 9; ++i) v[kChainR + i] = f.R(i / 3, i % 3);
  for (int i = 0; i < 3; ++i) v[kChainP + i] = f.p(i);
  for (int i = 0; i < 3; ++i) v[kChainAxis + i] = f.axis(i);
  v[kChainLower] = f.lower;
  v[kChainUpper] = f.upper;
  v[kChainRest] = f.rest;
  v[kChainGain] = f.gain;
}

GpData fit_gp(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, double len, double sf2, double sw2) {
  const Eigen::Index n = X.rows();
  Eigen::MatrixXd K(n, n);
  const double inv = 1.0 / (2.0 * len * len);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) {
      const double v = sf2 * std::exp(-(X.row(i) - X.row(j)).squaredNorm() * inv);
      K(i, j) = v;
      K(j, i) = v;
    }
  K.diagonal().array() += sw2;
  Eigen::LLT<Eigen::MatrixXd> llt(K);
  if (llt.info() != Eigen::Success) throw ModelError("GP kernel matrix is not positive definite (noise variance too small?)");
  GpData g;
  g.X = X;
  g.L = llt.matrixL();
  g.alpha = llt.solve(Y);
  return g;
}

namespace {

class Writer {
 public:
  explicit Writer(int scalar_bytes) : sb_(scalar_bytes) {}

  /// Starts the section of `s` (its offset aligned as the table says).
  void begin(const format::SectionSpec& s) {
    pad_to(s.align);
    cur_.id = static_cast<std::uint32_t>(s.id);
    cur_.elem = format::elem_bytes(s.elem, static_cast<std::uint32_t>(sb_));
    cur_.offset = payload_.size();
    cur_name_ = s.name;
  }
  /// Ends it; its size must be the table's (`elements` of the section's element size).
  void end(std::uint64_t elements) {
    cur_.size = payload_.size() - cur_.offset;
    if (cur_.size != elements * cur_.elem)
      throw ModelError(std::string("model writer: section ") + cur_name_ + " has " + std::to_string(cur_.size) +
                       " bytes, the format's table says " + std::to_string(elements * cur_.elem));
    sections_.push_back(cur_);
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) payload_.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) payload_.push_back(static_cast<unsigned char>(v >> (8 * i)));
  }
  void f64(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, 8);
    u64(b);
  }
  void scalar(double v) {
    if (!std::isfinite(v)) throw ModelError("model value is not finite");
    if (sb_ == 8) {
      f64(v);
    } else {
      const float f = static_cast<float>(v);
      std::uint32_t b;
      std::memcpy(&b, &f, 4);
      u32(b);
    }
  }
  void zeros(std::size_t n_scalars) {
    for (std::size_t i = 0; i < n_scalars; ++i) scalar(0.0);
  }
  void byte(unsigned char c) { payload_.push_back(c); }

  std::vector<unsigned char> finish(const Capacities& caps) {
    // Layout: header, table, then payload shifted so every section offset is 64-aligned.
    const std::uint64_t table_end = format::kHeaderSize + sections_.size() * format::kEntrySize;
    const std::uint64_t base = (table_end + format::kAlign - 1) / format::kAlign * format::kAlign;
    std::vector<unsigned char> out(static_cast<std::size_t>(base), 0);
    std::memcpy(out.data(), format::kMagic, 8);
    auto put32 = [&](std::size_t off, std::uint32_t v) {
      for (int i = 0; i < 4; ++i) out[off + static_cast<std::size_t>(i)] = static_cast<unsigned char>(v >> (8 * i));
    };
    auto put64 = [&](std::size_t off, std::uint64_t v) {
      for (int i = 0; i < 8; ++i) out[off + static_cast<std::size_t>(i)] = static_cast<unsigned char>(v >> (8 * i));
    };
    put32(format::kOffVersion, format::kVersion);
    put32(format::kOffScalarBytes, static_cast<std::uint32_t>(sb_));
    put32(format::kOffHeaderSize, format::kHeaderSize);
    put32(format::kOffSectionCount, static_cast<std::uint32_t>(sections_.size()));
    for (int i = 0; i < kCapacityFieldCount; ++i) put32(format::kOffCapacities + 4u * static_cast<unsigned>(i), caps[i]);
    for (std::size_t i = 0; i < sections_.size(); ++i) {
      const std::size_t e = format::kHeaderSize + i * format::kEntrySize;
      put32(e, sections_[i].id);
      put32(e + 4, sections_[i].elem);
      put64(e + 8, base + sections_[i].offset);
      put64(e + 16, sections_[i].size);
    }
    out.insert(out.end(), payload_.begin(), payload_.end());
    put64(format::kOffFileSize, out.size());
    // Model id: FNV-1a 64 of everything but the id and CRC fields (both zero now).
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : out) h = (h ^ c) * 1099511628211ull;
    put64(format::kOffModelId, h);
    put32(format::kOffCrc, format::crc32(out.data(), out.size()));
    return out;
  }

 private:
  struct Sec {
    std::uint32_t id = 0, elem = 0;
    std::uint64_t offset = 0, size = 0;
  };
  void pad_to(std::size_t a) {
    while (payload_.size() % a) payload_.push_back(0);
  }
  int sb_;
  std::vector<unsigned char> payload_;
  std::vector<Sec> sections_;
  Sec cur_;
  const char* cur_name_ = "";
};

void check_cap(bool ok, const std::string& what) {
  if (!ok) throw ModelError(what);
}

void write_gp_block(Writer& w, const GpData& g, int cap) {
  std::vector<double> block(mf::gp_block_size(cap, 3));
  mf::gp_write_block<double, 3>(
      g.n(), cap, [&](int i, int c) { return g.X(i, c); }, [&](int i, int c) { return g.alpha(i, c); },
      [&](int i, int j) { return g.L(i, j); }, block.data());
  for (double v : block) w.scalar(v);
}

// What every section of the file holds, from the trained model: one case per format::SectionId
// (the layout, order and sizes are format::kSections'). Built after serialize_model's checks.
struct SectionWriter {
  const TrainedModel& m;
  const Capacities& caps;
  int K, N, M, ND, W, Steps, F, NU, NF;  // capacities
  int nk, nd, w;                         // clusters, demos and velocity window used
  std::uint32_t counts[format::kCountFields];
  double params[format::kParamFields];

  void write(format::SectionId id, Writer& wr) const {
    using namespace format;
    switch (id) {
      case SectionId::kCounts:
        for (std::uint32_t c : counts) wr.u32(c);
        break;
      case SectionId::kParams:
        for (double p : params) wr.f64(p);
        break;
      case SectionId::kVelocityFir:
        for (int r = 0; r < W; ++r)
          for (int c = 0; c < W; ++c) wr.scalar(r < w && c < w ? m.vel_fir(r, c) : 0.0);
        break;
      case SectionId::kClusterSizes:
        for (int k = 0; k < K; ++k) wr.u32(k < nk ? static_cast<std::uint32_t>(m.clusters[static_cast<std::size_t>(k)].n()) : 0u);
        break;
      case SectionId::kClusterGp: {
        const GpData empty;
        for (int k = 0; k < K; ++k) write_gp_block(wr, k < nk ? m.clusters[static_cast<std::size_t>(k)] : empty, N);
        break;
      }
      case SectionId::kDemoSizes:
        for (int i = 0; i < M; ++i) wr.u32(i < nd ? static_cast<std::uint32_t>(m.demos[static_cast<std::size_t>(i)].n()) : 0u);
        break;
      case SectionId::kDemoGp: {
        const GpData empty;
        for (int i = 0; i < M; ++i) write_gp_block(wr, i < nd ? m.demos[static_cast<std::size_t>(i)] : empty, ND);
        break;
      }
      case SectionId::kDemoRobot:
        for (int i = 0; i < M; ++i) {
          if (i < nd) {
            const auto& p = m.demo_robot_path[static_cast<std::size_t>(i)];
            for (int t = 0; t < Steps; ++t)
              for (int c = 0; c < 3; ++c) wr.scalar(p(t, c));
            for (int c = 0; c < 3; ++c) wr.scalar(m.demo_final_pos[static_cast<std::size_t>(i)](c));
            for (int c = 0; c < 3; ++c) wr.scalar(m.demo_final_vel[static_cast<std::size_t>(i)](c));
          } else {
            wr.zeros(static_cast<std::size_t>(3 * Steps + 6));
          }
        }
        break;
      case SectionId::kDemoCluster:
        for (int i = 0; i < M; ++i) {
          const int c = i < nd ? m.demo_cluster[static_cast<std::size_t>(i)] : 0;
          check_cap(c >= 0 && c < nk, "demo cluster index out of range");
          wr.u32(static_cast<std::uint32_t>(c));
        }
        break;
      case SectionId::kClusterLabels:
        for (int k = 0; k < K; ++k)
          write_name(wr, k < static_cast<int>(m.cluster_labels.size()) ? m.cluster_labels[static_cast<std::size_t>(k)] : "",
                     "cluster label");
        break;
      case SectionId::kRewardScale:
        for (int f = 0; f < F; ++f) wr.scalar(m.reward_min(f));
        for (int f = 0; f < F; ++f) wr.scalar(m.reward_max(f));
        break;
      case SectionId::kRewardInducing: {
        const int nu = static_cast<int>(m.reward_inducing.rows());
        for (int u = 0; u < NU; ++u)
          for (int f = 0; f < F; ++f) wr.scalar(u < nu ? m.reward_inducing(u, f) : 0.0);
        break;
      }
      case SectionId::kRewardAlpha: {
        const int nu = static_cast<int>(m.reward_inducing.rows());
        for (int u = 0; u < NU; ++u) wr.scalar(u < nu ? m.reward_alpha(u) : 0.0);
        break;
      }
      case SectionId::kGrpMeanWeights:
        for (int t = 0; t < Steps; ++t)
          for (int a = 0; a < 3; ++a) wr.scalar(m.grp_mean_weights(t, a));
        break;
      case SectionId::kGrpCovFactor:
        for (int i = 0; i < Steps; ++i)
          for (int j = 0; j <= i; ++j) wr.scalar(m.grp_cov_factor(i, j));
        break;
      case SectionId::kChainTypes:
        for (int f = 0; f < NF; ++f)
          wr.u32(f < static_cast<int>(m.chain.size()) ? static_cast<std::uint32_t>(m.chain[static_cast<std::size_t>(f)].type) : 0u);
        break;
      case SectionId::kChainData:
        for (int f = 0; f < NF; ++f) {
          ChainFrame fr;
          if (f < static_cast<int>(m.chain.size())) fr = m.chain[static_cast<std::size_t>(f)];
          double v[kChainStride];
          pack_chain_frame(fr, v);
          for (double x : v) wr.scalar(x);
        }
        break;
      case SectionId::kJointNames: {
        std::vector<std::string> names;
        for (const auto& f : m.chain)
          if (f.type != FrameType::kFixed) names.push_back(f.joint_name.empty() ? f.name : f.joint_name);
        for (int j = 0; j < caps.joints(); ++j)
          write_name(wr, j < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(j)] : "", "joint name");
        break;
      }
      case SectionId::kDemoHumanMotion:
      case SectionId::kDemoRobotMotion: {
        const auto& paths = id == SectionId::kDemoHumanMotion ? m.demo_human_motion : m.demo_robot_motion;
        for (int i = 0; i < M; ++i)
          for (int t = 0; t < Steps; ++t)
            for (int c = 0; c < 3; ++c) wr.scalar(i < nd ? paths[static_cast<std::size_t>(i)](t, c) : 0.0);
        break;
      }
      case SectionId::kDemoTiming:
        for (int i = 0; i < M; ++i) {
          wr.scalar(i < nd ? m.demo_onset[static_cast<std::size_t>(i)] : 0.0);
          wr.scalar(i < nd ? m.demo_motion_duration[static_cast<std::size_t>(i)] : 1.0);
          const double whole = i < nd && static_cast<std::size_t>(i) < m.demo_duration.size()
                                   ? m.demo_duration[static_cast<std::size_t>(i)]
                                   : (i < nd ? m.demo_onset[static_cast<std::size_t>(i)] +
                                                   m.demo_motion_duration[static_cast<std::size_t>(i)]
                                             : 1.0);
          wr.scalar(whole);
        }
        break;
#ifdef MF_MODEL_TEST_SECTION
      case SectionId::kTestSection:  // test builds: TrainedModel::test_section, zeros after it
        for (int i = 0; i < 2 * K; ++i)
          wr.scalar(static_cast<std::size_t>(i) < m.test_section.size() ? m.test_section[static_cast<std::size_t>(i)] : 0.0);
        break;
#endif
    }
  }

  // A NUL-padded name of kLabelBytes (at most kLabelBytes - 1 bytes).
  static void write_name(Writer& wr, const std::string& s, const char* what) {
    using format::kLabelBytes;
    check_cap(s.size() <= static_cast<std::size_t>(kLabelBytes - 1),
              std::string(what) + " '" + s + "' has " + std::to_string(s.size()) + " bytes, a model stores at most " +
                  std::to_string(kLabelBytes - 1));
    for (int i = 0; i < kLabelBytes; ++i)
      wr.byte(i < static_cast<int>(s.size()) ? static_cast<unsigned char>(s[static_cast<std::size_t>(i)]) : 0);
  }
};

}  // namespace

std::vector<unsigned char> serialize_model(const TrainedModel& m, const Capacities& caps, int sb) {
  using namespace format;
  if (sb != 4 && sb != 8) throw ModelError("scalar size must be 4 (float) or 8 (double)");
  const int K = caps.clusters(), N = caps.cluster_points(), M = caps.demos(), ND = caps.demo_points(),
            W = caps.vel_window(), Steps = caps.steps(), F = caps.features(), NU = caps.inducing(), NF = caps.frames();
  const int nk = static_cast<int>(m.clusters.size()), nd = static_cast<int>(m.demos.size());
  const std::string pre = "preset '" + caps.name + "' cannot hold this model: ";
  check_cap(nk >= 1, "model has no clusters");
  check_cap(nk <= K, pre + std::to_string(nk) + " clusters > capacity " + std::to_string(K));
  check_cap(nd >= 1, "model has no training demos");
  check_cap(nd <= M, pre + std::to_string(nd) + " training demos > capacity " + std::to_string(M));
  const int w = static_cast<int>(m.vel_fir.rows());
  check_cap(w >= 2 && w <= W && m.vel_fir.cols() == w,
            pre + "velocity window " + std::to_string(w) + " not in [2, " + std::to_string(W) + "]");
  for (int k = 0; k < nk; ++k)
    check_cap(m.clusters[static_cast<std::size_t>(k)].n() <= N,
              pre + "cluster " + std::to_string(k) + " has " + std::to_string(m.clusters[static_cast<std::size_t>(k)].n()) +
                  " GP points > capacity " + std::to_string(N));
  for (int i = 0; i < nd; ++i)
    check_cap(m.demos[static_cast<std::size_t>(i)].n() <= ND,
              pre + "demo " + std::to_string(i) + " has " + std::to_string(m.demos[static_cast<std::size_t>(i)].n()) +
                  " GP points > capacity " + std::to_string(ND));
  check_cap(m.demo_cluster.size() == static_cast<std::size_t>(nd) && m.demo_robot_path.size() == static_cast<std::size_t>(nd) &&
                m.demo_final_pos.size() == static_cast<std::size_t>(nd) && m.demo_final_vel.size() == static_cast<std::size_t>(nd),
            "model demo arrays differ in length");
  for (const auto& p : m.demo_robot_path)
    check_cap(p.rows() == Steps && p.cols() == 3, pre + "robot demo paths must have " + std::to_string(Steps) + " steps");

  // Counts.
  std::uint32_t counts[kCountFields] = {};
  counts[kNumClusters] = static_cast<std::uint32_t>(nk);
  counts[kNumDemos] = static_cast<std::uint32_t>(nd);
  counts[kVelWindowUsed] = static_cast<std::uint32_t>(w);
  int joints = 0;
  if (m.has_planning) {
    const int nu = static_cast<int>(m.reward_inducing.rows());
    check_cap(nu >= 1 && nu <= NU, pre + std::to_string(nu) + " reward inducing points > capacity " + std::to_string(NU));
    check_cap(m.reward_inducing.cols() == F && m.reward_min.size() == F && m.reward_max.size() == F &&
                  m.reward_alpha.size() == nu,
              pre + "reward features must be clusters capacity + 3 = " + std::to_string(F));
    const int nf = static_cast<int>(m.chain.size());
    check_cap(nf >= 1 && nf <= NF, pre + "robot chain has " + std::to_string(nf) + " frames > capacity " + std::to_string(NF));
    for (const auto& f : m.chain)
      if (f.type != FrameType::kFixed) ++joints;
    check_cap(joints <= caps.joints(), pre + "robot has " + std::to_string(joints) + " joints > capacity " +
                                           std::to_string(caps.joints()));
    check_cap(m.grp_mean_weights.rows() == Steps && m.grp_mean_weights.cols() == 3 && m.grp_cov_factor.rows() == Steps &&
                  m.grp_cov_factor.cols() == Steps,
              pre + "GRP matrices must have " + std::to_string(Steps) + " steps");
    counts[kNumInducing] = static_cast<std::uint32_t>(nu);
    counts[kNumFrames] = static_cast<std::uint32_t>(nf);
    counts[kNumJoints] = static_cast<std::uint32_t>(joints);
    counts[kArmKind] = static_cast<std::uint32_t>(m.arm);
    for (int p = 0; p < 4; ++p) counts[kFrameHand + p] = static_cast<std::uint32_t>(m.arm_points[static_cast<std::size_t>(p)]);
    counts[kIkIterations] = static_cast<std::uint32_t>(m.ik_iterations);
    counts[kHasPlanning] = 1;
    check_cap(m.demo_human_motion.size() == static_cast<std::size_t>(nd) &&
                  m.demo_robot_motion.size() == static_cast<std::size_t>(nd) &&
                  m.demo_onset.size() == static_cast<std::size_t>(nd) &&
                  m.demo_motion_duration.size() == static_cast<std::size_t>(nd),
              "model prediction arrays differ in length from the demos");
    for (std::size_t i = 0; i < m.demo_human_motion.size(); ++i)
      check_cap(m.demo_human_motion[i].rows() == Steps && m.demo_robot_motion[i].rows() == Steps,
                pre + "demo motion paths must have " + std::to_string(Steps) + " steps");
  }
  double params[kParamFields] = {};
  params[kRate] = m.rate;
  params[kGpLengthscale] = m.gp_lengthscale;
  params[kGpSignalVar] = m.gp_signal_var;
  params[kGpNoiseVar] = m.gp_noise_var;
  params[kDemoGpLengthscale] = m.demo_gp_lengthscale;
  params[kDemoGpSignalVar] = m.demo_gp_signal_var;
  params[kDemoGpNoiseVar] = m.demo_gp_noise_var;
  params[kDcosEps] = m.dcos_eps;
  params[kVelLengthscale] = m.vel_lengthscale;
  params[kVelNoiseVar] = m.vel_noise_var;
  params[kRewardLenPhi] = m.reward_len_phi;
  params[kRewardLenX] = m.reward_len_x;
  params[kRewardLambda] = m.reward_lambda;
  params[kRewardBeta] = m.reward_beta;
  params[kGrpEps] = m.grp_eps;
  params[kGrpLengthscale] = m.grp_lengthscale;
  params[kGrpNoiseVar] = m.grp_noise_var;
  params[kObsAlpha] = m.obs_alpha;
  params[kObsBeta] = m.obs_beta;
  params[kObsGamma] = m.obs_gamma;
  params[kObsEpsilon] = m.obs_epsilon;
  params[kEssFraction] = m.ess_fraction;
  params[kRewardWeight] = m.reward_weight;
  params[kIkDamping] = m.ik_damping;
  params[kDataToRobotScale] = m.data_to_robot_scale;
  for (int i = 0; i < 9; ++i) params[kDataToRobotR + i] = m.data_to_robot_R(i / 3, i % 3);
  for (int i = 0; i < 3; ++i) params[kDataToRobotT + i] = m.data_to_robot_t(i);
  params[kMeanDuration] = m.mean_duration;
  params[kDemoWeightTemp] = m.demo_weight_temp;
  const int win = m.window > 0 ? m.window : caps.window();
  check_cap(win >= 2 && win <= caps.window(),
            pre + "recognition window " + std::to_string(win) + " not in [2, " + std::to_string(caps.window()) + "]");
  params[kWindowDefault] = win;
  params[kRestGate] = m.rest_gate;
  params[kPredictRidge] = m.predict_ridge;
  params[kPredictTemp] = m.predict_temp;
  params[kPredictShape] = m.predict_shape;
  params[kMotionPause] = m.motion_pause;
  params[kSwitchWindow] = m.switch_window;
  for (double p : params)
    if (!std::isfinite(p)) throw ModelError("model parameter is not finite");

  SectionWriter sw{m, caps, K, N, M, ND, W, Steps, F, NU, NF, nk, nd, w, {}, {}};
  std::memcpy(sw.counts, counts, sizeof counts);
  std::memcpy(sw.params, params, sizeof params);
  const SectionDims dims = section_dims(caps.v.data());
  Writer wr(sb);
  for (const SectionSpec& s : kSections) {
    if (s.planning && !m.has_planning) continue;
    wr.begin(s);
    sw.write(s.id, wr);
    wr.end(s.count(dims));
  }
  return wr.finish(caps);
}

}  // namespace mf::apps
