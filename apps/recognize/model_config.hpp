// Which of this build's presets a model file is for, read from its header alone, for the
// subcommands that load any model (`motionflow recognize`, `motionflow plan`); the controller's
// loader (mf::port::load_model_file) then validates everything. Cost: one open + mmap of the file
// and a read of its header. Desktop code.
#pragma once

#include <string>

#include "common/model_io.hpp"
#include "motionflow/config.hpp"

namespace mf::apps {

/// Preset name and scalar bytes (4 or 8) from the header of the model file at `path`; false if
/// it cannot be opened or is shorter than a header (the loader then names the reason).
bool model_file_preset(const std::string& path, std::string* preset, int* scalar_bytes);

/// Calls f(Cfg{}, preset_name) with the Config of the file's preset, or with SbcDouble and "sbc"
/// if the header names none of this build's presets (the default preset's loader then names the
/// exact reason the file is refused).
template <class F>
void with_model_file_config(const std::string& path, F&& f) {
  std::string preset;
  int sb = 0;
  const bool known = model_file_preset(path, &preset, &sb) &&
                     with_model_config(preset, sb, [&](auto cfg) { f(cfg, preset.c_str()); });
  if (!known) f(SbcDouble{}, "sbc");
}

}  // namespace mf::apps
