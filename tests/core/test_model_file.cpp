// Model file validation: every check has its own status code; bad bytes never crash and never
// change an already loaded model.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>

#include "motionflow/model.hpp"
#include "support/synthetic_model.hpp"

namespace {

using Cfg = mf::McuFloat;

std::vector<unsigned char> small_model_bytes() {
  const auto syn = mf::test::make_synthetic_model(2, Cfg::kClusterPoints, Cfg::kDemoPoints, Cfg::kSteps, Cfg::kVelWindow);
  return mf::apps::serialize_model(syn.model, mf::apps::Capacities::of<Cfg>("mcu"), 4);
}

void put32(std::vector<unsigned char>& b, std::size_t off, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[off + static_cast<std::size_t>(i)] = static_cast<unsigned char>(v >> (8 * i));
}
void put64(std::vector<unsigned char>& b, std::size_t off, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[off + static_cast<std::size_t>(i)] = static_cast<unsigned char>(v >> (8 * i));
}
void refresh_crc(std::vector<unsigned char>& b) {
  put32(b, mf::format::kOffCrc, 0);
  put32(b, mf::format::kOffCrc, mf::format::crc32(b.data(), b.size()));
}

// Section table entry index of a section id.
std::size_t entry_of(const std::vector<unsigned char>& b, mf::format::SectionId id) {
  const std::uint32_t n = mf::format::read_u32(b.data() + mf::format::kOffSectionCount);
  for (std::uint32_t i = 0; i < n; ++i)
    if (mf::format::read_u32(b.data() + mf::format::kHeaderSize + i * mf::format::kEntrySize) == static_cast<std::uint32_t>(id))
      return mf::format::kHeaderSize + i * mf::format::kEntrySize;
  FAIL("section not found");
  return 0;
}
std::size_t offset_of(const std::vector<unsigned char>& b, mf::format::SectionId id) {
  return static_cast<std::size_t>(mf::format::read_u64(b.data() + entry_of(b, id) + 8));
}

mf::Status load(const std::vector<unsigned char>& b, mf::Model<Cfg>* m, mf::LoadDiagnostics* d = nullptr) {
  mf::test::AlignedBytes a(b);
  return mf::load_model<Cfg>(a.data(), a.size, m, d);
}

}  // namespace

TEST_CASE("a written model loads and reports its contents", "[model]") {
  auto m = std::make_unique<mf::Model<Cfg>>();
  const auto b = small_model_bytes();
  mf::test::AlignedBytes a(b);
  REQUIRE(mf::load_model<Cfg>(a.data(), a.size, m.get()) == mf::Status::kOk);
  CHECK(m->valid);
  CHECK(m->num_clusters == 3);
  CHECK(m->num_demos == 6);
  CHECK(m->rate == 10.0);
  CHECK(std::string(m->cluster_label(1)) == "family1");
  CHECK(m->id != 0);
  // The views point into the bytes: nothing was copied.
  CHECK(reinterpret_cast<const unsigned char*>(m->cluster[0].X) >= a.data());
  CHECK(reinterpret_cast<const unsigned char*>(m->cluster[0].X) < a.data() + a.size);
}

TEST_CASE("the same model is rejected by another preset or scalar type", "[model]") {
  const auto b = small_model_bytes();
  mf::test::AlignedBytes a(b);
  auto md = std::make_unique<mf::Model<mf::McuDouble>>();
  CHECK(mf::load_model<mf::McuDouble>(a.data(), a.size, md.get()) == mf::Status::kModelBadScalar);
  auto ms = std::make_unique<mf::Model<mf::SbcFloat>>();
  mf::LoadDiagnostics d;
  CHECK(mf::load_model<mf::SbcFloat>(a.data(), a.size, ms.get(), &d) == mf::Status::kModelCapacityMismatch);
  CHECK(d.capacity_field == 1);  // window is the first capacity that differs
}

