#include <sys/random.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <wheg/net/protocol.hpp>
#include <wheg/net/token.hpp>

namespace wheg::net {
namespace {

constexpr std::size_t kTokenBytes = 32;

std::string base64url(const unsigned char* data, std::size_t size) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  std::string out;
  unsigned bits = 0;
  int count = 0;
  for (std::size_t i = 0; i < size; ++i) {
    bits = (bits << 8) | data[i];
    count += 8;
    while (count >= 6) {
      count -= 6;
      out += kAlphabet[(bits >> count) & 63u];
    }
  }
  if (count > 0) out += kAlphabet[(bits << (6 - count)) & 63u];
  return out;
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// application/x-www-form-urlencoded decoding ('+' is a space); nothing when malformed.
std::optional<std::string> percent_decode(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      out += ' ';
    } else if (text[i] != '%') {
      out += text[i];
    } else {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = hex_value(text[i + 1]);
      const int lo = hex_value(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out += static_cast<char>(hi * 16 + lo);
      i += 2;
    }
  }
  return out;
}

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

std::string octal_mode(unsigned mode) {
  std::array<char, 8> text{};
  std::snprintf(text.data(), text.size(), "%04o", mode & 07777u);
  return text.data();
}

}  // namespace

Expected<std::string> generate_token() {
  std::array<unsigned char, kTokenBytes> bytes{};
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = getrandom(bytes.data() + got, bytes.size() - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error{std::string("getrandom failed: ") + std::strerror(errno), "token"};
    }
    got += static_cast<std::size_t>(n);
  }
  return base64url(bytes.data(), bytes.size());
}

Expected<std::string> read_token_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    return Error{name + ": " + std::strerror(errno), "--token-file"};
  }
  if (!S_ISREG(info.st_mode)) return Error{name + ": not a regular file", "--token-file"};
  // Like ssh with a private key: a secret others can read is no secret.
  if ((info.st_mode & 077u) != 0) {
    return Error{"permissions " + octal_mode(info.st_mode) + " for '" + name +
                     "' are too open: the token file must not be accessible by group or "
                     "others (chmod 600 " +
                     name + ")",
                 "--token-file"};
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  if (!in) return Error{name + ": cannot be read", "--token-file"};
  const std::string_view token = trim(content.view());
  if (token.empty()) return Error{name + ": the file is empty", "--token-file"};
  if (token.size() > kMaxTokenChars) {
    return Error{name + ": a token is at most " + std::to_string(kMaxTokenChars) + " bytes",
                 "--token-file"};
  }
  return std::string(token);
}

bool same_token(std::string_view a, std::string_view b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i]) ^
            static_cast<unsigned char>(b.empty() ? 0 : b[i % b.size()]);
  }
  return diff == 0;
}

std::optional<std::string> presented_token(std::string_view target,
                                           std::string_view authorization) {
  const auto question = target.find('?');
  if (question != std::string_view::npos) {
    std::string_view query = target.substr(question + 1);
    query = query.substr(0, query.find('#'));
    while (!query.empty()) {
      const auto amp = query.find('&');
      const std::string_view pair = query.substr(0, amp);
      if (pair.starts_with("token=")) {
        if (auto value = percent_decode(pair.substr(6))) return value;
        return std::string();  // malformed: presented, and wrong
      }
      if (amp == std::string_view::npos) break;
      query.remove_prefix(amp + 1);
    }
  }
  const std::string_view auth = trim(authorization);
  for (const std::string_view scheme : {"Bearer ", "bearer ", "token ", "Token "}) {
    if (auth.starts_with(scheme)) return std::string(trim(auth.substr(scheme.size())));
  }
  return std::nullopt;
}

TokenThrottle::Verdict TokenThrottle::fail() {
  ++failures_;
  Verdict verdict;
  verdict.failures = failures_;
  verdict.delay = base_delay_ * (1u << std::min(failures_ - 1, 10u));
  verdict.close = failures_ >= max_failures_;
  return verdict;
}

}  // namespace wheg::net
