// Families of demonstrations that behave like recorded human motion; specified in docs/synth.md,
// "Families" (every constant below is listed there). Same RNG, rounding and -ffp-contract=off as
// the default generator (synth_internal.hpp).
#include "synth/families.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/error.hpp"
#include "synth/synth.hpp"
#include "synth/synth_internal.hpp"

namespace mf::synth {
namespace {

using namespace detail;

struct Range {
  double lo, hi;
  double draw(Rng& rng) const { return rng.uniform(lo, hi); }
};

// One agent's gesture in a mode: rest -> goal (out), hold (optionally oscillating), goal -> rest (back).
struct AgentSpec {
  V3 goal;          // mean goal, human frame (m)
  V3 goal_sd;       // per-axis sd of the goal's variation (m)
  V3 via_dir;       // unit; out and back paths bulge along it
  Range via;        // bulge magnitude (m)
  double out_t, hold_t, back_t;  // base durations (s); back_t 0: stays at the goal
  V3 osc_dir;       // unit; oscillation during the hold
  Range osc_amp;    // m (0, 0: none)
  Range osc_freq;   // Hz
  Range back_frac{1.0, 1.0};  // the back movement goes this fraction of the way to the (jittered) rest
  V3 back_dir{0, 0, 0};       // unit; the back path bulges along it (zero: along via_dir) ...
  Range back_via{0, 0};       // ... by this much (m; with back_dir zero: by via)
};

// Handwriting: a Catmull-Rom stroke through control points (a rightwards, b upwards, in a unit box).
constexpr int kMaxShape = 12;
struct Shape {
  int n;
  double a[kMaxShape], b[kMaxShape];
};

struct ModeSpec {
  const char* label;
  AgentSpec human, partner;
  V3 coupling;         // beta per axis: corr of the human's and the partner's goal offsets
  int per_mode;        // default demos of this mode
  const Shape* shape;  // writing only
  double shape_size;   // m (writing)
  double stroke_t;     // base stroke duration (s, writing)
};

struct FamilySpec {
  const char* name = "";
  const char* summary = "";
  int tag = 0;                    // stream ids carry it in bits 56..63 (the default family is 0)
  double rate = 30, rate_jitter = 0;  // Hz; timestamp jitter in periods, U(-j, j) per sample after the first
  double noise_sd = 0.001;        // m, white, per axis
  Range noise_scale{1, 1};        // per demo multiplier of noise_sd
  double partner_noise = 1;       // partner noise sd / human noise sd
  double test_fraction = 0.5;
  Range tempo{1, 1};              // human duration factor f, stratified per mode
  double move_exp = 1;            // movement durations scale with f^move_exp, holds with f
  Range partner_tempo{1, 1};      // g: the partner's durations are also times g
  Range delay{0, 0};              // partner onset after its cue; also its back start after the human's
  bool cue_arrival = false;       // the partner's cue is the human's arrival (else the human's onset)
  Range onset{0.5, 1};            // rest before the human moves (s), demos not cut at the start
  double p_cut_start = 0;         // the first sample is inside the human's out movement ...
  Range cut_phase{0, 0};          // ... at this fraction of its duration
  Range end_rest{0.5, 1};         // rest after the last motion (s), demos not cut at the end
  double p_cut_end = 0;           // the human starts a next movement and the demo ends inside it:
  Range post_gap{0, 0};           //   starts this long after the last motion ends (s)
  double post_t = 1;              //   base duration (s, times f^move_exp)
  double post_home = 0;           //   moves this fraction of the way back to its rest ...
  V3 post_offset{0, 0, 0};        //   ... plus this offset (m; e.g. a hand that drops as it withdraws) ...
  double post_sd = 0;             //   ... plus TN(post_sd) per axis (m)
  Range post_phase{0, 0};         //   the demo ends at this fraction of it
  V3 human_rest{0, 0, 0};
  double human_rest_sd = 0, return_sd = 0, via_sd = 0.015;
  V3 partner_rest{0, 0, 0};
  double partner_rest_sd = 0;
  V3 frame{0, 0, 0};              // partner frame origin in the human frame (rotation 180 deg about z)
  V3 human_shoulder{0, 0, 0}, partner_shoulder{0, 0, 0};
  double p_spike = 0;             // faults on the human's samples
  Range spike_mag{0, 0};
  double p_offset = 0;
  Range offset_mag{0, 0};
  int offset_len_lo = 2, offset_len_hi = 5;
  double p_dropout = 0;
  int dropout_len_lo = 2, dropout_len_hi = 5;
  bool partner_copy = false;      // writing: the partner is the human's hand in the partner frame
  double partner_warp = 1;        // the partner's time-warp coefficients times this (0: a robot's minimum-jerk timing)
  bool objects = false;           // the modes are objects handed over along one kind of motion (labels name objects)
  const ModeSpec* modes = nullptr;
  int n_modes = 0;
};

constexpr Range kNone{0.0, 0.0};
constexpr V3 kX{1, 0, 0}, kY{0, 1, 0}, kZ{0, 0, 1};
constexpr V3 kUp{0, 0, 1}, kDown{0, 0, -1};
constexpr Range kWhole{1.0, 1.0};  // back movements that return the whole way
constexpr double kWarp1 = 0.30, kWarp2 = 0.15;  // time-warp coefficients c1, c2 ~ U(-c, c)
constexpr Range kHoldJitter{0.8, 1.25};         // hold durations times U(0.8, 1.25)
constexpr double kMinSamples = 55.0;            // a clip lasts at least 55 / (the family's rate) s: 50 samples after a dropout

// ---- interaction (human-human) ----------------------------------------------------------------
// Each gesture has its own height, direction, path and speed: a handshake swings forward low and
// pumps vertically, a fist bump is a short straight punch forward at chest height, a high five
// rises close to the body and goes up high and forward fast, a wave lifts the hand out to the side
// and oscillates sideways. Out and back paths bulge to different sides (people do not retrace their
// path). The partner mirrors the gesture.
const ModeSpec kInteraction[] = {
    {"handshake",
     {{0.70, 0.00, 0.95}, {0.05, 0.05, 0.05}, {0.28, 0, -0.96}, {0.04, 0.08}, 1.0, 2.0, 1.1, kZ, {0.03, 0.05}, {2.0, 3.0},
      kWhole, {-0.28, 0, 0.96}, {0.08, 0.14}},
     {{0.86, 0.00, 0.95}, {0.05, 0.05, 0.05}, {-0.28, 0, -0.96}, {0.04, 0.08}, 1.0, 2.0, 1.1, kZ, {0.03, 0.05}, {2.0, 3.0},
      kWhole, {0.28, 0, 0.96}, {0.08, 0.14}},
     {0.45, 0.60, 0.75}, 20, nullptr, 0, 0},
    {"wave",
     {{0.12, -0.60, 1.55}, {0.05, 0.05, 0.05}, {0, -0.96, -0.28}, {0.12, 0.18}, 1.2, 2.5, 1.1, kY, {0.06, 0.10}, {1.2, 2.0},
      kWhole, kX, {0.08, 0.14}},
     {{1.48, 0.60, 1.55}, {0.05, 0.05, 0.05}, {0, 0.96, -0.28}, {0.12, 0.18}, 1.2, 2.5, 1.1, kY, {0.06, 0.10}, {1.2, 2.0},
      kWhole, {-1, 0, 0}, {0.08, 0.14}},
     {0.10, 0.35, 0.50}, 20, nullptr, 0, 0},
    {"high_five",
     {{0.60, -0.15, 1.66}, {0.05, 0.05, 0.05}, {-0.8, 0, 0.6}, {0.10, 0.16}, 1.2, 1.0, 1.1, kZ, kNone, kNone,
      kWhole, {0.8, 0, -0.6}, {0.12, 0.20}},
     {{0.86, 0.15, 1.66}, {0.05, 0.05, 0.05}, {0.8, 0, 0.6}, {0.10, 0.16}, 1.2, 1.0, 1.1, kZ, kNone, kNone,
      kWhole, {-0.8, 0, -0.6}, {0.12, 0.20}},
     {0.40, 0.60, 0.70}, 20, nullptr, 0, 0},
    {"fist_bump",
     {{0.62, -0.20, 1.25}, {0.05, 0.05, 0.05}, {-0.6, 0, 0.8}, {0.02, 0.05}, 0.8, 1.0, 1.0, kZ, kNone, kNone,
      kWhole, {0.6, 0, -0.8}, {0.08, 0.14}},
     {{0.90, 0.20, 1.25}, {0.05, 0.05, 0.05}, {0.6, 0, 0.8}, {0.02, 0.05}, 0.8, 1.0, 1.0, kZ, kNone, kNone,
      kWhole, {-0.6, 0, -0.8}, {0.08, 0.14}},
     {0.20, 0.40, 0.55}, 20, nullptr, 0, 0},
};

// ---- handover (human to robot) --------------------------------------------------------------
// Four hand-over places around the robot's rest, each reached from the human's rest in its own
// direction: across the body to the left, forward to the right, up, and forward low. The robot
// approaches, grasps (hold) and pulls back 1-6 % of the way towards its rest.
#define MF_ROBOT(x, y, z) \
  {{x, y, z}, {0.05, 0.05, 0.05}, kUp, {0.01, 0.04}, 1.1, 0.2, 0.4, kZ, kNone, kNone, {0.01, 0.06}}
const ModeSpec kHandover[] = {
    {"handover_left", {{0.56, 0.18, 1.12}, {0.05, 0.05, 0.05}, {0.72, -0.69, 0}, {0.04, 0.08}, 0.8, 0, 0, kZ, kNone, kNone},
     MF_ROBOT(0.62, 0.18, 1.14), {0.70, 0.95, 0.40}, 45, nullptr, 0, 0},
    {"handover_low", {{0.60, -0.06, 0.92}, {0.05, 0.05, 0.05}, kDown, {0.02, 0.05}, 0.7, 0, 0, kZ, kNone, kNone},
     MF_ROBOT(0.66, -0.06, 0.94), {0.90, 0.97, 0.65}, 45, nullptr, 0, 0},
    {"handover_right", {{0.56, -0.32, 1.10}, {0.05, 0.05, 0.05}, kUp, {0.02, 0.05}, 0.65, 0, 0, kZ, kNone, kNone},
     MF_ROBOT(0.62, -0.32, 1.12), {0.55, 0.85, 0.30}, 45, nullptr, 0, 0},
    {"handover_high", {{0.56, -0.06, 1.45}, {0.05, 0.05, 0.05}, {-0.74, 0, 0.67}, {0.04, 0.08}, 0.8, 0, 0, kZ, kNone, kNone},
     MF_ROBOT(0.62, -0.06, 1.47), {0.75, 0.60, 0.97}, 45, nullptr, 0, 0},
};
#undef MF_ROBOT

// ---- handover_region (human to robot, objects anywhere in a region) ---------------------------
// Like recorded hand-overs: the human offers the object anywhere in a region in front of the robot
// (goals spread continuously, sd 5 / 8 / 12 cm forward / sideways / up, not a few places), reached
// along one kind of motion from the rest; the labels name the object handed over (it changes only
// where the gripper closes on it, a few cm), not the motion, so the motion's clusters do not follow
// them; the robot ends where the hand offers (coupling 0.85 to 0.95 per axis).
#define MF_REACH {{0.55, -0.08, 1.15}, {0.05, 0.08, 0.12}, kUp, {0.02, 0.06}, 0.7, 0, 0, kZ, kNone, kNone}
#define MF_GRASP(dx, dz) \
  {{0.55 + (dx), -0.08, 1.15 + (dz)}, {0.05, 0.08, 0.12}, kUp, {0.01, 0.04}, 1.1, 0.2, 0.4, kZ, kNone, kNone, {0.01, 0.06}}
const ModeSpec kHandoverRegion[] = {
    {"cup", MF_REACH, MF_GRASP(0.06, 0.03), {0.92, 0.94, 0.95}, 45, nullptr, 0, 0},
    {"bottle", MF_REACH, MF_GRASP(0.06, 0.06), {0.90, 0.93, 0.95}, 45, nullptr, 0, 0},
    {"book", MF_REACH, MF_GRASP(0.08, 0.00), {0.91, 0.95, 0.93}, 45, nullptr, 0, 0},
    {"ball", MF_REACH, MF_GRASP(0.07, 0.02), {0.88, 0.92, 0.94}, 45, nullptr, 0, 0},
};
#undef MF_REACH
#undef MF_GRASP

// ---- cooperation (human-robot interactions) -------------------------------------------------
// The human raises the arm to point left, right or high, or waves at the side; it lowers the arm
// along another path than the one it raised it on.
const ModeSpec kCooperation[] = {
    {"point_left",
     {{0.45, 0.25, 1.20}, {0.04, 0.05, 0.04}, kUp, {0.04, 0.08}, 1.6, 1.0, 1.6, kZ, kNone, kNone, kWhole, {0.8, -0.6, 0}, {0.04, 0.08}},
     {{0.55, 0.45, 0.85}, {0.05, 0.06, 0.03}, kUp, {0.10, 0.18}, 2.2, 1.2, 2.4, kZ, kNone, kNone},
     {0.45, 0.70, 0.10}, 16, nullptr, 0, 0},
    {"point_right",
     {{0.45, -0.60, 1.20}, {0.04, 0.05, 0.04}, kUp, {0.04, 0.08}, 1.6, 1.0, 1.6, kZ, kNone, kNone, kWhole, {0.8, 0.6, 0}, {0.04, 0.08}},
     {{0.55, -0.45, 0.85}, {0.05, 0.06, 0.03}, kUp, {0.10, 0.18}, 2.2, 1.2, 2.4, kZ, kNone, kNone},
     {0.40, 0.75, 0.08}, 16, nullptr, 0, 0},
    {"point_high",
     {{0.50, -0.15, 1.75}, {0.04, 0.05, 0.05}, {0.8, 0, -0.6}, {0.06, 0.12}, 1.6, 1.0, 1.6, kZ, kNone, kNone, kWhole, {0, -1, 0}, {0.05, 0.10}},
     {{0.85, -0.15, 1.85}, {0.04, 0.05, 0.05}, {-1, 0, 0}, {0.08, 0.14}, 2.2, 1.2, 2.4, kZ, kNone, kNone},
     {0.30, 0.50, 0.65}, 16, nullptr, 0, 0},
    {"wave_hello",
     {{0.15, -0.55, 1.60}, {0.05, 0.05, 0.05}, {0, -0.89, -0.45}, {0.05, 0.10}, 1.6, 2.0, 1.6, kY, {0.04, 0.07}, {1.2, 2.0}, kWhole, kX, {0.05, 0.10}},
     {{1.05, 0.35, 1.75}, {0.04, 0.05, 0.05}, {-1, 0, 0}, {0.05, 0.10}, 2.2, 2.0, 2.4, kY, {0.08, 0.12}, {0.8, 1.2}},
     {0.10, 0.30, 0.45}, 16, nullptr, 0, 0},
};

// ---- writing (a hand drawing letters; the partner is the same hand in another frame) ----------
// Eight shapes none of which retraces itself or contains another's stroke (a c, for example, is the
// first part of an o, an a and an e): v o l s n z one eight.
const Shape kShapeO{9, {0.6, 0.25, 0.0, 0.1, 0.5, 0.9, 1.0, 0.8, 0.4}, {1.0, 0.9, 0.5, 0.12, 0.0, 0.12, 0.5, 0.9, 0.95}};
const Shape kShapeL{7, {0.0, 0.4, 0.5, 0.3, 0.25, 0.35, 0.65}, {0.0, 0.6, 1.0, 0.9, 0.5, 0.0, 0.05}};
const Shape kShapeS{9, {0.9, 0.6, 0.2, 0.15, 0.5, 0.85, 0.8, 0.4, 0.05}, {0.85, 1.0, 0.9, 0.65, 0.5, 0.35, 0.1, 0.0, 0.15}};
const Shape kShapeN{7, {0.0, 0.0, 0.2, 0.5, 0.8, 1.0, 1.0}, {0.0, 0.6, 0.95, 1.0, 0.95, 0.6, 0.0}};
const Shape kShapeV{5, {0.0, 0.25, 0.5, 0.75, 1.0}, {1.0, 0.5, 0.0, 0.5, 1.0}};
const Shape kShapeZ{7, {0.0, 0.5, 1.0, 0.5, 0.0, 0.5, 1.0}, {1.0, 1.0, 1.0, 0.5, 0.0, 0.0, 0.0}};
const Shape kShape1{6, {0.2, 0.45, 0.6, 0.6, 0.6, 0.6}, {0.75, 0.9, 1.0, 0.6, 0.3, 0.0}};
const Shape kShape8{10, {0.55, 0.25, 0.5, 0.75, 0.5, 0.2, 0.5, 0.8, 0.75, 0.7},
                    {0.5, 0.75, 1.0, 0.75, 0.5, 0.25, 0.0, 0.2, 0.35, 0.4}};
const AgentSpec kPen{{0, 0, 0}, {0, 0, 0}, kUp, kNone, 0, 0, 0, kZ, kNone, kNone};
// shape_size: the letter box (m); stroke_t: the pen speed (m/s): stroke duration = chord length / speed * f.
const ModeSpec kWriting[] = {
    {"v", kPen, kPen, {1, 1, 1}, 12, &kShapeV, 0.50, 0.32}, {"o", kPen, kPen, {1, 1, 1}, 12, &kShapeO, 0.50, 0.32},
    {"l", kPen, kPen, {1, 1, 1}, 12, &kShapeL, 0.50, 0.32}, {"s", kPen, kPen, {1, 1, 1}, 12, &kShapeS, 0.50, 0.32},
    {"n", kPen, kPen, {1, 1, 1}, 12, &kShapeN, 0.50, 0.32}, {"z", kPen, kPen, {1, 1, 1}, 12, &kShapeZ, 0.50, 0.32},
    {"one", kPen, kPen, {1, 1, 1}, 12, &kShape1, 0.50, 0.32}, {"eight", kPen, kPen, {1, 1, 1}, 12, &kShape8, 0.50, 0.32},
};

// ---- many (12 modes, 7 to 50 demos each) ----------------------------------------------------
// Twelve directions from the human's rest (azimuth x elevation, docs/synth.md), each mode's goal
// 0.5-0.8 m out along its own: returning gestures (partner back to rest; out and back paths bulge
// to opposite sides) and hand-overs (partner ends at the goal). Out via: the part of "up"
// perpendicular to the chord (steep chords: of "towards the body").
#define MF_RET(x, y, z, t, vx, vy, vz, osc, amp, freq)                                                   \
  {{x, y, z}, {0.03, 0.03, 0.03}, {vx, vy, vz}, {0.05, 0.10}, t, 0.4, t, osc, amp, freq, kWhole, \
   {-(vx), -(vy), -(vz)}, {0.05, 0.10}}
#define MF_PRET(y, z, osc, amp, freq) \
  {{0.80, -(y), z}, {0.03, 0.03, 0.03}, kUp, {0.03, 0.08}, 0.7, 0.3, 0.7, osc, amp, freq, kWhole, kDown, {0.03, 0.08}}
#define MF_GIVE(x, y, z, t, vx, vy, vz) \
  {{x, y, z}, {0.03, 0.03, 0.03}, {vx, vy, vz}, {0.02, 0.05}, t, 0, 0, kZ, kNone, kNone}
#define MF_TAKE(x, y, z) {{(x) + 0.08, y, (z) + 0.02}, {0.03, 0.03, 0.03}, kUp, {0.02, 0.05}, 1.0, 0, 0, kZ, kNone, kNone}
const ModeSpec kMany[] = {
    {"m01_wave_low", MF_RET(0.24, -0.75, 0.90, 0.65, 0.0, 0.0, 1.0, kY, Range({0.05, 0.09}), Range({1.5, 2.5})),
     MF_PRET(-0.75, 0.90, kY, Range({0.05, 0.09}), Range({1.5, 2.5})), {0.20, 0.40, 0.60}, 9, nullptr, 0, 0},
    {"m02_shake_mid", MF_RET(0.68, -0.22, 1.06, 0.7, -0.27, 0.0, 0.96, kZ, Range({0.02, 0.04}), Range({2.0, 3.0})),
     MF_PRET(-0.22, 1.06, kZ, Range({0.02, 0.04}), Range({2.0, 3.0})), {0.50, 0.70, 0.30}, 12, nullptr, 0, 0},
    {"m03_reach_high", MF_RET(0.36, -0.53, 1.47, 0.8, -0.93, -0.18, 0.33, kZ, kNone, kNone), MF_PRET(-0.53, 1.47, kZ, kNone, kNone),
     {0.85, 0.25, 0.50}, 30, nullptr, 0, 0},
    {"m04_reach_top", MF_RET(0.17, -0.22, 1.70, 0.9, -1.0, 0.0, 0.09, kZ, kNone, kNone), MF_PRET(-0.22, 1.70, kZ, kNone, kNone),
     {0.35, 0.90, 0.20}, 22, nullptr, 0, 0},
    {"m05_wave_high", MF_RET(0.10, -0.68, 1.29, 0.7, 0.0, 0.65, 0.76, kY, Range({0.05, 0.09}), Range({1.5, 2.5})),
     MF_PRET(-0.68, 1.29, kY, Range({0.05, 0.09}), Range({1.5, 2.5})), {0.60, 0.20, 0.80}, 7, nullptr, 0, 0},
    {"m06_tap_left", MF_RET(0.18, 0.23, 1.11, 0.6, -0.07, -0.42, 0.91, kX, Range({0.02, 0.04}), Range({1.5, 2.5})),
     MF_PRET(0.23, 1.11, kX, Range({0.02, 0.04}), Range({1.5, 2.5})), {0.45, 0.55, 0.65}, 8, nullptr, 0, 0},
    {"m07_give_low", MF_GIVE(0.55, -0.22, 0.69, 0.6, 0.42, 0.0, 0.91), MF_TAKE(0.55, -0.22, 0.69), {0.70, 0.95, 0.40}, 50, nullptr, 0, 0},
    {"m08_give_mid", MF_GIVE(0.55, 0.04, 1.09, 0.65, -0.30, -0.17, 0.94), MF_TAKE(0.55, 0.04, 1.09), {0.90, 0.60, 0.75}, 15, nullptr, 0, 0},
    {"m09_give_high", MF_GIVE(0.41, -0.01, 1.43, 0.75, -0.88, 0.18, 0.44), MF_TAKE(0.41, -0.01, 1.43), {0.25, 0.80, 0.90}, 11, nullptr, 0, 0},
    {"m10_give_right", MF_GIVE(0.50, -0.50, 1.03, 0.6, -0.21, 0.15, 0.97), MF_TAKE(0.50, -0.50, 1.03), {0.55, 0.85, 0.35}, 18, nullptr, 0, 0},
    {"m11_give_far", MF_GIVE(0.54, -0.30, 1.44, 0.8, -0.78, -0.09, 0.62), MF_TAKE(0.54, -0.30, 1.44), {0.80, 0.30, 0.60}, 40, nullptr, 0, 0},
    {"m12_give_left", MF_GIVE(0.43, 0.11, 0.73, 0.6, 0.24, 0.24, 0.94), MF_TAKE(0.43, 0.11, 0.73), {0.40, 0.65, 0.95}, 25, nullptr, 0, 0},
};
#undef MF_RET
#undef MF_PRET
#undef MF_GIVE
#undef MF_TAKE

template <std::size_t N>
void set_modes(FamilySpec& f, const ModeSpec (&modes)[N]) {
  f.modes = modes;
  f.n_modes = static_cast<int>(N);
}

FamilySpec interaction() {
  FamilySpec f;
  f.name = "interaction";
  f.summary = "human-human: handshake, wave, high five, fist bump; partner returns to rest; 5-15 s, 29.4 Hz jittered";
  f.tag = 1;
  f.rate = 29.4;
  f.rate_jitter = 0.1;
  f.noise_sd = 0.0011;
  f.noise_scale = {0.6, 1.2};
  f.partner_noise = 1.0;
  f.test_fraction = 0.4;
  f.tempo = {0.8, 3.0};
  f.move_exp = 0.35;
  f.partner_tempo = {0.85, 1.15};
  f.delay = {0.15, 0.5};
  f.onset = {0.3, 2.0};
  f.p_cut_start = 0.60;
  f.cut_phase = {0.05, 0.45};
  f.end_rest = {0.5, 5.0};
  f.p_cut_end = 0.16;
  f.post_gap = {0.2, 1.0};
  f.post_t = 0.8;
  f.post_sd = 0.12;
  f.post_phase = {0.3, 0.8};
  f.human_rest = {0.05, -0.22, 0.78};
  f.human_rest_sd = 0.03;
  f.return_sd = 0.03;
  f.partner_rest = {1.55, 0.22, 0.78};
  f.partner_rest_sd = 0.03;
  f.frame = {1.60, 0.0, 0.0};
  f.human_shoulder = {0.0, -0.18, 1.40};
  f.partner_shoulder = {1.60, 0.18, 1.40};
  f.p_spike = 0.05;
  f.spike_mag = {0.12, 0.20};
  f.p_offset = 0.03;
  f.offset_mag = {0.12, 0.20};
  f.p_dropout = 0.25;
  set_modes(f, kInteraction);
  return f;
}

FamilySpec handover() {
  FamilySpec f;
  f.name = "handover";
  f.summary = "human to robot hand-overs at 4 places (left, low, right, high); the robot ends there; ~2 s, 30 Hz, mostly cut";
  f.tag = 2;
  f.rate = 30.0;
  f.noise_sd = 0.0010;
  f.noise_scale = {0.6, 1.3};
  f.partner_noise = 0.2;
  f.test_fraction = 1.0 / 3.0;
  f.tempo = {0.85, 1.3};
  f.partner_tempo = {0.85, 1.15};
  f.delay = {0.15, 0.4};
  f.onset = {0.3, 0.6};
  f.p_cut_start = 0.89;
  f.cut_phase = {0.1, 0.5};
  f.end_rest = {0.1, 0.4};
  f.p_cut_end = 0.42;
  f.post_gap = {-0.4, 0.1};
  f.post_t = 0.7;
  f.post_home = 0.4;
  f.post_offset = {0.0, -0.05, -0.15};
  f.post_sd = 0.03;
  f.post_phase = {0.3, 0.9};
  f.human_rest = {0.15, -0.25, 1.00};
  f.human_rest_sd = 0.04;
  f.return_sd = 0.03;
  f.partner_rest = {0.78, -0.06, 1.18};
  f.partner_rest_sd = 0.02;
  f.frame = {1.00, 0.0, 0.75};
  f.human_shoulder = {0.0, -0.18, 1.40};
  f.partner_shoulder = {1.00, 0.0, 1.15};
  f.p_spike = 0.12;
  f.spike_mag = {0.10, 0.13};
  f.p_offset = 0.08;
  f.offset_mag = {0.10, 0.13};
  f.offset_len_hi = 4;
  f.p_dropout = 0.2;
  f.dropout_len_hi = 4;
  set_modes(f, kHandover);
  return f;
}

FamilySpec cooperation() {
  FamilySpec f;
  f.name = "cooperation";
  f.summary = "human-robot: point left / right / high, wave hello; robot acts and returns; 11-15 s, 30 Hz, no faults";
  f.tag = 3;
  f.rate = 30.0;
  f.noise_sd = 0.00025;
  f.noise_scale = {0.5, 2.0};
  f.partner_noise = 0.3;
  f.test_fraction = 0.5;
  f.tempo = {0.9, 1.3};
  f.partner_tempo = {0.85, 1.15};
  f.delay = {0.4, 0.8};
  f.cue_arrival = true;
  f.onset = {1.0, 2.5};
  f.end_rest = {1.0, 3.0};
  f.human_rest = {0.10, -0.22, 0.95};
  f.human_rest_sd = 0.02;
  f.return_sd = 0.03;
  f.partner_rest = {1.10, 0.10, 0.95};
  f.partner_rest_sd = 0.015;
  f.frame = {1.40, 0.20, 0.80};
  f.human_shoulder = {0.0, -0.18, 1.40};
  f.partner_shoulder = {1.20, 0.0, 1.30};
  f.p_dropout = 0.1;
  f.dropout_len_hi = 4;
  set_modes(f, kCooperation);
  return f;
}

FamilySpec writing() {
  FamilySpec f;
  f.name = "writing";
  f.summary = "a hand drawing 8 shapes (v o l s n z one eight); partner = the same hand in another frame; 40 Hz";
  f.tag = 4;
  f.rate = 40.0;
  f.noise_sd = 0.0001;
  f.noise_scale = {0.8, 1.25};
  f.partner_noise = 1.0;
  f.test_fraction = 1.0 / 3.0;
  f.tempo = {0.8, 1.6};
  f.onset = {0.3, 0.8};
  f.p_cut_start = 0.25;
  f.cut_phase = {0.15, 0.5};
  f.end_rest = {0.3, 0.7};
  f.p_cut_end = 0.34;
  f.post_gap = {0.0, 0.3};
  f.post_t = 0.6;
  f.post_sd = 0.15;
  f.post_phase = {0.55, 0.85};
  f.human_rest = {0.45, 0.15, 1.00};
  f.human_rest_sd = 0.015;
  f.via_sd = 0.012;
  f.frame = {0.90, 0.50, 0.60};
  f.human_shoulder = {0.0, -0.18, 1.40};
  f.partner_shoulder = {0.0, -0.18, 1.40};
  f.partner_copy = true;
  set_modes(f, kWriting);
  return f;
}

FamilySpec many() {
  FamilySpec f;
  f.name = "many";
  f.summary = "12 modes, 7-50 demos each: returning gestures and hand-overs in 12 directions; 35 Hz, mixed faults";
  f.tag = 5;
  f.rate = 35.0;
  f.noise_sd = 0.0009;
  f.noise_scale = {0.6, 1.3};
  f.partner_noise = 0.3;
  f.test_fraction = 0.5;
  f.tempo = {0.8, 2.0};
  f.move_exp = 0.5;
  f.partner_tempo = {0.85, 1.15};
  f.delay = {0.1, 0.35};
  f.onset = {0.3, 1.0};
  f.p_cut_start = 0.30;
  f.cut_phase = {0.1, 0.3};
  f.end_rest = {0.3, 0.8};
  f.p_cut_end = 0.20;
  f.post_gap = {0.1, 0.4};
  f.post_t = 0.6;
  f.post_home = 0.5;
  f.post_offset = {0.0, 0.0, -0.10};
  f.post_sd = 0.05;
  f.post_phase = {0.3, 0.8};
  f.human_rest = {0.10, -0.22, 0.90};
  f.human_rest_sd = 0.03;
  f.return_sd = 0.03;
  f.partner_rest = {1.05, 0.15, 0.95};
  f.partner_rest_sd = 0.02;
  f.frame = {1.20, 0.0, 0.0};
  f.human_shoulder = {0.0, -0.18, 1.40};
  f.partner_shoulder = {1.20, 0.18, 1.40};
  f.p_spike = 0.06;
  f.spike_mag = {0.10, 0.18};
  f.p_offset = 0.04;
  f.offset_mag = {0.10, 0.18};
  f.p_dropout = 0.2;
  set_modes(f, kMany);
  return f;
}

FamilySpec handover_region() {
  FamilySpec f = handover();
  f.name = "handover_region";
  f.summary = "human to robot hand-overs anywhere in a region; labels name the object (cup, bottle, book, ball); ~2 s, 30 Hz";
  f.tag = 6;
  f.test_fraction = 0.3;
  f.partner_rest = {0.85, -0.06, 1.32};
  f.objects = true;
  f.partner_warp = 0;
  f.p_cut_end = 0.55;
  f.post_home = 0.1;
  f.post_offset = {0.0, -0.03, -0.06};
  f.post_phase = {0.2, 0.6};
  set_modes(f, kHandoverRegion);
  return f;
}

const std::vector<FamilySpec>& all_families() {
  static const std::vector<FamilySpec> v = {interaction(), handover(), cooperation(), writing(), many(), handover_region()};
  return v;
}

const FamilySpec& find_family(const std::string& name) {
  for (const FamilySpec& f : all_families())
    if (name == f.name) return f;
  std::string names;
  for (const FamilySpec& f : all_families()) names += std::string(names.empty() ? "" : ", ") + f.name;
  throw apps::Error("--family must be one of default, " + names + " (or list), got '" + name + "'");
}

// ---- motion ---------------------------------------------------------------------------------
V3 rot(V3 v) { return {-v.x, -v.y, v.z}; }  // rotation by 180 degrees about z
V3 partner_frame(const FamilySpec& f, V3 p) { return rot(p - f.frame); }
V3 scale3(V3 s, V3 v) { return {s.x * v.x, s.y * v.y, s.z * v.z}; }

V3 via_offset(Rng& rng, V3 dir, Range mag, double via_sd, V3* second) {
  const double a1 = mag.draw(rng);
  const V3 e1 = truncated_normal3(rng, via_sd);
  const double a2 = mag.draw(rng);
  const V3 e2 = truncated_normal3(rng, via_sd);
  *second = a2 * dir + e2;
  return a1 * dir + e1;
}

Timing warped(Rng& rng, double t0, double dur, double scale) {
  const double c1 = scale * rng.uniform(-kWarp1, kWarp1);
  const double c2 = scale * rng.uniform(-kWarp2, kWarp2);
  return Timing{t0, dur, c1, c2};
}

// A gesture: rest, out to the goal, hold (with oscillation), back to a rest near the first one.
struct Gesture {
  V3 rest, goal;
  Path out, back;
  Timing t_out, t_back;
  bool returns = false;
  double hold0 = 0, hold_t = 0, osc_amp = 0, osc_freq = 0;
  V3 osc_dir{0, 0, 0};
  V3 at(double t) const {
    V3 p = (returns && t > t_back.t0) ? back.at(t_back.phase(t)) : out.at(t_out.phase(t));
    if (osc_amp > 0 && t > hold0 && t < hold0 + hold_t) {
      const double s = std::sin(kPi * (t - hold0) / hold_t);
      p = p + (osc_amp * s * s * std::sin(2.0 * kPi * osc_freq * (t - hold0))) * osc_dir;
    }
    return p;
  }
  double end() const { return returns ? t_back.t0 + t_back.dur : t_out.t0 + t_out.dur; }
};

// Draws the out movement, the hold and the back movement of one agent (draw order: out via, out
// warp, hold factor, oscillation amplitude and frequency, back rest jitter, back via, back warp).
// Movements last base * move (f^move_exp times g), holds base * hold (f times g).
void draw_gesture(Rng& rng, const FamilySpec& f, const AgentSpec& a, double t0, double move, double hold, double warp, Gesture* g) {
  V3 u2;
  const V3 u1 = via_offset(rng, a.via_dir, a.via, f.via_sd, &u2);
  g->out = make_path(g->rest, g->goal, u1, u2);
  g->t_out = warped(rng, t0, a.out_t * move, warp);
  g->hold0 = t0 + a.out_t * move;
  g->hold_t = a.hold_t * hold * kHoldJitter.draw(rng);
  g->osc_amp = a.osc_amp.draw(rng);
  g->osc_freq = a.osc_freq.draw(rng);
  g->osc_dir = a.osc_dir;
  g->returns = a.back_t > 0;
  const V3 rest = g->rest + truncated_normal3(rng, f.return_sd);
  const double frac = a.back_frac.draw(rng);
  const V3 home = g->goal + frac * (rest - g->goal);
  const bool own = a.back_dir.x != 0 || a.back_dir.y != 0 || a.back_dir.z != 0;
  const V3 v1 = via_offset(rng, own ? a.back_dir : a.via_dir, own ? a.back_via : a.via, f.via_sd, &u2);
  g->back = make_path(g->goal, home, frac * v1, frac * u2);
  g->t_back = warped(rng, g->hold0 + g->hold_t, a.back_t * move, warp);
}

// Plateau speed profile for strokes: smooth ramps over the first and last quarter, constant speed
// between; s(0) = 0, s(1) = 1.
double plateau(double tau) {
  constexpr double r = 0.25;
  auto ramp_int = [](double x) { return x * x * x * x * (2.5 + x * (-3.0 + x)); };  // integral of 10x^3-15x^4+6x^5
  tau = std::min(1.0, std::max(0.0, tau));
  double s;
  if (tau < r)
    s = r * ramp_int(tau / r);
  else if (tau <= 1.0 - r)
    s = 0.5 * r + (tau - r);
  else
    s = (1.0 - r) - r * ramp_int((1.0 - tau) / r);
  return s / (1.0 - r);
}

// A stroke through control points: uniform Catmull-Rom segments (end points repeated), each given
// a share of the stroke's progress proportional to its chord length, so the pen moves at a nearly
// constant speed between the plateau's ramps.
struct Stroke {
  std::vector<V3> p;
  std::vector<double> cum;  // cumulative chord length at each control point
  double t0 = 0, dur = 1;
  void index() {
    cum.assign(1, 0.0);
    for (std::size_t i = 1; i < p.size(); ++i) {
      const V3 d = p[i] - p[i - 1];
      cum.push_back(cum.back() + std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
    }
  }
  V3 at(double t) const {
    const double u = plateau((t - t0) / dur) * cum.back();
    std::size_t i = 0;
    while (i + 2 < p.size() && cum[i + 1] <= u) ++i;
    const double len = cum[i + 1] - cum[i];
    const double s = len > 0 ? std::min(1.0, std::max(0.0, (u - cum[i]) / len)) : 0.0;
    const V3 p0 = p[i == 0 ? 0 : i - 1], p1 = p[i], p2 = p[i + 1], p3 = p[i + 2 < p.size() ? i + 2 : i + 1];
    const double s2 = s * s, s3 = s2 * s;
    return 0.5 * ((2.0 * p1) + s * (p2 - p0) + s2 * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) +
                  s3 * (3.0 * p1 - p0 - 3.0 * p2 + p3));
  }
};

std::uint64_t family_stream(const FamilySpec& f, int mode, int index_plus_one) {
  return (static_cast<std::uint64_t>(f.tag) << 56) | (static_cast<std::uint64_t>(mode) << 32) |
         static_cast<std::uint64_t>(index_plus_one);
}


struct Resolved {
  const FamilySpec* f;
  double rate, noise_sd, test_fraction;
  std::vector<int> counts;
};

Resolved resolve(const FamilyOptions& opt) {
  Resolved r{&find_family(opt.family), 0, 0, 0, {}};
  r.rate = opt.rate > 0 ? opt.rate : r.f->rate;
  r.noise_sd = opt.noise_sd >= 0 ? opt.noise_sd : r.f->noise_sd;
  r.test_fraction = opt.test_fraction >= 0 ? opt.test_fraction : r.f->test_fraction;
  for (int m = 0; m < r.f->n_modes; ++m) r.counts.push_back(opt.per_mode > 0 ? opt.per_mode : r.f->modes[m].per_mode);
  return r;
}

V3 unit_normal3(Rng& rng) {
  const double x = rng.normal(), y = rng.normal(), z = rng.normal();
  const double n = std::sqrt(x * x + y * y + z * z);
  return n > 0 ? V3{x / n, y / n, z / n} : V3{1, 0, 0};
}

// Integer U{lo..hi} from one uniform.
int uniform_int(Rng& rng, int lo, int hi) {
  const int v = lo + static_cast<int>(std::floor(rng.uniform() * static_cast<double>(hi - lo + 1)));
  return std::min(v, hi);
}

FamilyDemo make_family_demo(const Resolved& rs, std::uint64_t seed, int m, int index, double tempo) {
  const FamilySpec& f = *rs.f;
  const ModeSpec& ms = f.modes[m];
  Rng rng(seed, family_stream(f, m, index + 1));
  FamilyDemo out;
  FamilyTruth& tr = out.truth;
  tr.mode = m;
  tr.index = index;
  tr.tempo = tempo;

  // 1. how the clip starts: cut inside the first movement, or after a rest
  const bool cut_start = rng.uniform() < f.p_cut_start;
  const double start_draw = cut_start ? f.cut_phase.draw(rng) : f.onset.draw(rng);
  // 2. the human's rest (writing: the letter's origin)
  const V3 rest = f.human_rest + truncated_normal3(rng, f.human_rest_sd);
  Gesture h, p;
  Stroke stroke;
  const double move = std::pow(tempo, f.move_exp);
  double first_t;  // duration of the human's first movement (out, or the stroke)
  V3 zh{0, 0, 0};
  if (ms.shape) {
    // 3w. letter size, then each control point (a rightwards = -y, b up = +z, leaning 5 % of b towards +x)
    const double size = ms.shape_size * rng.uniform(0.9, 1.1);
    for (int i = 0; i < ms.shape->n; ++i) {
      const V3 q{0.05 * ms.shape->b[i] * size, -ms.shape->a[i] * size, ms.shape->b[i] * size};
      stroke.p.push_back(rest + q + truncated_normal3(rng, f.via_sd));
    }
    stroke.index();
    stroke.t0 = 0.0;
    stroke.dur = stroke.cum.back() / ms.stroke_t * tempo;
    first_t = stroke.dur;
  } else {
    // 3. the human's goal: mean + sd * z_h, z_h ~ TN(1) per axis; 4. its gesture
    zh = truncated_normal3(rng, 1.0);
    h.rest = rest;
    h.goal = ms.human.goal + scale3(ms.human.goal_sd, zh);
    draw_gesture(rng, f, ms.human, 0.0, move, tempo, 1.0, &h);
    first_t = ms.human.out_t * move;
  }
  const double human_end = ms.shape ? stroke.dur : h.end();
  double last = human_end;
  if (!f.partner_copy) {
    // 5. partner tempo, onset delay and back delay
    const double g = f.partner_tempo.draw(rng);
    const double d = f.delay.draw(rng);
    const double d_back = f.delay.draw(rng);
    tr.partner_tempo = g;
    // 6. the partner's rest and goal: goal offset sd (beta z_h + sqrt(1 - beta^2) z_p), z_p ~ TN(1)
    p.rest = f.partner_rest + truncated_normal3(rng, f.partner_rest_sd);
    const V3 zp = truncated_normal3(rng, 1.0);
    const V3 b = ms.coupling, sd = ms.partner.goal_sd;
    p.goal = ms.partner.goal + V3{sd.x * (b.x * zh.x + std::sqrt(1.0 - b.x * b.x) * zp.x),
                                  sd.y * (b.y * zh.y + std::sqrt(1.0 - b.y * b.y) * zp.y),
                                  sd.z * (b.z * zh.z + std::sqrt(1.0 - b.z * b.z) * zp.z)};
    // 7. its gesture, starting d after its cue (the human's onset or arrival), durations times f g
    draw_gesture(rng, f, ms.partner, (f.cue_arrival ? first_t : 0.0) + d, move * g, tempo * g, f.partner_warp, &p);
    // the partner starts back no earlier than d_back after the human does
    if (h.returns && p.returns && h.t_back.t0 + d_back > p.t_back.t0) {
      p.hold_t += h.t_back.t0 + d_back - p.t_back.t0;
      p.t_back.t0 = h.t_back.t0 + d_back;
    }
    last = std::max(last, p.end());
  }
  // 8. how the clip ends: a rest, or inside the human's next movement
  const bool cut_end = rng.uniform() < f.p_cut_end;
  const V3 final_pose = ms.shape ? stroke.p.back() : (h.returns ? h.back.b : h.goal);
  Timing post{0, 1, 0, 0};
  V3 post_vec{0, 0, 0};
  double c1;
  if (cut_end) {
    const double gap = f.post_gap.draw(rng);
    const double phase = f.post_phase.draw(rng);
    post_vec = f.post_home * (rest - final_pose) + f.post_offset + truncated_normal3(rng, f.post_sd);
    post = Timing{last + gap, f.post_t * move, 0, 0};
    c1 = post.t0 + phase * post.dur;
  } else {
    c1 = last + f.end_rest.draw(rng);
  }
  const double c0 = cut_start ? start_draw * first_t : -start_draw;
  c1 = std::max(c1, c0 + kMinSamples / f.rate);  // at least 55 samples at the family's own rate
  // 9. this demo's noise scale
  const double nu = f.noise_scale.draw(rng);
  const double sd_h = rs.noise_sd * nu, sd_p = sd_h * f.partner_noise;

  tr.human_onset = -c0;
  tr.human_arrival = first_t - c0;
  tr.partner_onset = (f.partner_copy ? 0.0 : p.t_out.t0) - c0;
  tr.partner_arrival = (f.partner_copy ? first_t : p.t_out.t0 + p.t_out.dur) - c0;
  tr.partner_end = (f.partner_copy ? human_end : p.end()) - c0;
  tr.cut_start = cut_start;
  tr.cut_end = cut_end;
  tr.partner_returns = !f.partner_copy && p.returns && ms.partner.back_frac.lo >= 0.5;
  tr.human_rest = to_eigen(ms.shape ? stroke.p.front() : h.rest);
  tr.human_goal = to_eigen(ms.shape ? stroke.p.back() : h.goal);
  tr.partner_rest = f.partner_copy ? tr.human_rest : to_eigen(p.rest);
  tr.partner_goal = f.partner_copy ? tr.human_goal : to_eigen(p.goal);
  tr.noise_scale = nu;

  // 10. samples: t_k = k / rate (+ jitter after the first), both agents, noise h then r (x y z)
  const long last_k = static_cast<long>(std::floor((c1 - c0) * rs.rate + 1e-9));
  std::vector<double> t;
  std::vector<V3> hs, ps;
  for (long k = 0; k <= last_k; ++k) {
    double tk = static_cast<double>(k) / rs.rate;
    if (f.rate_jitter > 0 && k > 0) tk += rng.uniform(-f.rate_jitter, f.rate_jitter) / rs.rate;
    tk = round_um(tk);
    const double s = c0 + tk;
    V3 hw = ms.shape ? stroke.at(s) : h.at(s);
    if (cut_end) hw = hw + post.phase(s) * post_vec;
    const V3 pl = partner_frame(f, f.partner_copy ? hw : p.at(s));
    double n[6];
    for (double& v : n) v = rs.noise_sd > 0.0 ? rng.normal() : 0.0;
    t.push_back(tk);
    hs.push_back(hw + sd_h * V3{n[0], n[1], n[2]});
    ps.push_back(pl + sd_p * V3{n[3], n[4], n[5]});
  }
  // 11. tracker faults on the human: a spike, an offset segment, a dropout
  const int n_s = static_cast<int>(t.size());
  if (rng.uniform() < f.p_spike && n_s >= 3) {
    const int k = uniform_int(rng, 1, n_s - 2);
    const double mag = f.spike_mag.draw(rng);
    hs[static_cast<std::size_t>(k)] = hs[static_cast<std::size_t>(k)] + mag * unit_normal3(rng);
    tr.spikes = 1;
  }
  if (rng.uniform() < f.p_offset && n_s >= f.offset_len_hi + 2) {
    const int len = uniform_int(rng, f.offset_len_lo, f.offset_len_hi);
    const int k0 = uniform_int(rng, 1, n_s - len - 1);
    const double mag = f.offset_mag.draw(rng);
    const V3 off = mag * unit_normal3(rng);
    for (int k = k0; k < k0 + len; ++k) hs[static_cast<std::size_t>(k)] = hs[static_cast<std::size_t>(k)] + off;
    tr.offset_samples = len;
  }
  std::vector<char> keep(t.size(), 1);
  if (rng.uniform() < f.p_dropout && n_s >= f.dropout_len_hi + 5) {
    const int len = uniform_int(rng, f.dropout_len_lo, f.dropout_len_hi);
    const int k0 = uniform_int(rng, 2, n_s - len - 3);
    for (int k = k0; k < k0 + len; ++k) keep[static_cast<std::size_t>(k)] = 0;
    tr.dropped = len;
  }
  mf::apps::Demo& dm = out.demo;
  dm.id = padded_id(ms.label, index, rs.counts[static_cast<std::size_t>(m)]);
  dm.label = ms.label;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!keep[k]) continue;
    dm.t.push_back(t[k]);
    dm.h.emplace_back(round_um(hs[k].x), round_um(hs[k].y), round_um(hs[k].z));
    dm.r.emplace_back(round_um(ps[k].x), round_um(ps[k].y), round_um(ps[k].z));
  }
  return out;
}

}  // namespace

