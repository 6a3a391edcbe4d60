// The model format described once (format::kSections, model_format.hpp): this test build adds
// a dummy section the way a new section is added (MF_MODEL_TEST_SECTION: a SectionId and a
// kSections entry, the writer's case, a Model field) and round-trips it through the writer and
// the loader, whose presence, size and value checks come from the table alone. The binary is
// built from its own copies of the loader and the writer (tests/model_format/CMakeLists.txt), so no
// other target sees the extra section.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "motionflow/model.hpp"
#include "support/synthetic_model.hpp"

#ifndef MF_MODEL_TEST_SECTION
#error "test_model_section.cpp is built with MF_MODEL_TEST_SECTION (tests/model_format/CMakeLists.txt)"
#endif

namespace {

namespace fmt = mf::format;

// The section table entry (byte offset in the file) of a section id; 0 if it has none.
std::size_t entry_of(const std::vector<unsigned char>& b, fmt::SectionId id) {
  const std::uint32_t n = fmt::read_u32(b.data() + fmt::kOffSectionCount);
  for (std::uint32_t i = 0; i < n; ++i)
    if (fmt::read_u32(b.data() + fmt::kHeaderSize + i * fmt::kEntrySize) == static_cast<std::uint32_t>(id))
      return fmt::kHeaderSize + i * fmt::kEntrySize;
  return 0;
}

void refresh_crc(std::vector<unsigned char>& b) {
  std::memset(b.data() + fmt::kOffCrc, 0, 4);
  const std::uint32_t c = fmt::crc32(b.data(), b.size());
  for (int i = 0; i < 4; ++i) b[fmt::kOffCrc + static_cast<std::size_t>(i)] = static_cast<unsigned char>(c >> (8 * i));
}

template <class Cfg>
void round_trip(int scalar_bytes, const char* preset) {
  using T = typename Cfg::Scalar;
  auto syn = mf::test::make_synthetic_model(2, Cfg::kClusterPoints, Cfg::kDemoPoints, Cfg::kSteps, Cfg::kVelWindow);
  const int n = 2 * Cfg::kClusters;
  for (int i = 0; i < n; ++i) syn.model.test_section.push_back(0.25 * i - 1.0);
  std::vector<unsigned char> b = mf::apps::serialize_model(syn.model, mf::apps::Capacities::of<Cfg>(preset), scalar_bytes);

  // The writer laid it out from the table entry: its element size, alignment and size.
  const std::size_t e = entry_of(b, fmt::SectionId::kTestSection);
  REQUIRE(e != 0);
  const fmt::SectionSpec& spec = fmt::section_spec(fmt::SectionId::kTestSection);
  CHECK(fmt::read_u32(b.data() + e + 4) == static_cast<std::uint32_t>(scalar_bytes));
  CHECK(fmt::read_u64(b.data() + e + 8) % spec.align == 0);
  CHECK(fmt::read_u64(b.data() + e + 16) == static_cast<std::uint64_t>(n) * static_cast<std::uint64_t>(scalar_bytes));

  // The loader binds it, with the values written.
  auto m = std::make_unique<mf::Model<Cfg>>();
  {
    mf::test::AlignedBytes a(b);
    REQUIRE(mf::load_model<Cfg>(a.data(), a.size, m.get()) == mf::Status::kOk);
    REQUIRE(m->test_section != nullptr);
    for (int i = 0; i < n; ++i) CHECK(m->test_section[i] == static_cast<T>(0.25 * i - 1.0));
  }

  // ... and checks it as the table says: its values (finite, at most kMaxValue), its size.
  {
    std::vector<unsigned char> bad = b;
    const auto off = static_cast<std::size_t>(fmt::read_u64(bad.data() + e + 8));
    const T nan = std::numeric_limits<T>::quiet_NaN();
    std::memcpy(bad.data() + off + 3 * sizeof(T), &nan, sizeof(T));
    refresh_crc(bad);
    mf::test::AlignedBytes a(bad);
    mf::LoadDiagnostics d;
    CHECK(mf::load_model<Cfg>(a.data(), a.size, m.get(), &d) == mf::Status::kModelNonFinite);
    CHECK(d.section == static_cast<std::uint32_t>(fmt::SectionId::kTestSection));
    CHECK(d.index == 3);
    CHECK(std::string(d.what) == "test_section");
  }
  {
    std::vector<unsigned char> bad = b;
    const std::uint64_t size = fmt::read_u64(bad.data() + e + 16) - static_cast<std::uint64_t>(scalar_bytes);
    for (int i = 0; i < 8; ++i) bad[e + 16 + static_cast<std::size_t>(i)] = static_cast<unsigned char>(size >> (8 * i));
    refresh_crc(bad);
    mf::test::AlignedBytes a(bad);
    mf::LoadDiagnostics d;
    CHECK(mf::load_model<Cfg>(a.data(), a.size, m.get(), &d) == mf::Status::kModelSectionSize);
    CHECK(d.section == static_cast<std::uint32_t>(fmt::SectionId::kTestSection));
  }
  // It is a recognition section: a file without it is refused, naming it (its entry is the
  // table's last: the file's section count one less leaves it out).
  {
    std::vector<unsigned char> bad = b;
    const std::uint32_t count = fmt::read_u32(bad.data() + fmt::kOffSectionCount);
    REQUIRE(e == fmt::kHeaderSize + (count - 1) * fmt::kEntrySize);
    for (int i = 0; i < 4; ++i)
      bad[fmt::kOffSectionCount + static_cast<std::size_t>(i)] = static_cast<unsigned char>((count - 1) >> (8 * i));
    refresh_crc(bad);
    mf::test::AlignedBytes a(bad);
    mf::LoadDiagnostics d;
    CHECK(mf::load_model<Cfg>(a.data(), a.size, m.get(), &d) == mf::Status::kModelSectionMissing);
    CHECK(d.section == static_cast<std::uint32_t>(fmt::SectionId::kTestSection));
  }
}

}  // namespace

TEST_CASE("a section added to the format's table round-trips through the writer and the loader", "[model]") {
  STATIC_REQUIRE(fmt::kSectionIdMax == static_cast<int>(fmt::SectionId::kTestSection));
  round_trip<mf::McuFloat>(4, "mcu");
  round_trip<mf::McuDouble>(8, "mcu");
}
