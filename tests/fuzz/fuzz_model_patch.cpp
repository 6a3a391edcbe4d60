// libFuzzer target: small edits of full-size model files (docs/fixtures.md, "Fuzzing").
//
// Mutating a 2-4 MB sbc model byte-wise tries almost nothing per second (each execution copies,
// checksums and validates megabytes, and nearly every byte is a GP value whose only check is its
// magnitude). Here the base models are read once (MF_FUZZ_BASE_MODELS: ':'-separated paths,
// read at start-up into 64-byte aligned buffers) and each input is a list of edits aimed at the
// structure:
//   byte 0     base model (modulo their number); bit 7 set: leave the CRC field stale
//   then up to kMaxEdits edits of
//     u8  where   0: header and section table; 1..21: the section of that id (the whole file
//                 when the base has none); else the whole file
//     u32 offset  little-endian, modulo the region's size
//     u8  n       1 + n % 16 bytes follow (cut at the region's end)
//     n bytes     written at region start + offset
// The CRC-32 field is updated incrementally (CRC-32 is affine in the bytes: O(n + log size) per
// edit), load_all runs (model_exercise.hpp), and the edits are undone. Cost per execution: the
// loader's own pass over the file (the one pass a controller makes at boot) and the model's use;
// no copy and no checksum of the file by the harness. A start-up self-test compares the
// incremental CRC with a full one (abort on a mismatch).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "model_exercise.hpp"

namespace {

namespace fmt = mf::format;

constexpr int kMaxEdits = 16;
constexpr int kMaxRun = 16;

// ---- CRC-32 arithmetic modulo the polynomial (as zlib's crc32_combine) -------------------------
constexpr std::uint32_t kPoly = 0xEDB88320u;  // reflected

std::uint32_t multmodp(std::uint32_t a, std::uint32_t b) {
  std::uint32_t m = 1u << 31, p = 0;
  for (;;) {
    if (a & m) {
      p ^= b;
      if ((a & (m - 1)) == 0) break;
    }
    m >>= 1;
    b = (b & 1) ? (b >> 1) ^ kPoly : b >> 1;
  }
  return p;
}

struct X2n {
  std::uint32_t v[32];
  X2n() {
    std::uint32_t p = 1u << 30;  // x^1
    v[0] = p;
    for (int n = 1; n < 32; ++n) v[n] = p = multmodp(p, p);
  }
};
const X2n kX2n;

// x^(8 n) modulo the polynomial: appending n zero bytes multiplies a pure CRC by it.
std::uint32_t zeros_operator(std::uint64_t n) {
  std::uint32_t p = 1u << 31;  // x^0
  unsigned k = 3;
  while (n) {
    if (n & 1) p = multmodp(kX2n.v[k & 31], p);
    n >>= 1;
    ++k;
  }
  return p;
}

struct Base {
  unsigned char* bytes = nullptr;  // the working copy (edited and restored in place)
  std::size_t size = 0;
  std::uint32_t crc = 0;           // the base's stored (valid) CRC
  std::uint64_t region_off[fmt::kSectionIdMax + 2] = {};
  std::uint64_t region_size[fmt::kSectionIdMax + 2] = {};
};
std::vector<Base> g_bases;

// CRC of the whole file (CRC field as zero) after changing `n` bytes at `off` from old to new:
// crc ^ (pure CRC of the difference, shifted past the rest of the file).
std::uint32_t crc_after_edit(std::uint32_t crc, std::size_t size, std::size_t off, const unsigned char* old_bytes,
                             const unsigned char* new_bytes, std::size_t n) {
  unsigned char d[kMaxRun] = {};
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t at = off + i;
    const bool crc_field = at >= fmt::kOffCrc && at < fmt::kOffCrc + 4;
    d[i] = crc_field ? 0 : static_cast<unsigned char>(old_bytes[i] ^ new_bytes[i]);
  }
  static const unsigned char kZero[kMaxRun] = {};
  const std::uint32_t pure = fmt::crc32(d, n) ^ fmt::crc32(kZero, n);
  return crc ^ multmodp(zeros_operator(size - off - n), pure);
}

void put_crc(unsigned char* b, std::uint32_t crc) {
  for (unsigned i = 0; i < 4; ++i) b[fmt::kOffCrc + i] = static_cast<unsigned char>(crc >> (8 * i));
}