TEST_CASE("every truncation is rejected without crashing", "[model][bad-input]") {
  const auto b = small_model_bytes();
  auto m = std::make_unique<mf::Model<Cfg>>();
  std::vector<std::uint64_t> buf(b.size() / 8 + 2);
  auto* p = reinterpret_cast<unsigned char*>(buf.data());
  std::memcpy(p, b.data(), b.size());
  std::size_t rejected = 0;
  for (std::size_t len = 0; len < b.size(); ++len) {
    const mf::Status s = mf::load_model<Cfg>(p, len, m.get());
    if (s == (len < mf::format::kHeaderSize ? mf::Status::kModelTooSmall : mf::Status::kModelSizeMismatch)) ++rejected;
  }
  CHECK(rejected == b.size());
  CHECK_FALSE(m->valid);  // never filled by a failed load
}

TEST_CASE("single-bit flips anywhere are rejected", "[model][bad-input]") {
  const auto b = small_model_bytes();
  auto m = std::make_unique<mf::Model<Cfg>>();
  mf::test::AlignedBytes a(b);
  std::size_t rejected = 0, flips = 0;
  // One bit in every 7th byte over the whole file (each bit position is hit: 7 and 8 are coprime).
  for (std::size_t i = 0; i < b.size(); i += 7) {
    const int bit = static_cast<int>(i % 8);
    a.data()[i] ^= static_cast<unsigned char>(1u << bit);
    if (mf::load_model<Cfg>(a.data(), a.size, m.get()) != mf::Status::kOk) ++rejected;
    a.data()[i] ^= static_cast<unsigned char>(1u << bit);
    ++flips;
  }
  CHECK(rejected == flips);
  // Every bit of the header and the section table.
  const std::size_t table_end =
      mf::format::kHeaderSize + mf::format::read_u32(b.data() + mf::format::kOffSectionCount) * mf::format::kEntrySize;
  for (std::size_t i = 0; i < table_end; ++i)
    for (int bit = 0; bit < 8; ++bit) {
      a.data()[i] ^= static_cast<unsigned char>(1u << bit);
      CHECK(mf::load_model<Cfg>(a.data(), a.size, m.get()) != mf::Status::kOk);
      a.data()[i] ^= static_cast<unsigned char>(1u << bit);
    }
  REQUIRE(mf::load_model<Cfg>(a.data(), a.size, m.get()) == mf::Status::kOk);
}

