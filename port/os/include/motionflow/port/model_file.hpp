// Loading a model file at boot (Linux): the file is mapped read-only into memory (page aligned,
// so the model is used in place) and validated by the core's load_model. Boot-time only: open()
// may allocate (the message string); nothing here runs in the control loop.
#pragma once

#include <cstddef>
#include <string>

#include "motionflow/model.hpp"

namespace mf::port {

/// Owns the mapped bytes of a model file. Move-only. The Model views point into them.
class ModelFile {
 public:
  ModelFile() = default;
  ~ModelFile();
  ModelFile(ModelFile&&) noexcept;
  ModelFile& operator=(ModelFile&&) noexcept;
  ModelFile(const ModelFile&) = delete;
  ModelFile& operator=(const ModelFile&) = delete;

  /// Maps `path` read-only. false with a message (errno text) on failure; a previous mapping is
  /// kept until the new one succeeds.
  bool open(const std::string& path, std::string* error);
  const unsigned char* data() const { return data_; }
  std::size_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  void release();
  unsigned char* data_ = nullptr;
  std::size_t size_ = 0;
  std::string path_;
};

/// "path: kModelCapacityMismatch: <static message> (<where>)" for a failed load.
std::string describe_load_error(const std::string& path, Status s, const LoadDiagnostics& d);

/// Maps and validates a model file for Cfg. On failure returns false with a one-line message and
/// leaves *file and *model as they were.
template <class Cfg>
bool load_model_file(const std::string& path, ModelFile* file, Model<Cfg>* model, std::string* error) {
  ModelFile f;
  if (!f.open(path, error)) return false;
  LoadDiagnostics d;
  Model<Cfg> tmp;
  const Status s = load_model<Cfg>(f.data(), f.size(), &tmp, &d);
  if (s != Status::kOk) {
    if (error) *error = describe_load_error(path, s, d);
    return false;
  }
  *file = std::move(f);
  *model = tmp;  // views into the mapping, which *file now owns (the address does not move)
  return true;
}

/// Maps a model file of the sbc preset in whichever scalar it was trained for (double, else
/// float), validates it and calls f(const Model<SbcDouble>&) or f(const Model<SbcFloat>&); the
/// model's views stay valid while *file lives. On failure returns false with a one-line message.
template <class F>
bool with_sbc_model_file(const std::string& path, ModelFile* file, F&& f, std::string* error) {
  ModelFile mapped;
  if (!mapped.open(path, error)) return false;
  LoadDiagnostics d;
  Model<SbcDouble> md;
  Status s = load_model<SbcDouble>(mapped.data(), mapped.size(), &md, &d);
  if (s == Status::kModelBadScalar) {
    Model<SbcFloat> mf;
    s = load_model<SbcFloat>(mapped.data(), mapped.size(), &mf, &d);
    if (s == Status::kOk) {
      *file = std::move(mapped);
      f(static_cast<const Model<SbcFloat>&>(mf));
      return true;
    }
  } else if (s == Status::kOk) {
    *file = std::move(mapped);
    f(static_cast<const Model<SbcDouble>&>(md));
    return true;
  }
  if (error) *error = describe_load_error(path, s, d);
  return false;
}

}  // namespace mf::port
