// Heap allocations on the hot path, counted by the tests' malloc interposer (tests/alloc).
//
// Counting is per thread (ThreadAllocCount), so Cyclone's own threads (receive,
// delivery, timed events) do not disturb the numbers of the thread under test.
// Domain ids 141..149; loopback configuration forced.
#include <catch2/catch.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "alloc/alloc_counter.hpp"
#include "motionflow/dds/dds.hpp"

using Count = mf::test::ThreadAllocCount;

namespace mfd = mf::dds;
using mfd::msg::JointTrajectory;
using mfd::msg::PointStamped;

namespace {
constexpr std::int64_t kSecond = 1'000'000'000LL;
}

TEST_CASE("the interposer sees allocations", "[dds][alloc]") {
  Count c;
  std::unique_ptr<int> p(new int(3));
  std::vector<double> v(100);
  CHECK(c.stop() == 2);
}

TEST_CASE("converters and validation allocate nothing", "[dds][alloc]") {
  auto jb = std::make_unique<mfd::JointTrajectoryBuffer>();
  mfd::PointStampedBuffer pb;
  mfd::IntentionBuffer ib;
  mfd::NodeStatusBuffer sb;
  std::vector<std::string> store;
  for (int j = 0; j < mfd::kMaxJoints; ++j) store.push_back(std::string(64, static_cast<char>('a' + j)));
  std::vector<const char*> names;
  for (const std::string& s : store) names.push_back(s.c_str());
  std::vector<double> vals(mfd::kMaxJoints * mfd::kMaxPoints, 0.5);
  std::vector<double> too_many(17 * 4, 0.5);
  double probs[mfd::kMaxClusters];
  for (double& p : probs) p = 1.0 / mfd::kMaxClusters;

  Count c;
  mfd::PlanView v;
  v.joints = mfd::kMaxJoints;
  v.points = mfd::kMaxPoints;
  v.joint_names = names.data();
  v.positions = vals.data();
  v.velocities = vals.data();
  v.accelerations = vals.data();
  v.dt_s = 0.01;
  const bool plan_ok = jb->fill(1.0, "base", v).ok();
  const bool plan_valid = mfd::validate(jb->msg()).ok();
  mfd::PlanView bad = v;
  bad.joints = 17;
  bad.positions = too_many.data();
  const bool plan_refused = jb->fill(1.0, "base", bad).code() == mfd::Errc::kCapacityExceeded;
  const bool point_ok = pb.fill(1.5, 1, 2, 3, "world").ok();
  mfd::HandSample hs;
  const bool hand_ok = mfd::to_hand_sample(pb.msg(), hs).ok();
  mfd::IntentionView iv;
  iv.probabilities = probs;
  iv.clusters = mfd::kMaxClusters;
  iv.most_likely = 3;
  iv.model_id = "model";
  const bool int_ok = ib.fill(iv).ok() && mfd::validate(ib.msg()).ok();
  mfd::NodeStatusView sv;
  sv.message = "a status message";
  const bool st_ok = sb.fill(sv).ok() && mfd::validate(sb.msg()).ok();
  const std::size_t n = c.stop();
  CHECK(plan_ok);
  CHECK(plan_valid);
  CHECK(plan_refused);
  CHECK(point_ok);
  CHECK(hand_ok);
  CHECK(int_ok);
  CHECK(st_ok);
  CHECK(n == 0);
}

namespace {
// Allocations of this thread per take() once the reader's slots are warm, and per write().
template <typename T, typename Fill>
void measure(int domain, const char* topic, Fill fill, double& per_write, std::size_t& first_take, std::size_t& per_take_steady) {
  REQUIRE(mfd::set_loopback_env(domain));
  const std::string cfg = mfd::loopback_config(domain);
  mfd::Participant p(domain, cfg.c_str());
  REQUIRE(p);
  mfd::Writer<T> w(p, topic, mfd::QosProfile::reliable_latest(16));
  mfd::Reader<T> r(p, topic, mfd::QosProfile::reliable_latest(16), 4);
  REQUIRE(w.wait_for_readers(1, 5 * kSecond));
  const int kRounds = 50;
  std::size_t writes = 0, takes = 0;
  for (int i = 0; i < kRounds + 5; ++i) {
    const T& m = fill(i);
    Count cw;
    REQUIRE(w.write(m));
    const std::size_t nw = cw.stop();
    REQUIRE(r.wait(5 * kSecond));
    Count ct;
    const bool ok = r.take().ok();
    const std::size_t nt = ct.stop();
    REQUIRE(ok);
    REQUIRE(r.count() == 1);
    if (i == 0) first_take = nt;
    if (i >= 5) {  // after warm-up: every slot the reader uses has seen this message shape
      writes += nw;
      takes += nt;
    }
  }
  per_write = static_cast<double>(writes) / kRounds;
  per_take_steady = takes;
}
}  // namespace

TEST_CASE("Reader::take into preallocated samples allocates nothing in steady state", "[dds][alloc]") {
  double pw = 0;
  std::size_t first = 0, pt = 0;
  mfd::PointStampedBuffer pb;
  measure<PointStamped>(141, "rt/test/alloc_hand", [&](int i) -> const PointStamped& {
    REQUIRE(pb.fill(i, 0.1 * i, 0, 0, "world"));
    return pb.msg();
  }, pw, first, pt);
  WARN("PointStamped: " << pw << " allocations per write (Cyclone), " << first << " in the first take, " << pt
                        << " in 50 steady-state takes");
  CHECK(pt == 0);

  auto jb = std::make_unique<mfd::JointTrajectoryBuffer>();
  const char* names[7] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
  std::vector<double> pos(7 * 50, 0.25), vel(7 * 50, 0.5);
  measure<JointTrajectory>(142, "rt/test/alloc_plan", [&](int i) -> const JointTrajectory& {
    mfd::PlanView v;
    v.joints = 7;
    v.points = 50;
    v.joint_names = names;
    v.positions = pos.data();
    v.velocities = vel.data();
    v.dt_s = 0.04;
    REQUIRE(jb->fill(i, "base", v));
    return jb->msg();
  }, pw, first, pt);
  WARN("JointTrajectory 7x50: " << pw << " allocations per write (Cyclone), " << first << " in the first take, "
                                 << pt << " in 50 steady-state takes");
  CHECK(pt == 0);
}
