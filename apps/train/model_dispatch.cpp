#include "train/model_dispatch.hpp"

#include "train/model_writer.hpp"

namespace mf::apps {

bool header_preset(const std::vector<unsigned char>& b, std::string* preset, int* scalar_bytes) {
  if (b.size() < format::kHeaderSize) return false;
  *scalar_bytes = static_cast<int>(format::read_u32(b.data() + format::kOffScalarBytes));
  for (const char* name : {"sbc", "mcu"}) {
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
