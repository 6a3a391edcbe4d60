// mf::port::load_model_file / with_sbc_model_file (port/os model_file.hpp): the model is a
// private, read-only copy of the file, validated once. Emptying the file or copying another
// model over it while the model is in use (what a node sees when someone rewrites its model
// file) neither faults (a mapping of the file died of SIGBUS) nor changes the bytes in use.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <type_traits>
#include <vector>

#include "motionflow/port/model_file.hpp"

namespace {

std::vector<char> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
void put(const std::string& p, const std::vector<char>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);  // in place: the same inode
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}
std::uint64_t fnv(const unsigned char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}
const std::string kFixtures = std::string(MF_SOURCE_DIR) + "/fixtures/models/";

}  // namespace

TEST_CASE("load_model_file: a model file emptied or rewritten in use changes nothing (D1)", "[port][model_file]") {
  const std::string path = "model_file_test_d1.mfm";
  const std::vector<char> mine = slurp(kFixtures + "manipulator-x-sbc-double.mfm");
  const std::vector<char> other = slurp(kFixtures + "baxter-sbc-double.mfm");
  REQUIRE(mine.size() > 128);
  REQUIRE(other.size() == mine.size());
  put(path, mine);

  mf::port::ModelFile file;
  static mf::Model<mf::SbcDouble> model;
  std::string err;
  REQUIRE(mf::port::load_model_file(path, &file, &model, &err));
  const std::uint64_t id = model.id, sum = fnv(file.data(), file.size());
  const double rate = model.param(0);
  const std::string label = model.cluster_label(0);

  // Emptied (": > m.mfm"): every byte still reads (a mapping faulted here), unchanged.
  REQUIRE(::truncate(path.c_str(), 0) == 0);
  CHECK(fnv(file.data(), file.size()) == sum);
  CHECK(model.param(0) == rate);
  // Another model copied over it in place: the bytes in use are still the validated ones.
  put(path, other);
  CHECK(fnv(file.data(), file.size()) == sum);
  CHECK(fnv(file.data(), file.size()) != fnv(reinterpret_cast<const unsigned char*>(other.data()), other.size()));
  CHECK(model.id == id);
  CHECK(std::string(model.cluster_label(0)) == label);

  // The node's loader (either scalar) keeps its copy the same way.
  put(path, mine);
  mf::port::ModelFile file2;
  std::uint64_t sum2 = 0;
  REQUIRE(mf::port::with_sbc_model_file(
      path, &file2,
      [&](const auto& m) {
        sum2 = fnv(file2.data(), file2.size());
        REQUIRE(::truncate(path.c_str(), 100) == 0);
        CHECK(fnv(file2.data(), file2.size()) == sum2);
        CHECK(m.id == id);
      },
      &err));
  CHECK(sum2 == sum);
  ::unlink(path.c_str());
}

TEST_CASE("load_model_file: a file that is not a model, empty or too large is refused with its path", "[port][model_file]") {
  mf::port::ModelFile file;
  static mf::Model<mf::SbcDouble> model;
  std::string err;
  const std::string path = "model_file_test_empty.mfm";
  put(path, {});
  CHECK_FALSE(mf::port::load_model_file(path, &file, &model, &err));
  CHECK(err == path + ": model file is empty");
  CHECK_FALSE(mf::port::load_model_file(".", &file, &model, &err));
  CHECK(err.find("is a directory") != std::string::npos);
  // Larger than the limit: refused before anything is read (a sparse file costs no disk).
  REQUIRE(::truncate(path.c_str(), static_cast<off_t>(mf::port::kMaxModelFileBytes + 1)) == 0);
  CHECK_FALSE(mf::port::load_model_file(path, &file, &model, &err));
  CHECK(err.find("more than the 268435456 a model may have") != std::string::npos);
  ::unlink(path.c_str());
}
