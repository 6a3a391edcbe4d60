// libFuzzer target: arbitrary bytes as a model file (docs/fixtures.md, "Fuzzing").
//
// The bytes are copied into a heap buffer of exactly their size (malloc: 16-byte aligned, as
// load_model requires 8; AddressSanitizer sees any read past the end) and loaded for every preset
// this build knows (model_exercise.hpp: SbcDouble, SbcFloat, McuFloat, FuzzFloat, FuzzDouble).
// When the stored CRC-32 does not match, the copy's CRC field is then recomputed and the copy
// loaded again, so that mutations reach the checks behind the CRC (random bytes almost never
// carry a valid CRC). A model that validates must be usable (model_exercise.hpp). Any crash,
// sanitizer report or non-finite output is a finding (abort).
//
// Cost per execution: the copy, at most one CRC pass of the harness, and for each load at most
// one pass of the loader (the presets whose header capacities differ stop before the CRC). Fast
// on the fuzzing preset (a few KiB); see fuzz_model_patch for the full-size sbc models.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "model_exercise.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto* buf = static_cast<unsigned char*>(std::malloc(size > 0 ? size : 1));
  if (buf == nullptr) return 0;
  if (size > 0) std::memcpy(buf, data, size);
  mf_fuzz::load_all(buf, size);
  // Again with a valid CRC (and the same bytes otherwise), if the header holds a CRC field.
  if (size >= mf::format::kHeaderSize) {
    std::memset(buf + mf::format::kOffCrc, 0, 4);
    const std::uint32_t crc = mf::format::crc32(buf, size);
    const std::uint32_t old = mf::format::read_u32(data + mf::format::kOffCrc);
    if (crc != old) {
      for (unsigned i = 0; i < 4; ++i) buf[mf::format::kOffCrc + i] = static_cast<unsigned char>(crc >> (8 * i));
      mf_fuzz::load_all(buf, size);
    }
  }
  std::free(buf);
  return 0;
}
