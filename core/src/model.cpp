#include "motionflow/model.hpp"

namespace mf {

namespace format {
namespace {
// Slicing-by-8 tables: v[0] is the classic byte table; v[k][i] is the CRC of byte i followed by
// k zero bytes, so eight bytes are folded per step (8 KiB of constant tables).
struct CrcTable {
  std::uint32_t v[8][256];
  constexpr CrcTable() : v() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
      v[0][i] = c;
    }
    for (std::uint32_t i = 0; i < 256; ++i)
      for (int k = 1; k < 8; ++k) v[k][i] = (v[k - 1][i] >> 8) ^ v[0][v[k - 1][i] & 0xFFu];
  }
};
constexpr CrcTable kCrcTable{};
}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  const auto& t = kCrcTable.v;
  for (; size >= 8; size -= 8, p += 8) {
    const std::uint32_t lo = c ^ (static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                                  (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24));
    c = t[7][lo & 0xFFu] ^ t[6][(lo >> 8) & 0xFFu] ^ t[5][(lo >> 16) & 0xFFu] ^ t[4][lo >> 24] ^ t[3][p[4]] ^ t[2][p[5]] ^
        t[1][p[6]] ^ t[0][p[7]];
  }
  for (; size > 0; --size, ++p) c = t[0][(c ^ *p) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}
}  // namespace format

namespace detail {

const char* section_name(std::uint32_t id) noexcept {
  const format::SectionSpec* s = format::section_spec(id);
  return s ? s->name : "?";
}

Status check_container(const unsigned char* b, std::size_t size, std::uint32_t scalar_bytes,
                       const std::uint32_t* capacities, SectionRef* refs, LoadDiagnostics* diag) noexcept {
  using namespace format;
  // Little-endian host only (every supported target is).
  const std::uint32_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  if (first != 1) return Status::kModelBadHeader;

  if (size < kHeaderSize) return fail(diag, Status::kModelTooSmall, 0, -1, kHeaderSize, size);
  if (std::memcmp(b + kOffMagic, kMagic, sizeof kMagic) != 0) return Status::kModelBadMagic;
  const std::uint32_t version = read_u32(b + kOffVersion);
  if (version != kVersion) return fail(diag, Status::kModelBadVersion, 0, -1, kVersion, version);
  const std::uint32_t sbytes = read_u32(b + kOffScalarBytes);
  if (sbytes != scalar_bytes) return fail(diag, Status::kModelBadScalar, 0, -1, scalar_bytes, sbytes);
  if (read_u32(b + kOffHeaderSize) != kHeaderSize || read_u32(b + kOffFlags) != 0)
    return fail(diag, Status::kModelBadHeader, 0, -1, kHeaderSize, read_u32(b + kOffHeaderSize));
  const std::uint64_t fsize = read_u64(b + kOffFileSize);
  if (fsize != size) return fail(diag, Status::kModelSizeMismatch, 0, -1, fsize, size);

  // Capacities before the CRC: bytes for another preset are refused without a pass over them.
  for (int i = 0; i < kCapacitySlots; ++i) {
    const std::uint32_t want = i < kCapacityFieldCount ? capacities[i] : 0u;
    const std::uint32_t got = read_u32(b + kOffCapacities + 4 * i);
    if (got != want) {
      if (diag) diag->capacity_field = i;
      return fail(diag, Status::kModelCapacityMismatch, 0, i, want, got);
    }
  }

  // CRC over the whole file with the CRC field read as zero.
  const unsigned char zero[4] = {0, 0, 0, 0};
  std::uint32_t crc = crc32(b, kOffCrc);
  crc = crc32(zero, 4, crc);
  crc = crc32(b + kOffCrc + 4, size - (kOffCrc + 4), crc);
  const std::uint32_t stored = read_u32(b + kOffCrc);
  if (crc != stored) return fail(diag, Status::kModelBadCrc, 0, -1, crc, stored);

  const std::uint32_t n = read_u32(b + kOffSectionCount);
  if (n == 0 || n > kMaxSections) return fail(diag, Status::kModelBadSectionTable, 0, -1, kMaxSections, n);
  const std::uint64_t table_end = kHeaderSize + static_cast<std::uint64_t>(n) * kEntrySize;
  if (table_end > size) return fail(diag, Status::kModelBadSectionTable, 0, -1, table_end, size);

  for (int i = 0; i <= kSectionIdMax; ++i) refs[i] = SectionRef{};
  std::uint64_t starts[kMaxSections], ends[kMaxSections];
  std::uint32_t ids[kMaxSections];
  for (std::uint32_t i = 0; i < n; ++i) {
    const unsigned char* e = b + kHeaderSize + i * kEntrySize;
    const std::uint32_t id = read_u32(e);
    const std::uint32_t elem = read_u32(e + 4);
    const std::uint64_t off = read_u64(e + 8);
    const std::uint64_t sz = read_u64(e + 16);
    if (id < 1 || id > static_cast<std::uint32_t>(kSectionIdMax) || refs[id].present)
      return fail(diag, Status::kModelBadSectionTable, id, static_cast<int>(i));
    if (elem != 1 && elem != 4 && elem != 8) return fail(diag, Status::kModelSectionSize, id, static_cast<int>(i));
    const std::uint32_t align = section_spec(id)->align;
    if (off % align != 0) return fail(diag, Status::kModelSectionMisaligned, id, static_cast<int>(i), align, off % align);
    if (off < table_end || off > size || sz > size - off || sz % elem != 0)
      return fail(diag, Status::kModelSectionOutOfRange, id, static_cast<int>(i), size, off + sz);
    refs[id].offset = off;
    refs[id].size = sz;
    refs[id].elem = elem;
    refs[id].present = true;
    starts[i] = off;
    ends[i] = off + sz;
    ids[i] = id;
  }
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j)
      if (starts[i] < ends[j] && starts[j] < ends[i] && ends[i] > starts[i] && ends[j] > starts[j])
        return fail(diag, Status::kModelSectionOverlap, ids[j], static_cast<int>(j));
  return Status::kOk;
}

}  // namespace detail
}  // namespace mf
