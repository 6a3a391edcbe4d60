// One number into text for the desktop tools' messages and tables (printf format, one value).
#pragma once

#include <cstdio>
#include <string>

namespace mf::apps {

inline std::string fmt(const char* format, double v) {
  char b[128];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

}  // namespace mf::apps
