#include "motionflow/dds/topics.hpp"

#include <cstring>

namespace mf::dds {

namespace {
bool is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
}  // namespace

Result ros_topic_to_dds(const char* ros_name, char* buf, std::size_t size) noexcept {
  if (ros_name == nullptr || buf == nullptr || size == 0)
    return Result::error(Errc::kBadParameter, "ros_topic_to_dds: null argument");
  const char* s = ros_name;
  if (*s == '/') ++s;
  if (*s == '\0') return Result::error(Errc::kBadParameter, "ros_topic_to_dds: empty topic name '%s'", ros_name);
  bool token_start = true;
  for (const char* c = s; *c != '\0'; ++c) {
    if (*c == '/') {
      if (token_start) return Result::error(Errc::kBadParameter, "ros_topic_to_dds: empty token in '%s'", ros_name);
      token_start = true;
      continue;
    }
    if (!(is_alpha(*c) || is_digit(*c) || *c == '_'))
      return Result::error(Errc::kBadParameter, "ros_topic_to_dds: character '%c' not allowed in '%s'", *c, ros_name);
    if (token_start && is_digit(*c))
      return Result::error(Errc::kBadParameter, "ros_topic_to_dds: token starts with a digit in '%s'", ros_name);
    token_start = false;
  }
  if (token_start) return Result::error(Errc::kBadParameter, "ros_topic_to_dds: trailing '/' in '%s'", ros_name);
  const std::size_t n = std::strlen(s);
  if (n + 4 > size) return Result::error(Errc::kCapacityExceeded, "ros_topic_to_dds: buffer too small for '%s'", ros_name);
  std::memcpy(buf, "rt/", 3);
  std::memcpy(buf + 3, s, n + 1);
  return Result();
}

Result dds_topic_name(const std::string& name, std::string* out) {
  if (out == nullptr) return Result::error(Errc::kBadParameter, "dds_topic_name: null argument");
  const std::string ros = name.rfind("rt/", 0) == 0 ? name.substr(2) : name;  // "rt/a/b" -> "/a/b"
  char buf[512];
  const Result r = ros_topic_to_dds(ros.c_str(), buf, sizeof buf);
  if (r) *out = buf;
  return r;
}

TopicNames TopicNames::in_namespace(const char* ns, Result* status) {
  TopicNames names;
  std::string base = ns == nullptr ? std::string() : std::string(ns);
  while (!base.empty() && base.front() == '/') base.erase(base.begin());
  while (!base.empty() && base.back() == '/') base.pop_back();
  const std::string prefix = base.empty() ? std::string("/motionflow/") : "/" + base + "/motionflow/";
  std::string out[4];
  const char* leaf[4] = {"hand", "intention", "plan", "status"};
  char buf[512];
  for (int i = 0; i < 4; ++i) {
    Result r = ros_topic_to_dds((prefix + leaf[i]).c_str(), buf, sizeof buf);
    if (!r) {
      if (status != nullptr) *status = r;
      return TopicNames();
    }
    out[i] = buf;
  }
  names.hand = out[0];
  names.intention = out[1];
  names.plan = out[2];
  names.status = out[3];
  if (status != nullptr) *status = Result();
  return names;
}

}  // namespace mf::dds