TEST_CASE("each structural defect has its own status code (with a valid CRC)", "[model][bad-input]") {
  using mf::Status;
  using mf::format::SectionId;
  const auto good = small_model_bytes();
  auto m = std::make_unique<mf::Model<Cfg>>();
  auto expect = [&](std::vector<unsigned char> b, Status want) {
    refresh_crc(b);
    CHECK(load(b, m.get()) == want);
  };
  SECTION("magic") {
    auto b = good;
    b[0] = 'X';
    expect(b, Status::kModelBadMagic);
  }
  SECTION("version") {
    auto b = good;
    put32(b, mf::format::kOffVersion, mf::format::kVersion + 1);
    expect(b, Status::kModelBadVersion);
  }
  SECTION("scalar") {
    auto b = good;
    put32(b, mf::format::kOffScalarBytes, 8);
    expect(b, Status::kModelBadScalar);
  }
  SECTION("header size") {
    auto b = good;
    put32(b, mf::format::kOffHeaderSize, 64);
    expect(b, Status::kModelBadHeader);
  }
  SECTION("crc") {
    auto b = good;
    b[b.size() - 1] ^= 0x40;
    CHECK(load(b, m.get()) == Status::kModelBadCrc);
  }
  SECTION("each capacity") {
    for (int i = 0; i < mf::kCapacityFieldCount; ++i) {
      auto b = good;
      put32(b, mf::format::kOffCapacities + 4u * static_cast<unsigned>(i), Cfg::capacity(i) + 1);
      refresh_crc(b);
      mf::LoadDiagnostics d;
      CHECK(load(b, m.get(), &d) == Status::kModelCapacityMismatch);
      CHECK(d.capacity_field == i);
    }
  }
  SECTION("section count") {
    auto b = good;
    put32(b, mf::format::kOffSectionCount, 1000);
    expect(b, Status::kModelBadSectionTable);
    put32(b, mf::format::kOffSectionCount, 0);
    expect(b, Status::kModelBadSectionTable);
  }
  SECTION("duplicate section id") {
    auto b = good;
    put32(b, entry_of(b, SectionId::kParams), static_cast<std::uint32_t>(SectionId::kCounts));
    expect(b, Status::kModelBadSectionTable);
  }
  SECTION("section out of range") {
    auto b = good;
    put64(b, entry_of(b, SectionId::kDemoGp) + 16, b.size());
    expect(b, Status::kModelSectionOutOfRange);
    b = good;
    put64(b, entry_of(b, SectionId::kDemoGp) + 8, std::uint64_t(1) << 62);
    expect(b, Status::kModelSectionOutOfRange);
    b = good;
    put64(b, entry_of(b, SectionId::kDemoGp) + 8, ~std::uint64_t(63));  // offset + size overflows
    expect(b, Status::kModelSectionOutOfRange);
  }
  SECTION("overlapping sections") {
    auto b = good;
    put64(b, entry_of(b, SectionId::kParams) + 8, offset_of(b, SectionId::kCounts));
    expect(b, Status::kModelSectionOverlap);
  }
  SECTION("misaligned section") {
    auto b = good;
    put64(b, entry_of(b, SectionId::kParams) + 8, offset_of(b, SectionId::kParams) + 8);
    expect(b, Status::kModelSectionMisaligned);
  }
  SECTION("missing section") {
    auto b = good;
    put32(b, entry_of(b, SectionId::kDemoGp), 31 /* unknown id */);
    expect(b, Status::kModelBadSectionTable);
    // Drop the last entry (labels) from the table.
    b = good;
    put32(b, mf::format::kOffSectionCount, mf::format::read_u32(b.data() + mf::format::kOffSectionCount) - 1);
    expect(b, Status::kModelSectionMissing);
  }
  SECTION("section of the wrong size") {
    auto b = good;
    put64(b, entry_of(b, SectionId::kClusterSizes) + 16, 4);
    expect(b, Status::kModelSectionSize);
  }
  SECTION("counts beyond capacity") {
    auto b = good;
    put32(b, offset_of(b, SectionId::kCounts) + 4 * mf::format::kNumClusters, Cfg::kClusters + 1);
    expect(b, Status::kModelBadCounts);
    b = good;
    put32(b, offset_of(b, SectionId::kClusterSizes), Cfg::kClusterPoints + 1);
    expect(b, Status::kModelBadCounts);
    b = good;
    put32(b, offset_of(b, SectionId::kDemoCluster), 7);
    expect(b, Status::kModelBadCounts);
  }
  SECTION("non-finite value") {
    auto b = good;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(b.data() + offset_of(b, SectionId::kClusterGp) + 4 * 5, &nan, 4);
    expect(b, Status::kModelNonFinite);
    b = good;
    const double inf = std::numeric_limits<double>::infinity();
    std::memcpy(b.data() + offset_of(b, SectionId::kParams) + 8 * mf::format::kRate, &inf, 8);
    expect(b, Status::kModelNonFinite);
  }
  SECTION("bad parameter") {
    auto b = good;
    const double neg = -1.0;
    std::memcpy(b.data() + offset_of(b, SectionId::kParams) + 8 * mf::format::kGpLengthscale, &neg, 8);
    expect(b, Status::kModelBadParameter);
  }
  SECTION("non-positive Cholesky diagonal") {
    auto b = good;
    const float zero = 0.0f;
    // L(0,0) of cluster 0 sits after X and alpha (2 N D scalars).
    std::memcpy(b.data() + offset_of(b, SectionId::kClusterGp) + 4 * (2 * Cfg::kClusterPoints * 3), &zero, 4);
    expect(b, Status::kModelBadCholesky);
  }
}

TEST_CASE("a failed load leaves an already loaded model untouched", "[model][bad-input]") {
  const auto b = small_model_bytes();
  mf::test::AlignedBytes a(b);
  auto m = std::make_unique<mf::Model<Cfg>>();
  REQUIRE(mf::load_model<Cfg>(a.data(), a.size, m.get()) == mf::Status::kOk);
  auto snap = std::make_unique<mf::Model<Cfg>>(*m);
  auto bad = b;
  bad[200] ^= 1;
  mf::test::AlignedBytes ab(bad);
  CHECK(mf::load_model<Cfg>(ab.data(), ab.size, m.get()) == mf::Status::kModelBadCrc);
  CHECK(std::memcmp(static_cast<const void*>(snap.get()), static_cast<const void*>(m.get()), sizeof(*m)) == 0);
  // Unaligned bytes are refused rather than read misaligned.
  CHECK(mf::load_model<Cfg>(a.data() + 4, a.size, m.get()) == mf::Status::kModelUnaligned);
}

