// The command dispatcher of every executable (motionflow, motionflow-node, the benches): parses
// the arguments, runs the command, and is the one place where the apps' errors
// (common/error.hpp) are caught, printed and turned into the exit code.
//
//   int main(int argc, char** argv) {
//     CLI::App app{"..."};
//     ... options, subcommands (callbacks throw mf::apps::Error) ...
//     return mf::apps::run_command("motionflow", app, argc, argv);
//   }
//
// Needs CLI11 (executables and mf_cmd_* libraries only).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include "common/error.hpp"

namespace mf::apps {

namespace command_detail {
inline std::map<const CLI::App*, int>& named_commands() {
  static std::map<const CLI::App*, int> m;
  return m;
}
}  // namespace command_detail

/// The errors of subcommand `sub` print as "<program> <name>: error: <message>" and, unless they
/// carry an exit code of their own, exit with `exit_code`. For the top-level app itself: the
/// errors keep "<program>: error:" and exit with `exit_code` (the default is 1).
inline void name_errors(const CLI::App* sub, int exit_code) { command_detail::named_commands()[sub] = exit_code; }

/// Parses argv into `app` (running the subcommands' callbacks), then `run()` (its return value is
/// the exit code); an error on the way is printed as common/error.hpp says and its exit code
/// returned. CLI11's own parse errors (unknown option, missing argument, --help) are CLI11's.
/// In a subcommand registered with name_errors() every exception prints with its name.
template <class Run>
int run_command(const char* program, CLI::App& app, int argc, const char* const* argv, Run&& run) {
  // The failing subcommand's name ("" for none) and exit code, as name_errors() set them.
  auto style = [&](std::string* name) {
    const auto& named = command_detail::named_commands();
    for (const CLI::App* sub : app.get_subcommands()) {
      const auto it = named.find(sub);
      if (it == named.end()) continue;
      *name = " " + sub->get_name();
      return it->second;
    }
    const auto it = named.find(&app);
    return it == named.end() ? 1 : it->second;
  };
  std::string name;
  try {
    app.parse(argc, argv);
    return run();
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const OptionError& e) {
    return app.exit(CLI::ValidationError(e.what()));
  } catch (const Report& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return e.exit_code();
  } catch (const Error& e) {
    const int code = style(&name);
    if (!e.command().empty()) name = " " + e.command();
    std::fprintf(stderr, "%s%s: error: %s\n", program, name.c_str(), e.what());
    return e.exit_code() != 0 ? e.exit_code() : code;
  } catch (const std::exception& e) {  // the standard library's (std::bad_alloc, std::filesystem_error, ...)
    const int code = style(&name);
    std::fprintf(stderr, "%s%s: error: %s\n", program, name.c_str(), e.what());
    return code;
  }
}

/// A command whose subcommands' callbacks do all the work.
inline int run_command(const char* program, CLI::App& app, int argc, const char* const* argv) {
  return run_command(program, app, argc, argv, [] { return 0; });
}

}  // namespace mf::apps
