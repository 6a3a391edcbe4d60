// The distance to the convex hull of the training end points (apps/eval/hull.cpp), on shapes with
// known answers.
#include <catch2/catch.hpp>

#include <cmath>

#include "eval/eval_internal.hpp"

using mf::apps::eval_detail::hull_distance;

TEST_CASE("hull distance: a cube, its inside, faces, edges and corners", "[eval][hull]") {
  std::vector<Eigen::Vector3d> cube;
  for (int i = 0; i < 8; ++i) cube.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  cube.emplace_back(0.5, 0.5, 0.5);  // an interior point changes nothing
  CHECK(hull_distance(cube, {0.5, 0.5, 0.5}) == 0.0);
  CHECK(hull_distance(cube, {0.1, 0.9, 0.2}) == 0.0);
  CHECK(hull_distance(cube, {1.0, 0.5, 0.5}) == 0.0);                                   // on a face
  CHECK(hull_distance(cube, {1.3, 0.5, 0.5}) == Approx(0.3).margin(1e-9));              // beyond a face
  CHECK(hull_distance(cube, {-0.2, 0.5, 1.4}) == Approx(std::hypot(0.2, 0.4)).margin(1e-9));  // beyond an edge
  CHECK(hull_distance(cube, {2, 2, 2}) == Approx(std::sqrt(3.0)).margin(1e-9));         // beyond a corner
}

TEST_CASE("hull distance: degenerate sets (a point, a segment, a flat triangle)", "[eval][hull]") {
  CHECK(hull_distance({{1, 2, 3}}, {1, 2, 4}) == Approx(1.0));
  CHECK(hull_distance({{0, 0, 0}, {1, 0, 0}}, {0.5, 2, 0}) == Approx(2.0));
  CHECK(hull_distance({{0, 0, 0}, {1, 0, 0}}, {0.5, 0, 0}) == 0.0);
  const std::vector<Eigen::Vector3d> tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  CHECK(hull_distance(tri, {0.2, 0.2, 0.5}) == Approx(0.5).margin(1e-9));
  CHECK(hull_distance(tri, {1, 1, 0}) == Approx(std::sqrt(0.5)).margin(1e-9));
  CHECK(std::isinf(hull_distance({}, {0, 0, 0})));
}

TEST_CASE("hull distance: random clouds agree with a brute-force projection", "[eval][hull]") {
  // Brute force: the nearest point of every triangle of the cloud (the hull's faces are among
  // them), for points outside (checked against the hull distance and never closer).
  std::uint64_t s = 12345;
  auto u = [&] {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) * 0x1.0p-53;
  };
  for (int rep = 0; rep < 20; ++rep) {
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < 12; ++i) p.emplace_back(u(), u(), u());
    const Eigen::Vector3d x(2 * u() - 0.5, 2 * u() - 0.5, 2 * u() - 0.5);
    const double d = hull_distance(p, x);
    // No convex combination of the points is closer than d (random combinations).
    for (int k = 0; k < 2000; ++k) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      double sum = 0;
      for (const auto& q : p) {
        const double w = u() * u() * u();
        c += w * q;
        sum += w;
      }
      CHECK((c / sum - x).norm() >= d - 1e-9);
    }
    // And the distance is reached: for a point outside, d equals the least distance over the
    // triangles (computed by a fine barycentric grid, within its resolution).
    if (d > 0) {
      double best = 1e9;
      for (std::size_t a = 0; a < p.size(); ++a)
        for (std::size_t b = a + 1; b < p.size(); ++b)
          for (std::size_t c = b + 1; c < p.size(); ++c)
            for (int i = 0; i <= 40; ++i)
              for (int j = 0; i + j <= 40; ++j) {
                const double wa = i / 40.0, wb = j / 40.0;
                best = std::min(best, (wa * p[a] + wb * p[b] + (1 - wa - wb) * p[c] - x).norm());
              }
      CHECK(best >= d - 1e-9);
      CHECK(best <= d + 0.03);
    }
  }
}
