// Model files as the desktop tools see them: whole-file reads and atomic writes, the preset a
// file was built for (from its header alone), and a dispatcher that runs a function template with
// that preset's Config. Desktop code: allocates, throws ModelError (with the file and the
// problem). The controller's boot-time loader is port/os (motionflow/port/model_file.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "motionflow/config.hpp"

namespace mf::apps {

/// Compile-time capacities of a preset, as runtime values (Config::capacity order).
struct Capacities {
  std::array<std::uint32_t, kCapacityFieldCount> v{};
  std::string name;
  std::uint32_t operator[](int i) const { return v[static_cast<std::size_t>(i)]; }
  int dim() const { return static_cast<int>(v[0]); }
  int window() const { return static_cast<int>(v[1]); }
  int clusters() const { return static_cast<int>(v[2]); }
  int cluster_points() const { return static_cast<int>(v[3]); }
  int demos() const { return static_cast<int>(v[4]); }
  int demo_points() const { return static_cast<int>(v[5]); }
  int vel_window() const { return static_cast<int>(v[6]); }
  int steps() const { return static_cast<int>(v[7]); }
  int samples() const { return static_cast<int>(v[8]); }
  int joints() const { return static_cast<int>(v[9]); }
  int frames() const { return static_cast<int>(v[10]); }
  int inducing() const { return static_cast<int>(v[11]); }
  int obstacles() const { return static_cast<int>(v[12]); }
  int features() const { return clusters() + 3; }

  template <class Cfg>
  static Capacities of(const std::string& name) {
    Capacities c;
    for (int i = 0; i < kCapacityFieldCount; ++i) c.v[static_cast<std::size_t>(i)] = Cfg::capacity(i);
    c.name = name;
    return c;
  }
};

/// Presets known to the desktop tools by name: "sbc" (default), "mcu" and "fuzz" (the fuzzing
/// preset of tests/fuzz, FuzzCapacity).
constexpr const char* kPresetNames[] = {"sbc", "mcu", "fuzz"};
Capacities preset_capacities(const std::string& name);

/// Calls f(Config<Scalar, Cap>{}) with the capacities of the named preset; false for an unknown name.
template <typename Scalar, class F>
bool with_preset(const std::string& preset, F&& f) {
  if (preset == "sbc") return f(Config<Scalar, SbcCapacity>{}), true;
  if (preset == "mcu") return f(Config<Scalar, McuCapacity>{}), true;
  if (preset == "fuzz") return f(Config<Scalar, FuzzCapacity>{}), true;
  return false;
}

/// Writes bytes to a file (atomically: temp file + rename). Throws ModelError.
void write_file(const std::string& path, const std::vector<unsigned char>& bytes);
/// The whole file (a regular file of at most kMaxModelFileBytes). Throws ModelError naming the
/// path and the reason otherwise.
std::vector<unsigned char> read_file(const std::string& path);

/// Preset name (kPresetNames) and scalar bytes recorded in a model file header, or false if
/// the header is too short or the capacities match no preset of this build.
bool header_preset(const std::vector<unsigned char>& bytes, std::string* preset, int* scalar_bytes);

template <class F>
bool with_model_config(const std::string& preset, int scalar_bytes, F&& f) {
  if (scalar_bytes == 8) return with_preset<double>(preset, f);
  if (scalar_bytes == 4) return with_preset<float>(preset, f);
  return false;
}

}  // namespace mf::apps
