// Runs a function template with the Config a model file was built for (the presets this build
// knows: sbc/mcu x double/float), decided from the file header alone.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "motionflow/config.hpp"
#include "motionflow/model_format.hpp"

namespace mf::apps {

/// Preset name ("sbc" / "mcu") and scalar bytes recorded in a model file header, or false if
/// the header is too short or the capacities match no preset of this build.
bool header_preset(const std::vector<unsigned char>& bytes, std::string* preset, int* scalar_bytes);

template <class F>
bool with_model_config(const std::string& preset, int scalar_bytes, F&& f) {
  if (preset == "sbc" && scalar_bytes == 8) return f(SbcDouble{}), true;
  if (preset == "sbc" && scalar_bytes == 4) return f(SbcFloat{}), true;
  if (preset == "mcu" && scalar_bytes == 4) return f(McuFloat{}), true;
  if (preset == "mcu" && scalar_bytes == 8) return f(McuDouble{}), true;
  return false;
}

}  // namespace mf::apps
