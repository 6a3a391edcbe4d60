#include "motionflow/status.hpp"

namespace mf {

namespace {
struct Entry {
  Status code;
  const char* name;
  const char* message;
};

constexpr Entry kTable[] = {
    {Status::kOk, "kOk", "ok"},
    {Status::kNonFiniteTime, "kNonFiniteTime", "sample time is NaN or infinite"},
    {Status::kNonFinitePosition, "kNonFinitePosition", "sample position has a NaN or infinite coordinate"},
    {Status::kTimeBackwards, "kTimeBackwards", "sample time is earlier than the previous sample"},
    {Status::kDuplicateTime, "kDuplicateTime", "sample time equals the previous sample's time"},
    {Status::kModelTooSmall, "kModelTooSmall", "model bytes are shorter than the file header"},
    {Status::kModelBadMagic, "kModelBadMagic", "model bytes do not start with the motionflow magic"},
    {Status::kModelBadVersion, "kModelBadVersion", "model format version is not supported by this build"},
    {Status::kModelBadScalar, "kModelBadScalar", "model scalar type differs from this build's scalar type"},
    {Status::kModelBadHeader, "kModelBadHeader", "model header fields are inconsistent"},
    {Status::kModelSizeMismatch, "kModelSizeMismatch", "model byte count differs from the size in its header"},
    {Status::kModelBadCrc, "kModelBadCrc", "model CRC-32 does not match its contents"},
    {Status::kModelCapacityMismatch, "kModelCapacityMismatch",
     "model was built for other compile-time capacities than this preset"},
    {Status::kModelBadSectionTable, "kModelBadSectionTable", "model section table is malformed (count or duplicate id)"},
    {Status::kModelSectionOutOfRange, "kModelSectionOutOfRange", "a model section lies outside the file"},
    {Status::kModelSectionOverlap, "kModelSectionOverlap", "two model sections overlap"},
    {Status::kModelSectionMisaligned, "kModelSectionMisaligned", "a model section is not aligned to 64 bytes"},
    {Status::kModelSectionMissing, "kModelSectionMissing", "a required model section is missing"},
    {Status::kModelSectionSize, "kModelSectionSize", "a model section has the wrong size for this preset"},
    {Status::kModelBadCounts, "kModelBadCounts", "model counts exceed the preset's capacities or are zero"},
    {Status::kModelNonFinite, "kModelNonFinite", "model holds a NaN or infinite value"},
    {Status::kModelBadCholesky, "kModelBadCholesky", "a model Cholesky factor has a non-positive diagonal"},
    {Status::kModelBadParameter, "kModelBadParameter", "a model parameter is out of its valid range"},
    {Status::kModelBadChain, "kModelBadChain", "model robot chain is malformed"},
    {Status::kModelNoPlanning, "kModelNoPlanning", "model has no planning sections"},
    {Status::kModelUnaligned, "kModelUnaligned", "model bytes are not 8-byte aligned in memory"},
    {Status::kModelValueOutOfRange, "kModelValueOutOfRange", "a model value is beyond its stated bound"},
    {Status::kInvalidArgument, "kInvalidArgument", "invalid argument"},
    {Status::kNotReady, "kNotReady", "not ready: no model bound or no sample observed yet"},
    {Status::kNonFiniteInput, "kNonFiniteInput", "an input holds a NaN or infinite value"},
    {Status::kUnreachable, "kUnreachable", "target is out of the arm's reach; holding the current pose"},
    {Status::kEmptyObservation, "kEmptyObservation", "no human motion observed; holding the current pose"},
    {Status::kObstacleNotCleared, "kObstacleNotCleared",
     "no sampled plan keeps the arm outside every obstacle; holding the current pose"},
};
}  // namespace

const char* status_message(Status s) noexcept {
  for (const Entry& e : kTable)
    if (e.code == s) return e.message;
  return "unknown status code";
}

const char* status_name(Status s) noexcept {
  for (const Entry& e : kTable)
    if (e.code == s) return e.name;
  return "kUnknown";
}

}  // namespace mf