namespace {

// The bundled MCU fixture: a real trainer output, with the planning sections (every params
// entry is read), for Cfg.
std::vector<unsigned char> fixture_model_bytes() {
  std::ifstream f(std::string(MF_SOURCE_DIR) + "/fixtures/models/manipulator-x-mcu-float.mfm", std::ios::binary);
  std::vector<unsigned char> b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  REQUIRE(b.size() > 1000);
  return b;
}

void put_param(std::vector<unsigned char>& b, int field, double v) {
  std::memcpy(b.data() + offset_of(b, mf::format::SectionId::kParams) + 8 * static_cast<std::size_t>(field), &v, 8);
  refresh_crc(b);
}

}  // namespace

TEST_CASE("every params entry out of its stated range is refused, naming it, its value and its range",
          "[model][bad-input][params]") {
  using mf::Status;
  const auto good = fixture_model_bytes();
  auto m = std::make_unique<mf::Model<Cfg>>();
  REQUIRE(load(good, m.get()) == Status::kOk);
  REQUIRE(m->has_planning);  // so that the planning entries are checked too
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int refused = 0;
  for (const mf::format::ParamRange& r : mf::format::kParamRanges) {
    const double width = r.hi - r.lo;
    const double candidates[] = {1e-300, 1e300, -1e300, -1.0, 0.0, nan, r.lo - 1e-3 * (width > 0 ? width : 1.0),
                                 r.hi + 1e-3 * (width > 0 ? width : 1.0), r.integer ? r.lo + 0.5 : r.lo};
    for (double v : candidates) {
      const bool whole = v == std::floor(v);
      if (v >= r.lo && v <= r.hi && (!r.integer || whole)) continue;  // inside the range
      INFO("params[" << r.field << "] " << r.name << " = " << v << ", range [" << r.lo << ", " << r.hi << "]");
      auto b = good;
      put_param(b, r.field, v);
      mf::LoadDiagnostics d;
      const Status s = load(b, m.get(), &d);
      CHECK(s == (std::isnan(v) ? Status::kModelNonFinite : Status::kModelBadParameter));
      CHECK(d.section == static_cast<std::uint32_t>(mf::format::SectionId::kParams));
      CHECK(d.index == r.field);
      REQUIRE(d.what != nullptr);
      CHECK(std::string(d.what) == r.name);
      CHECK((std::isnan(v) ? std::isnan(d.value) : d.value == v));
      CHECK(d.lo == r.lo);
      CHECK(d.hi == r.hi);
      ++refused;
    }
  }
  CHECK(refused > 5 * mf::format::kParamRangeCount);
  // The examples of the issue: a rate of 1e-300 or 1e300 Hz, a lengthscale of 1e300.
  for (double rate : {1e-300, 1e300}) {
    auto b = good;
    put_param(b, mf::format::kRate, rate);
    mf::LoadDiagnostics d;
    CHECK(load(b, m.get(), &d) == Status::kModelBadParameter);
    CHECK(std::string(d.what) == "rate");
  }
  {
    auto b = good;
    put_param(b, mf::format::kGpLengthscale, 1e300);
    mf::LoadDiagnostics d;
    CHECK(load(b, m.get(), &d) == Status::kModelBadParameter);
    CHECK(std::string(d.what) == "gp_lengthscale");
  }
}

TEST_CASE("the rules between params entries and the reserved entries are checked", "[model][bad-input][params]") {
  using mf::Status;
  const auto good = fixture_model_bytes();
  auto m = std::make_unique<mf::Model<Cfg>>();
  mf::LoadDiagnostics d;
  SECTION("a reserved entry is 0") {
    auto b = good;
    put_param(b, 50, 1.0);
    CHECK(load(b, m.get(), &d) == Status::kModelBadParameter);
    CHECK(d.index == 50);
    CHECK(std::string(d.what) == "reserved");
  }
  SECTION("the window fits the preset") {
    auto b = good;
    put_param(b, mf::format::kWindowDefault, Cfg::kWindow + 1);
    CHECK(load(b, m.get(), &d) == Status::kModelBadParameter);
    CHECK(d.hi == Cfg::kWindow);
  }
  SECTION("the data-to-robot rotation is orthonormal") {
    auto b = good;
    put_param(b, mf::format::kDataToRobotR, 0.5);
    CHECK(load(b, m.get(), &d) == Status::kModelBadParameter);
    CHECK(std::string(d.what).find("data_to_robot_R") == 0);
  }
}

