#include "common/model_io.hpp"

#include "common/atomic_file.hpp"
#include "common/bounded_read.hpp"
#include "motionflow/model_format.hpp"

namespace mf::apps {

Capacities preset_capacities(const std::string& name) {
  Capacities c;
  if (!with_preset<double>(name, [&](auto cfg) { c = Capacities::of<decltype(cfg)>(name); }))
    throw ModelError("unknown preset '" + name + "' (expected sbc, mcu or fuzz)");
  return c;
}

void write_file(const std::string& path, const std::vector<unsigned char>& bytes) {
  const std::string err = write_file_atomic(path, reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (!err.empty()) throw ModelError(err);
}

std::vector<unsigned char> read_file(const std::string& path) {
  std::string s, error;
  if (!read_bounded(path, kMaxModelFileBytes, &s, &error)) throw ModelError(error);
  return std::vector<unsigned char>(s.begin(), s.end());
}

bool header_preset(const std::vector<unsigned char>& b, std::string* preset, int* scalar_bytes) {
  if (b.size() < format::kHeaderSize) return false;
  *scalar_bytes = static_cast<int>(format::read_u32(b.data() + format::kOffScalarBytes));
  for (const char* name : kPresetNames) {
    const Capacities c = preset_capacities(name);
    bool same = true;
    for (int i = 0; i < kCapacityFieldCount; ++i)
      if (format::read_u32(b.data() + format::kOffCapacities + 4 * i) != c[i]) same = false;
    if (same) {
      *preset = name;
      return true;
    }
  }
  return false;
}

}  // namespace mf::apps
