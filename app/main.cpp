// `wheg`: one binary, one subcommand per job.

#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "commands.hpp"

namespace wheg::app {

int report_bad_input(CommandContext& ctx, const char* command, const Error& error) {
  ctx.err << "wheg " << command << ": " << error.describe() << "\n";
  return kExitBadInput;
}

namespace {

struct Subcommand {
  std::string name;
  int (*run)(CommandContext&);
  const char* (*summary)();
};

std::vector<Subcommand> subcommands() {
  std::vector<Subcommand> list;
#define WHEG_COMMAND(id)                                    \
  {                                                         \
    std::string name = #id;                                 \
    for (auto& c : name) c = c == '_' ? '-' : c;            \
    list.push_back({name, &cmd_##id, &cmd_##id##_summary}); \
  }
#include "commands.inc"
#undef WHEG_COMMAND
  return list;
}

void print_usage(std::ostream& out, const std::vector<Subcommand>& list) {
  out << "usage: wheg <command> [flags]   (wheg <command> --help for its flags)\n\ncommands:\n";
  for (const auto& c : list) {
    out << "  " << c.name << std::string(c.name.size() < 14 ? 14 - c.name.size() : 1, ' ')
        << c.summary() << "\n";
  }
}

}  // namespace
}  // namespace wheg::app

int main(int argc, char** argv) {
  using namespace wheg::app;
  const auto list = subcommands();
  if (argc < 2 || std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h") {
    print_usage(argc < 2 ? std::cerr : std::cout, list);
    return argc < 2 ? kExitBadInput : kExitOk;
  }
  const std::string_view name = argv[1];
  for (const auto& c : list) {
    if (c.name != name) continue;
    Args args(std::vector<std::string>(argv + 2, argv + argc));
    const Paths paths = discover_paths(argv[0]);
    CommandContext ctx{args, std::cout, std::cerr, paths};
    return c.run(ctx);
  }
  std::cerr << "wheg: unknown command \"" << name << "\"\n";
  print_usage(std::cerr, list);
  return kExitBadInput;
}
