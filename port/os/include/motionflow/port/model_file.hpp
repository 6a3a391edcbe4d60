// Loading a model file at boot (Linux): the file is read into a private, page-aligned copy that is
// then made read-only (mprotect), and the core's load_model validates that copy. The model is
// used in place in the copy, never in the file: emptying, truncating or rewriting the file while
// a node runs changes nothing it uses (a mapping of the file would fault with SIGBUS, or run on
// bytes that were never validated). Boot-time only: open() reads the file once (O(size)) and
// may allocate (the message string); nothing here runs in the control loop.
#pragma once

#include <cstddef>
#include <string>

#include "motionflow/model.hpp"

namespace mf::port {

/// Largest model file read (the sbc double preset's are about 4.4 MB): a larger file is refused
/// before anything is read.
constexpr std::size_t kMaxModelFileBytes = std::size_t{1} << 28;

/// Owns the private read-only copy of a model file's bytes. Move-only. The Model views point
/// into them.
class ModelFile {
 public:
  ModelFile() = default;
  ~ModelFile();
  ModelFile(ModelFile&&) noexcept;
  ModelFile& operator=(ModelFile&&) noexcept;
  ModelFile(const ModelFile&) = delete;
  ModelFile& operator=(const ModelFile&) = delete;

  /// Reads `path` (a regular file, not empty) into a new read-only copy. false with a message
  /// (errno text, or that the file changed size while it was read) on failure; a previous copy
  /// is kept until the new one succeeds.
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

/// Reads (ModelFile::open) and validates a model file for Cfg. On failure returns false with a one-line message and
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
  *model = tmp;  // views into the copy, which *file now owns (the address does not move)
  return true;
}

/// Reads a model file of the sbc preset in whichever scalar it was trained for (double, else
/// float), validates it and calls f(const Model<SbcDouble>&) or f(const Model<SbcFloat>&); the
/// model's views stay valid while *file lives. On failure returns false with a one-line message.
template <class F>
bool with_sbc_model_file(const std::string& path, ModelFile* file, F&& f, std::string* error) {
  ModelFile copy;
  if (!copy.open(path, error)) return false;
  LoadDiagnostics d;
  Model<SbcDouble> md;
  Status s = load_model<SbcDouble>(copy.data(), copy.size(), &md, &d);
  if (s == Status::kModelBadScalar) {
    Model<SbcFloat> mf;
    s = load_model<SbcFloat>(copy.data(), copy.size(), &mf, &d);
    if (s == Status::kOk) {
      *file = std::move(copy);
      f(static_cast<const Model<SbcFloat>&>(mf));
      return true;
    }
  } else if (s == Status::kOk) {
    *file = std::move(copy);
    f(static_cast<const Model<SbcDouble>&>(md));
    return true;
  }
  if (error) *error = describe_load_error(path, s, d);
  return false;
}

}  // namespace mf::port
