// Status codes returned by every fallible core function.
//
// Cost: none (an enum). Every code has a static, NUL-terminated message (status_message), so
// callers can print a reason without allocating. kOk is the only success code; all other
// values are errors, grouped by the subsystem that returns them.
#pragma once

#include <cstdint>

namespace mf {

enum class Status : std::uint16_t {
  kOk = 0,

  // Samples pushed into the recognizer (state is left exactly as it was).
  kNonFiniteTime = 10,
  kNonFinitePosition,
  kTimeBackwards,
  kDuplicateTime,

  // Model bytes (validate-and-view).
  kModelTooSmall = 30,
  kModelBadMagic,
  kModelBadVersion,
  kModelBadScalar,
  kModelBadHeader,
  kModelSizeMismatch,
  kModelBadCrc,
  kModelCapacityMismatch,
  kModelBadSectionTable,
  kModelSectionOutOfRange,
  kModelSectionOverlap,
  kModelSectionMisaligned,
  kModelSectionMissing,
  kModelSectionSize,
  kModelBadCounts,
  kModelNonFinite,
  kModelBadCholesky,
  kModelBadParameter,
  kModelBadChain,
  kModelNoPlanning,
  kModelUnaligned,
  kModelValueOutOfRange,  ///< a stored value beyond its stated bound (model_format.hpp)

  // Arguments and planning.
  kInvalidArgument = 60,
  kNotReady,
  kNonFiniteInput,
  kUnreachable,
  kEmptyObservation,
  kObstacleNotCleared = 66,  // 65 was kOutOfJointLimits (never returned; removed)
};

/// Static message for a code; never null, never allocates.
const char* status_message(Status s) noexcept;

/// Short symbolic name ("kModelBadCrc"); never null.
const char* status_name(Status s) noexcept;

constexpr bool ok(Status s) noexcept { return s == Status::kOk; }

}  // namespace mf
