#include "motionflow/controller/counters.hpp"

namespace mf::controller {

const char* reject_name(Reject r) noexcept {
  switch (r) {
    case Reject::kMalformed: return "malformed";
    case Reject::kNonFinite: return "non_finite";
    case Reject::kStale: return "stale";
    case Reject::kFuture: return "future";
    case Reject::kBackwards: return "backwards";
    case Reject::kOtherSource: return "other_source";
    case Reject::kOutsideWorkspace: return "outside_workspace";
    case Reject::kCount: break;
  }
  return "?";
}

}  // namespace mf::controller
