#pragma once
// The size limits of an HTTP request and the answer to one past them (414 URI too long, 431
// header fields too large, 413 payload too large), as pure functions tested without
// sockets; http_session.cpp applies them to what Beast's parser reports.

#include <cstddef>
#include <string>
#include <string_view>

namespace wheg::net {

struct HttpLimits {
  std::size_t target_bytes = 8 * 1024;   // the request target (the URL): 414 beyond
  std::size_t header_bytes = 16 * 1024;  // the whole head, request line included: 431 beyond
  std::size_t body_bytes = 64 * 1024;    // 413 beyond
};

enum class HttpOverflow { none, target, header, body };

// Which limit a request passed whose head did not fit in header_bytes, from the bytes of it
// that came: the target when the request line is not complete or its target is too long,
// the header fields otherwise.
HttpOverflow classify_long_head(std::string_view received, const HttpLimits& limits);

// The target of a request whose head fitted: too long, or none.
HttpOverflow check_target(std::string_view target, const HttpLimits& limits);

struct HttpRefusal {
  int status = 0;    // 414, 431 or 413
  std::string body;  // one line naming the limit
};

// The answer to a request past a limit; `overflow` is not none.
HttpRefusal refusal_for(HttpOverflow overflow, const HttpLimits& limits);

}  // namespace wheg::net