TEST_CASE("stored values beyond their stated bounds are refused, naming the section and the element",
          "[model][bad-input][params]") {
  using mf::Status;
  using mf::format::SectionId;
  const auto good = fixture_model_bytes();
  auto m = std::make_unique<mf::Model<Cfg>>();
  mf::LoadDiagnostics d;
  auto put_float = [](std::vector<unsigned char>& b, std::size_t off, float v) {
    std::memcpy(b.data() + off, &v, 4);
    refresh_crc(b);
  };
  SECTION("a GP weight of 1e38 (the mutated model that made a distance NaN)") {
    auto b = good;
    const std::size_t alpha0 = offset_of(b, SectionId::kClusterGp) + 4 * (Cfg::kClusterPoints * 3);
    put_float(b, alpha0 + 4, 1e38f);
    CHECK(load(b, m.get(), &d) == Status::kModelValueOutOfRange);
    CHECK(d.section == static_cast<std::uint32_t>(SectionId::kClusterGp));
    CHECK(d.index == Cfg::kClusterPoints * 3 + 1);
    CHECK(std::string(d.what) == "cluster_gp");
    CHECK(d.value == static_cast<double>(1e38f));
    CHECK(d.hi == mf::format::kMaxValue);
    // At the bound itself it is the GP checks' business, not this one's.
    auto at = good;
    put_float(at, alpha0 + 4, 1e9f);
    CHECK(load(at, m.get(), &d) != Status::kModelValueOutOfRange);
  }
  SECTION("a demo duration beyond kMaxDuration") {
    auto b = good;
    put_float(b, offset_of(b, SectionId::kDemoTiming) + 4 * 1, 1e7f);
    CHECK(load(b, m.get(), &d) == Status::kModelBadParameter);
    CHECK(d.section == static_cast<std::uint32_t>(SectionId::kDemoTiming));
    CHECK(d.index == 0);
    CHECK(std::string(d.what).find("demo_timing motion duration") == 0);
    b = good;
    put_float(b, offset_of(b, SectionId::kDemoTiming), -1.0f);
    CHECK(load(b, m.get(), &d) == Status::kModelBadParameter);
    CHECK(std::string(d.what).find("demo_timing onset") == 0);
  }
  SECTION("a joint limit beyond kMaxJointLimit") {
    auto b = good;
    const auto* types = reinterpret_cast<const std::uint32_t*>(b.data() + offset_of(b, SectionId::kChainTypes));
    int f = 0;
    while (types[f] == 0) ++f;  // the first joint
    put_float(b, offset_of(b, SectionId::kChainData) + 4 * static_cast<std::size_t>(f * mf::format::kChainStride + mf::format::kChainLower),
              -2e3f);
    CHECK(load(b, m.get(), &d) == Status::kModelBadChain);
    CHECK(d.index == f);
    CHECK(std::string(d.what) == "joint limit");
  }
}

TEST_CASE("crc32 is the IEEE CRC-32 at every length and split", "[model]") {
  const char* check = "123456789";
  CHECK(mf::format::crc32(check, 9) == 0xCBF43926u);
  // Against the bitwise definition, for every length 0..40 and every split point.
  unsigned char buf[40];
  for (int i = 0; i < 40; ++i) buf[i] = static_cast<unsigned char>(i * 37 + 11);
  auto bitwise = [](const unsigned char* p, std::size_t n) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < n; ++i) {
      c ^= p[i];
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    }
    return c ^ 0xFFFFFFFFu;
  };
  for (std::size_t n = 0; n <= 40; ++n) {
    const std::uint32_t want = bitwise(buf, n);
    CHECK(mf::format::crc32(buf, n) == want);
    for (std::size_t k = 0; k <= n; ++k) CHECK(mf::format::crc32(buf + k, n - k, mf::format::crc32(buf, k)) == want);
  }
}
