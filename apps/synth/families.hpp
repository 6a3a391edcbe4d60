// Families of synthetic demonstrations that behave like recorded human motion (`motionflow synth
// --family NAME`): the partner's path depends on this human's motion within a mode, partners that
// return to rest or end elsewhere, varying onsets, demos cut mid-motion, tracker spikes, offset
// segments and dropouts, family-specific rates and noise, and a partner frame not registered to
// the human's. docs/synth.md, "Families", is the specification of every number here; the
// default family (synth.hpp) is unchanged.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "common/demos_csv.hpp"

namespace mf::synth {

struct FamilyOptions {
  std::string family;          ///< one of family_names()
  int per_mode = 0;            ///< demos per mode, 1..1000; 0: the family's default (`many`: its table)
  std::uint64_t seed = 1;
  double rate = 0;             ///< Hz, 1..1000; 0: the family's default
  double noise_sd = -1;        ///< white sensor noise sd per axis (m), 0..0.05; < 0: the family's default
  double test_fraction = -1;   ///< in [0, 1]; < 0: the family's default
};

/// What a family is and its defaults (for --family list, docs and tests).
struct FamilyInfo {
  std::string name, summary;
  double rate = 0, noise_sd = 0, test_fraction = 0, rate_jitter = 0;
  std::vector<std::string> labels;
  std::vector<int> per_mode;                 ///< default demos per mode
  std::vector<Eigen::Vector3d> coupling;     ///< per mode: the coupling coefficient per axis (x, y, z)
  std::vector<bool> partner_returns;         ///< per mode: the partner comes back to its rest
  bool partner_copy = false;                 ///< the partner is the human's hand in another frame
  bool objects = false;                      ///< the modes are objects handed over along one kind of motion: labels name objects, not motions
  Eigen::Vector3d frame_translation = Eigen::Vector3d::Zero();  ///< partner frame origin (human frame)
  Eigen::Vector3d human_shoulder, partner_shoulder;             ///< human frame; reach is checked from these
};

/// "interaction", "handover", "cooperation", "writing", "many".
std::vector<std::string> family_names();
/// Throws mf::apps::Error (naming --family and listing the names) for an unknown name.
FamilyInfo family_info(const std::string& name);
/// Throws mf::apps::Error naming the option and the bad value.
void validate(const FamilyOptions& opt);

/// Ground truth of one family demo. Times are file times (the first sample is at t = 0); points are
/// noise-free and in the human's frame.
struct FamilyTruth {
  int mode = 0, index = 0;
  double tempo = 1;              ///< human duration factor f (stratified per mode)
  double partner_tempo = 1;      ///< g: partner durations are f * g * base
  double human_onset = 0;        ///< the human starts moving (negative: before the first sample)
  double human_arrival = 0;      ///< the human reaches its goal (writing: ends its stroke)
  double partner_onset = 0, partner_arrival = 0;
  double partner_end = 0;        ///< the partner's last motion ends (back at rest, or arrival)
  bool cut_start = false;        ///< the first sample is inside the human's first movement
  bool cut_end = false;          ///< the last sample is inside the human's next movement
  bool partner_returns = false;
  Eigen::Vector3d human_rest, human_goal, partner_rest, partner_goal;
  int spikes = 0, offset_samples = 0, dropped = 0;  ///< faults put into this demo
  double noise_scale = 1;        ///< this demo's noise sd / the family's sd
};

struct FamilyDemo {
  mf::apps::Demo demo;
  FamilyTruth truth;
};

/// All demos, mode by mode, index ascending within a mode.
std::vector<FamilyDemo> synthesize_family(const FamilyOptions& opt);
/// Per mode: the first n - floor(F n + 0.5) demos (by index) to train, the rest to test (F: the
/// option or the family's default test fraction).
struct FamilySplit {
  std::vector<mf::apps::Demo> train, test;
};
FamilySplit split_family(const std::vector<FamilyDemo>& demos, const FamilyOptions& opt);
/// Demos per mode and test demos per mode after the defaults are applied.
std::vector<int> family_counts(const FamilyOptions& opt);
int family_test_count(const FamilyOptions& opt, int n);

/// Partner frame: rotated 180 degrees about z and translated, p_file = R^T (p_human - T), R = diag(-1, -1, 1).
Eigen::Vector3d to_partner_frame(const FamilyInfo& f, const Eigen::Vector3d& p_human);

}  // namespace mf::synth