std::vector<std::string> family_names() {
  std::vector<std::string> v;
  for (const FamilySpec& f : all_families()) v.push_back(f.name);
  return v;
}

FamilyInfo family_info(const std::string& name) {
  const FamilySpec& f = find_family(name);
  FamilyInfo i;
  i.name = f.name;
  i.summary = f.summary;
  i.rate = f.rate;
  i.noise_sd = f.noise_sd;
  i.test_fraction = f.test_fraction;
  i.rate_jitter = f.rate_jitter;
  i.partner_copy = f.partner_copy;
  i.objects = f.objects;
  i.frame_translation = to_eigen(f.frame);
  i.human_shoulder = to_eigen(f.human_shoulder);
  i.partner_shoulder = to_eigen(f.partner_shoulder);
  for (int m = 0; m < f.n_modes; ++m) {
    i.labels.push_back(f.modes[m].label);
    i.per_mode.push_back(f.modes[m].per_mode);
    i.coupling.push_back(to_eigen(f.modes[m].coupling));
    i.partner_returns.push_back(!f.partner_copy && f.modes[m].partner.back_t > 0 && f.modes[m].partner.back_frac.lo >= 0.5);
  }
  return i;
}

Eigen::Vector3d to_partner_frame(const FamilyInfo& f, const Eigen::Vector3d& p) {
  return {-(p.x() - f.frame_translation.x()), -(p.y() - f.frame_translation.y()), p.z() - f.frame_translation.z()};
}

