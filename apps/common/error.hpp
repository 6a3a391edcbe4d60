// The apps' one error vocabulary (docs/architecture.md, "Errors"). Below the apps, the core and
// the controller return mf::Status and port returns one result type; every app (the desktop
// tools, the node's set-up, the benches) throws an mf::apps::Error, or one of its kinds below,
// and catches it in one place: the command dispatcher (common/command.hpp, run_command), which
// prints the message and returns the exit code. Nothing else catches an Error: no control flow
// by exceptions.
//
//   throw DataError(path + ":" + line + ":" + column + ": ...");     // bad input data
//   throw ModelError(path + ": " + why);                             // model files, capacities
//   throw OptionError("--ratios", "every ratio must be in (0, 1]");  // an option's value
//   throw Error("nothing to write: give -o DIR");                    // anything else
//   throw Error(message, 3);                                         // with its own exit code
//   throw Error(message, 2, "plan");                                 // "motionflow plan: error: ..."
//   throw Report(text, 2);                                           // a report printed as it is
//
// What the dispatcher prints (stderr) and returns:
//   Error, DataError, ModelError  "<program>: error: <message>", or "<program> <command>: error:
//                                 <message>" for an error naming its command and in a subcommand
//                                 registered with name_errors(); the exit code given, else the
//                                 command's (1, or name_errors()')
//   OptionError                   as the argument parser (CLI11) prints a refused option:
//                                 "<option>: <message>" and "Run with --help for more
//                                 information.", exit 105 (CLI::ExitCodes::ValidationError)
//   Report                        the text alone, the exit code given
// Desktop code: allocates (the message).
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace mf::apps {

/// A failure of an app: the message names what was wrong (a file, a line, an option, a value).
class Error : public std::runtime_error {
 public:
  /// exit_code 0: the failing command's exit code (common/command.hpp: 1, or name_errors()');
  /// command: printed as "<program> <command>: error: <message>".
  explicit Error(const std::string& message, int exit_code = 0, std::string command = {})
      : std::runtime_error(message), exit_code_(exit_code), command_(std::move(command)) {}
  int exit_code() const noexcept { return exit_code_; }
  const std::string& command() const noexcept { return command_; }

 private:
  int exit_code_;
  std::string command_;
};

/// Bad input data: a demonstrations CSV, a demo (names file:line:column where it applies).
struct DataError : Error {
  using Error::Error;
};

/// A model file or a preset's capacities (names the file and the check).
struct ModelError : Error {
  using Error::Error;
};

/// A refused option value (the option and why), reported as the argument parser reports its own.
struct OptionError : Error {
  static constexpr int kExitCode = 105;  ///< CLI::ExitCodes::ValidationError
  OptionError(const std::string& option, const std::string& message) : Error(option + ": " + message, kExitCode) {}
};

/// A report the command formats itself (e.g. `inspect`'s REJECTED line), printed as it is.
struct Report : Error {
  Report(const std::string& text, int exit_code) : Error(text, exit_code) {}
};

}  // namespace mf::apps
