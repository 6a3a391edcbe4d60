#include <catch2/catch.hpp>

#include <cstring>
#include <set>
#include <string>

#include "motionflow/status.hpp"

TEST_CASE("every status code has a distinct static name and message, unknown values are named so") {
  using mf::Status;
  // Every enumerator, by its numeric range (the enum's groups start at 0, 10, 30, 60).
  std::set<std::string> names, messages;
  int known = 0;
  for (int v = 0; v < 256; ++v) {
    const Status s = static_cast<Status>(v);
    const char* n = mf::status_name(s);
    const char* m = mf::status_message(s);
    REQUIRE(n != nullptr);
    REQUIRE(m != nullptr);
    if (std::strcmp(n, "kUnknown") == 0) {
      CHECK(std::strcmp(m, "unknown status code") == 0);
      continue;
    }
    ++known;
    CHECK(std::strlen(m) > 0);
    CHECK(names.insert(n).second);
    CHECK(messages.insert(m).second);
  }
  // The enum has 1 + 4 + 22 + 6 codes; a new code without a table entry fails here.
  CHECK(known == 33);
  CHECK(std::strcmp(mf::status_name(Status::kModelValueOutOfRange), "kModelValueOutOfRange") == 0);
  CHECK(std::strcmp(mf::status_name(Status::kObstacleNotCleared), "kObstacleNotCleared") == 0);
  CHECK(std::strcmp(mf::status_name(Status::kModelUnaligned), "kModelUnaligned") == 0);
  CHECK(static_cast<int>(Status::kObstacleNotCleared) == 66);  // codes keep their values
  CHECK(mf::ok(Status::kOk));
  CHECK_FALSE(mf::ok(Status::kModelBadCrc));
  CHECK_FALSE(mf::ok(Status::kObstacleNotCleared));
  CHECK(std::strcmp(mf::status_name(Status::kModelBadCrc), "kModelBadCrc") == 0);
}
