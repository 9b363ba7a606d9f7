#pragma once
// The access token (docs/security.md, finding 8): where it comes from (generated, or read
// from a file that only its owner may read), how a request presents it (`?token=` or an
// `Authorization: Bearer` header), how it is compared, and how wrong guesses are slowed
// down. Pure functions and a small class, tested without sockets.

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <wheg/core/expected.hpp>

namespace wheg::net {

// 32 random bytes from the kernel's CSPRNG (getrandom(2), the source of /dev/urandom) as 43
// URL-safe characters (base64url, no padding): 256 bits, nothing to escape in a URL.
Expected<std::string> generate_token();

// The content of `path`, trimmed of surrounding whitespace. Refused (naming the path) when
// it cannot be read, is empty, longer than kMaxTokenChars, or readable or writable by group
// or others (the mode is named, as ssh does for keys).
Expected<std::string> read_token_file(const std::filesystem::path& path);

// Compared in time that does not depend on where they differ.
bool same_token(std::string_view a, std::string_view b);

// The token a request presents: the `token` query parameter of `target` (percent-decoded)
// or else an `Authorization: Bearer T` (or `token T`) header; nothing when neither is there.
std::optional<std::string> presented_token(std::string_view target, std::string_view authorization);

// Wrong tokens on one connection: each failure is answered after a delay that doubles
// (base, 2 base, 4 base...), and the connection is closed after `max_failures`.
class TokenThrottle {
 public:
  struct Verdict {
    std::chrono::milliseconds delay{0};
    bool close = false;
    unsigned failures = 0;  // so far on this connection, this one included
  };
  TokenThrottle(unsigned max_failures, std::chrono::milliseconds base_delay)
      : max_failures_(max_failures), base_delay_(base_delay) {}

  Verdict fail();

 private:
  unsigned max_failures_;
  std::chrono::milliseconds base_delay_;
  unsigned failures_ = 0;
};

}  // namespace wheg::net
