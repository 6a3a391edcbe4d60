// The run-time objects of the MCU images (preset mf::McuFloat), one set per image: static,
// because their workspaces are large (see their headers) and must never be on the stack.
// Included by exactly one translation unit of each image (mcu_main.cpp, stack_use.cpp).
#pragma once

#include "motionflow/config.hpp"
#include "motionflow/model.hpp"
#include "motionflow/planner.hpp"
#include "motionflow/predictor.hpp"
#include "motionflow/recognizer.hpp"

namespace mf_mcu {

using Cfg = mf::McuFloat;
using T = Cfg::Scalar;

inline mf::Model<Cfg> g_model;
inline mf::Recognizer<Cfg> g_rec;
inline mf::Planner<Cfg> g_planner;
inline mf::Plan<Cfg> g_plan;
inline mf::Predictor<Cfg> g_predictor;
inline mf::Prediction<Cfg> g_prediction;

}  // namespace mf_mcu
