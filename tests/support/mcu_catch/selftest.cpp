// mcu_catch's own test (ctest mcu_catch_selftest): three test cases fail on purpose - a CHECK,
// a REQUIRE and a REQUIRE in a section - so the image must exit 1 with exactly the summary the test expects; the other
// cases check SECTION's re-run semantics, REQUIRE's abort, Approx and the expansions.
#include <catch2/catch.hpp>

#include <cstring>

namespace {
int g_runs = 0, g_a = 0, g_b = 0, g_b1 = 0, g_b2 = 0, g_after_require = 0, g_x = 0, g_y = 0;
}  // namespace

TEST_CASE("sections: one leaf per run, code outside sections every run", "[selftest]") {
  ++g_runs;
  SECTION("a") { ++g_a; }
  SECTION("b") {
    ++g_b;
    SECTION("b1") { ++g_b1; }
    SECTION("b2") { ++g_b2; }
  }
}

TEST_CASE("a failing CHECK fails the case and the run goes on", "[selftest][fails]") {
  const int one = 1;
  CHECK(one == 2);  // fails on purpose
  CHECK(one == 1);
}

TEST_CASE("a failing REQUIRE ends the run of the case", "[selftest][fails]") {
  REQUIRE(std::strlen("abc") == 4);  // fails on purpose
  ++g_after_require;
}

TEST_CASE("a REQUIRE failing in a section ends that run only: the next section still runs", "[selftest][fails]") {
  SECTION("x") {
    ++g_x;
    REQUIRE(g_x == 0);  // fails on purpose
    ++g_x;
  }
  SECTION("y") { ++g_y; }
}

TEST_CASE("what the cases before did", "[selftest]") {
  CHECK(g_x == 1);
  CHECK(g_y == 1);
  CHECK(g_runs == 3);  // a, b/b1, b/b2
  CHECK(g_a == 1);
  CHECK(g_b == 2);
  CHECK(g_b1 == 1);
  CHECK(g_b2 == 1);
  CHECK(g_after_require == 0);
}

TEST_CASE("Approx: Catch v2's epsilon, margin and scale", "[selftest]") {
  CHECK(1.0 == Approx(1.0 + 1e-6));  // within 100 float epsilons
  CHECK(1.0 != Approx(1.001));
  CHECK(0.0 != Approx(1e-9));  // no margin by default
  CHECK(0.0 == Approx(1e-9).margin(1e-8));
  CHECK(100.0 == Approx(101.0).epsilon(0.02));
  CHECK(0.0 == Approx(0.01).epsilon(0.1).scale(1.0));
  CHECK_FALSE(2.0f == Approx(2.1));
  REQUIRE_FALSE(1 > 2);
}

TEST_CASE("expansions, INFO and SUCCEED compile for the types the tests use", "[selftest]") {
  const char* s = "x";
  const void* p = nullptr;
  INFO("int " << 1 << " double " << 0.5 << " text " << s);
  CAPTURE(s);
  CHECK(s != nullptr);
  CHECK(p == nullptr);
  CHECK(static_cast<unsigned char>(3) < 4u);
  SUCCEED("done");
}
