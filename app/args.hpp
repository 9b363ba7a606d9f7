#pragma once
// Command-line flags of one subcommand: `--name value`, `--name=value` and bare switches.
// Every lookup is recorded so that finish() can refuse flags nobody asked for.

#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/expected.hpp>
#include <wheg/robot/json_reader.hpp>

namespace wheg::app {

class Args {
 public:
  explicit Args(std::vector<std::string> words);

  bool wants_help() const { return help_; }
  const std::vector<std::string>& positional() const { return positional_; }

  // A flag that takes a value.
  std::optional<std::string> text(std::string_view flag);
  std::string text_or(std::string_view flag, std::string fallback);
  // A flag that may be given more than once: every value, in order.
  std::vector<std::string> texts(std::string_view flag);
  // A number flag: the range is checked and the error names the flag.
  Expected<double> number(std::string_view flag, Range range);
  Expected<double> number_or(std::string_view flag, double fallback, Range range);
  Expected<long long> integer_or(std::string_view flag, long long fallback, long long min,
                                 long long max);
  // A bare switch (`--verbose`).
  bool present(std::string_view flag);

  // Error for an unknown flag or a flag given without its value.
  Status finish() const;

 private:
  struct Flag {
    std::string name;
    std::optional<std::string> value;
  };
  const Flag* find(std::string_view flag);

  std::vector<Flag> flags_;
  std::vector<std::string> positional_;
  std::set<std::string, std::less<>> asked_;
  std::optional<Error> parse_error_;
  bool help_ = false;
};

}  // namespace wheg::app
