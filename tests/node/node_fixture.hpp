// The fixture model and test demos, loaded once per test binary (MF_NODE_TEST_MODEL overrides
// the model file).
#pragma once

#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>

#include "common/demos_csv.hpp"
#include "motionflow/model.hpp"
#include "motionflow/port/model_file.hpp"

namespace mf::controller::test {

struct Fixture {
  mf::port::ModelFile file;
  mf::Model<mf::SbcDouble> model;
  mf::apps::DemoSet demos;
};

/// The model file the tests use; MF_NODE_TEST_MODEL runs them against another (e.g. a freshly
/// trained one).
inline std::string fixture_model_path() {
  const char* env = std::getenv("MF_NODE_TEST_MODEL");
  return env && *env ? std::string(env) : std::string(MF_SOURCE_DIR) + "/fixtures/models/baxter-sbc-double.mfm";
}
inline std::string fixture_demos_path() { return std::string(MF_SOURCE_DIR) + "/fixtures/demos/test.csv"; }

inline const Fixture& fixture() {
  static const std::unique_ptr<Fixture> f = [] {
    auto x = std::make_unique<Fixture>();
    std::string err;
    if (!mf::port::load_model_file<mf::SbcDouble>(fixture_model_path(), &x->file, &x->model, &err))
      throw std::runtime_error(err);
    mf::apps::ReadOptions ro;
    ro.require_robot = false;
    x->demos = mf::apps::read_demos_csv(fixture_demos_path(), ro);
    return x;
  }();
  return *f;
}

inline const mf::apps::Demo& demo(const std::string& id) {
  for (const mf::apps::Demo& d : fixture().demos.demos)
    if (d.id == id) return d;
  throw std::runtime_error("no demo " + id);
}

}  // namespace mf::controller::test
