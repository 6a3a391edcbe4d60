// Trainer, partner-prediction part (docs/training.md, "Partner prediction"): every demo from its
// human onset to its end (human and robot paths at T phases, onset, motion duration), the pause
// that starts a new motion, and the predictor's ridge and responsibility temperature by
// leave-one-out over the training demos through the core's own Recognizer and Predictor.
// Desktop code.
#pragma once

#include <vector>

namespace mf::apps {

struct TrainResult;
struct TrainOptions;
struct Capacities;

/// Fills the prediction fields of res.model (after train_planning filled the robot frame and
/// the rest of the planning sections) and calibrates them.
void train_prediction(TrainResult& res, const TrainOptions& opt, const Capacities& caps);

/// Leave-one-out path RMS of the predictor over the training demos for each candidate (ridge,
/// responsibility temperature, shape weight):
/// protocol 1 (whole motion, duration given) and 2 (the rest of the motion, duration estimated),
/// at observation ratios 0.2 .. 1.0, in the robot frame. For the trainer and the tests.
struct PredictionParams {
  double ridge = 1, temp = 1, shape = 0;
};
struct PredictionScore {
  PredictionParams params;
  double rms_whole = 0, rms_remaining = 0;
  double objective() const { return rms_whole + rms_remaining; }
};
std::vector<PredictionScore> prediction_loo(const TrainResult& res, const Capacities& caps,
                                            const std::vector<PredictionParams>& candidates);

}  // namespace mf::apps
