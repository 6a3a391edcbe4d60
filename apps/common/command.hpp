// Shared conventions for `motionflow` subcommands.
//  - A subcommand's callback throws CommandExit{code} to end with a non-zero exit code after it
//    has printed its own message, or any std::exception (printed as "motionflow: error: what()").
#pragma once

namespace mf::apps {
struct CommandExit {
  int code;
};
}  // namespace mf::apps
