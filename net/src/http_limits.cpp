#include <wheg/net/http_limits.hpp>

namespace wheg::net {

HttpOverflow classify_long_head(std::string_view received, const HttpLimits& limits) {
  const auto line_end = received.find('\n');
  if (line_end == std::string_view::npos) return HttpOverflow::target;
  // "METHOD SP target SP version": the target is what lies between the first and last space.
  const std::string_view line = received.substr(0, line_end);
  const auto first = line.find(' ');
  const auto last = line.rfind(' ');
  if (first == std::string_view::npos || last <= first) return HttpOverflow::header;
  return check_target(line.substr(first + 1, last - first - 1), limits) == HttpOverflow::target
             ? HttpOverflow::target
             : HttpOverflow::header;
}

HttpOverflow check_target(std::string_view target, const HttpLimits& limits) {
  return target.size() > limits.target_bytes ? HttpOverflow::target : HttpOverflow::none;
}

HttpRefusal refusal_for(HttpOverflow overflow, const HttpLimits& limits) {
  switch (overflow) {
    case HttpOverflow::target:
      return {414, "URLs are limited to " + std::to_string(limits.target_bytes) + " bytes\n"};
    case HttpOverflow::header:
      return {431,
              "request headers are limited to " + std::to_string(limits.header_bytes) + " bytes\n"};
    case HttpOverflow::body:
      return {413,
              "request bodies are limited to " + std::to_string(limits.body_bytes) + " bytes\n"};
    case HttpOverflow::none:
      break;
  }
  return {500, "no limit was passed\n"};
}

}  // namespace wheg::net