bool read_base(const std::string& path, Base* out) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  std::vector<unsigned char> v;
  unsigned char chunk[65536];
  std::size_t got;
  while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0) v.insert(v.end(), chunk, chunk + got);
  std::fclose(f);
  if (v.size() < fmt::kHeaderSize) return false;
  out->size = v.size();
  out->bytes = static_cast<unsigned char*>(std::aligned_alloc(64, (v.size() + 63) / 64 * 64));
  std::memcpy(out->bytes, v.data(), v.size());
  out->crc = fmt::read_u32(out->bytes + fmt::kOffCrc);
  std::uint32_t n = fmt::read_u32(out->bytes + fmt::kOffSectionCount);
  if (fmt::kHeaderSize + static_cast<std::uint64_t>(n) * fmt::kEntrySize > v.size()) n = 0;
  for (int r = 0; r <= fmt::kSectionIdMax + 1; ++r) {
    out->region_off[r] = 0;
    out->region_size[r] = v.size();
  }
  out->region_size[0] = fmt::kHeaderSize + static_cast<std::uint64_t>(n) * fmt::kEntrySize;
  for (std::uint32_t i = 0; i < n; ++i) {
    const unsigned char* e = out->bytes + fmt::kHeaderSize + i * fmt::kEntrySize;
    const std::uint32_t id = fmt::read_u32(e);
    const std::uint64_t off = fmt::read_u64(e + 8), sz = fmt::read_u64(e + 16);
    if (id >= 1 && id <= static_cast<std::uint32_t>(fmt::kSectionIdMax) && sz > 0 && off <= v.size() && sz <= v.size() - off) {
      out->region_off[id] = off;
      out->region_size[id] = sz;
    }
  }
  return true;
}

// Start-up self-test: edits at the start, the CRC field, the middle and the end of each base.
void self_test(Base& b) {
  std::vector<unsigned char> copy(b.bytes, b.bytes + b.size);
  std::uint32_t crc = b.crc;
  const std::size_t offs[] = {0, fmt::kOffCrc - 2, b.size / 2, b.size - 5};
  for (std::size_t off : offs) {
    unsigned char nb[5] = {0x5a, 0xa5, 0xff, 0x00, 0x42};
    crc = crc_after_edit(crc, b.size, off, &copy[off], nb, 5);
    std::memcpy(&copy[off], nb, 5);
  }
  std::memset(&copy[fmt::kOffCrc], 0, 4);
  const std::uint32_t full = fmt::crc32(copy.data(), copy.size());
  if (full != crc) {
    std::fprintf(stderr, "fuzz_model_patch: incremental CRC %08x != full CRC %08x (self-test)\n", crc, full);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* env = std::getenv("MF_FUZZ_BASE_MODELS");
  if (env == nullptr || *env == '\0') {
    std::fprintf(stderr, "fuzz_model_patch: set MF_FUZZ_BASE_MODELS to ':'-separated model files\n");
    std::exit(2);
  }
  std::string list(env);
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t end = list.find(':', start);
    const std::string path = list.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!path.empty()) {
      Base b;
      if (!read_base(path, &b)) {
        std::fprintf(stderr, "fuzz_model_patch: %s: cannot read a model file\n", path.c_str());
        std::exit(2);
      }
      self_test(b);
      // The base itself must load for some preset (else the edits test nothing behind the checks).
      if (mf_fuzz::load_all(b.bytes, b.size) == 0) {
        std::fprintf(stderr, "fuzz_model_patch: %s: the base model does not load with this build\n", path.c_str());
        std::exit(2);
      }
      std::fprintf(stderr, "fuzz_model_patch: base %s, %zu bytes\n", path.c_str(), b.size);
      g_bases.push_back(b);
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  if (g_bases.empty()) std::exit(2);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  Base& b = g_bases[data[0] % g_bases.size()];
  const bool stale_crc = (data[0] & 0x80) != 0;
  struct Undo {
    std::size_t off, n;
    unsigned char old[kMaxRun];
  } undo[kMaxEdits];
  int edits = 0;
  std::uint32_t crc = b.crc;
  std::size_t p = 1;
  while (edits < kMaxEdits && p + 6 <= size) {
    const unsigned where = data[p];
    const int r = where <= static_cast<unsigned>(fmt::kSectionIdMax) ? static_cast<int>(where) : fmt::kSectionIdMax + 1;
    const std::uint64_t rsize = b.region_size[r];
    const std::uint64_t off = b.region_off[r] + fmt::read_u32(data + p + 1) % rsize;
    std::size_t n = 1 + data[p + 5] % kMaxRun;
    p += 6;
    if (n > size - p) n = size - p;
    if (n > b.region_off[r] + rsize - off) n = static_cast<std::size_t>(b.region_off[r] + rsize - off);
    if (n == 0) break;
    Undo& u = undo[edits++];
    u.off = static_cast<std::size_t>(off);
    u.n = n;
    std::memcpy(u.old, b.bytes + u.off, n);
    crc = crc_after_edit(crc, b.size, u.off, u.old, data + p, n);
    std::memcpy(b.bytes + u.off, data + p, n);
    p += n;
  }
  if (!stale_crc) put_crc(b.bytes, crc);
  mf_fuzz::load_all(b.bytes, b.size);
  for (int i = edits - 1; i >= 0; --i) std::memcpy(b.bytes + undo[i].off, undo[i].old, undo[i].n);
  put_crc(b.bytes, b.crc);
  return 0;
}
