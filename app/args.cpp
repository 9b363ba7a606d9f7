#include "args.hpp"

#include <charconv>
#include <cmath>

namespace wheg::app {
namespace {

std::optional<double> parse_double(const std::string& text) {
  double x = 0.0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, x);
  if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
  return x;
}

}  // namespace

Args::Args(std::vector<std::string> words) {
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (w == "--help" || w == "-h") {
      help_ = true;
    } else if (w.rfind("--", 0) == 0 && w.size() > 2) {
      const auto eq = w.find('=');
      if (eq != std::string::npos) {
        flags_.push_back({w.substr(2, eq - 2), w.substr(eq + 1)});
      } else if (i + 1 < words.size() &&
                 (words[i + 1].rfind("--", 0) != 0 || parse_double(words[i + 1]))) {
        flags_.push_back({w.substr(2), words[i + 1]});
        ++i;
      } else {
        flags_.push_back({w.substr(2), std::nullopt});
      }
    } else {
      positional_.push_back(w);
    }
  }
}

const Args::Flag* Args::find(std::string_view flag) {
  asked_.emplace(flag);
  const Flag* found = nullptr;
  for (const auto& f : flags_) {
    if (f.name == flag) found = &f;  // the last one given wins
  }
  return found;
}

std::optional<std::string> Args::text(std::string_view flag) {
  const Flag* f = find(flag);
  if (f == nullptr) return std::nullopt;
  if (!f->value) {
    if (!parse_error_) parse_error_ = Error{"needs a value", "--" + std::string(flag)};
    return std::nullopt;
  }
  return f->value;
}

std::vector<std::string> Args::texts(std::string_view flag) {
  asked_.emplace(flag);
  std::vector<std::string> out;
  for (const auto& f : flags_) {
    if (f.name != flag) continue;
    if (!f.value) {
      if (!parse_error_) parse_error_ = Error{"needs a value", "--" + std::string(flag)};
      continue;
    }
    out.push_back(*f.value);
  }
  return out;
}

std::string Args::text_or(std::string_view flag, std::string fallback) {
  auto v = text(flag);
  return v ? *v : std::move(fallback);
}

Expected<double> Args::number(std::string_view flag, Range range) {
  const Flag* f = find(flag);
  const std::string name = "--" + std::string(flag);
  if (f == nullptr) return Error{"is required", name};
  if (!f->value) return Error{"needs a number", name};
  auto x = parse_double(*f->value);
  if (!x) return Error{"must be a number (got \"" + *f->value + "\")", name};
  if (!range.contains(*x)) return Error{range.describe() + " (got " + *f->value + ")", name};
  return *x;
}

Expected<double> Args::number_or(std::string_view flag, double fallback, Range range) {
  if (find(flag) == nullptr) return fallback;
  return number(flag, range);
}

Expected<long long> Args::integer_or(std::string_view flag, long long fallback, long long min,
                                     long long max) {
  const Flag* f = find(flag);
  const std::string name = "--" + std::string(flag);
  if (f == nullptr) return fallback;
  if (!f->value) return Error{"needs an integer", name};
  long long x = 0;
  const char* end = f->value->data() + f->value->size();
  auto [ptr, ec] = std::from_chars(f->value->data(), end, x);
  if (ec != std::errc() || ptr != end || f->value->empty()) {
    return Error{"must be an integer (got \"" + *f->value + "\")", name};
  }
  if (x < min || x > max) {
    return Error{"must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
                     "] (got " + *f->value + ")",
                 name};
  }
  return x;
}

bool Args::present(std::string_view flag) {
  return find(flag) != nullptr;
}

Status Args::finish() const {
  if (parse_error_) return *parse_error_;
  for (const auto& f : flags_) {
    if (asked_.find(f.name) == asked_.end()) {
      return Error{"unknown flag (see --help)", "--" + f.name};
    }
  }
  return {};
}

}  // namespace wheg::app