void validate(const FamilyOptions& opt) {
  find_family(opt.family);
  if (opt.rate != 0 && (!(opt.rate >= 1.0 && opt.rate <= 1000.0)))
    throw apps::Error("--rate must be between 1 and 1000 Hz, got " + apps::fmt("%g", opt.rate));
  if (opt.per_mode < 0 || opt.per_mode > 1000)
    throw apps::Error("--per-mode must be between 1 and 1000, got " + std::to_string(opt.per_mode));
  if (opt.test_fraction > 1.0 || std::isnan(opt.test_fraction))
    throw apps::Error("--test-fraction must be in [0, 1], got " + apps::fmt("%g", opt.test_fraction));
  if (opt.noise_sd > 0.05 || std::isnan(opt.noise_sd))
    throw apps::Error("--noise must be in [0, 0.05] m, got " + apps::fmt("%g", opt.noise_sd));
}

std::vector<int> family_counts(const FamilyOptions& opt) { return resolve(opt).counts; }

int family_test_count(const FamilyOptions& opt, int n) {
  return static_cast<int>(std::floor(resolve(opt).test_fraction * static_cast<double>(n) + 0.5));
}

std::vector<FamilyDemo> synthesize_family(const FamilyOptions& opt) {
  validate(opt);
  const Resolved rs = resolve(opt);
  std::vector<FamilyDemo> out;
  for (int m = 0; m < rs.f->n_modes; ++m) {
    const int n = rs.counts[static_cast<std::size_t>(m)];
    Rng rng(opt.seed, family_stream(*rs.f, m, 0));
    const std::vector<double> tempo = stratified(rng, n, rs.f->tempo.lo, rs.f->tempo.hi);
    for (int i = 0; i < n; ++i) out.push_back(make_family_demo(rs, opt.seed, m, i, tempo[static_cast<std::size_t>(i)]));
  }
  return out;
}

FamilySplit split_family(const std::vector<FamilyDemo>& demos, const FamilyOptions& opt) {
  const Resolved rs = resolve(opt);
  FamilySplit s;
  for (const FamilyDemo& d : demos) {
    const int n = rs.counts[static_cast<std::size_t>(d.truth.mode)];
    const int n_test = static_cast<int>(std::floor(rs.test_fraction * static_cast<double>(n) + 0.5));
    (d.truth.index < n - n_test ? s.train : s.test).push_back(d.demo);
  }
  return s;
}

}  // namespace mf::synth
