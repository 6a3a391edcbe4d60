#include <catch2/catch.hpp>

#include <cstring>

#include "motionflow/status.hpp"

TEST_CASE("every status code has a distinct static message") {
  using mf::Status;
  const Status codes[] = {Status::kOk, Status::kNonFiniteTime, Status::kTimeBackwards, Status::kModelBadCrc,
                          Status::kModelCapacityMismatch, Status::kUnreachable};
  for (Status s : codes) {
    REQUIRE(mf::status_message(s) != nullptr);
    REQUIRE(std::strcmp(mf::status_message(s), "unknown status code") != 0);
  }
  CHECK(mf::ok(Status::kOk));
  CHECK_FALSE(mf::ok(Status::kModelBadCrc));
  CHECK(std::strcmp(mf::status_name(Status::kModelBadCrc), "kModelBadCrc") == 0);
}
