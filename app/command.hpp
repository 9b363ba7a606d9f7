#pragma once
// What every `wheg` subcommand receives. A subcommand lives in app/cmd_<name>.cpp and
// defines `int cmd_<name>(CommandContext&)` and `const char* cmd_<name>_summary()`;
// CMake lists the files and main.cpp dispatches on the name (underscores become dashes).

#include <iosfwd>

#include "args.hpp"
#include "paths.hpp"

namespace wheg::app {

// Exit codes shared by all subcommands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;    // ran, but an expectation or check failed
inline constexpr int kExitBadInput = 2;  // flags, files or targets refused

struct CommandContext {
  Args& args;
  std::ostream& out;
  std::ostream& err;
  const Paths& paths;
};

// Prints "wheg <command>: <error>" on one line and returns kExitBadInput.
int report_bad_input(CommandContext& ctx, const char* command, const Error& error);

}  // namespace wheg::app
