#include <arpa/inet.h>

#include <algorithm>
#include <array>
#include <cctype>

#include <wheg/net/request_guard.hpp>

namespace wheg::net {
namespace {

constexpr std::size_t kMaxHostChars = 253;

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

bool all_digits(std::string_view text) {
  return !text.empty() && text.size() <= 5 &&
         std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}

bool name_chars(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '-' || c == '.' || c == '_';
  });
}

struct HostPort {
  std::string name;  // lower-case, without brackets
  bool bracketed = false;
  std::string port;  // digits, or empty
};

// "name", "name:port", "[v6]" or "[v6]:port".
std::optional<HostPort> split_host(std::string_view text) {
  HostPort out;
  std::string_view rest;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    out.name = lower(text.substr(1, close - 1));
    out.bracketed = true;
    rest = text.substr(close + 1);
  } else {
    const auto colon = text.find(':');
    out.name = lower(text.substr(0, colon));
    if (colon != std::string_view::npos) rest = text.substr(colon);
  }
  if (!rest.empty()) {
    if (rest.front() != ':' || !all_digits(rest.substr(1))) return std::nullopt;
    out.port = std::string(rest.substr(1));
  }
  if (out.name.empty() || out.name.size() > kMaxHostChars) return std::nullopt;
  if (!out.bracketed && !name_chars(out.name)) return std::nullopt;
  return out;
}

bool is_loopback_v4(const std::string& name) {
  in_addr address{};
  if (inet_pton(AF_INET, name.c_str(), &address) != 1) return false;
  return (ntohl(address.s_addr) >> 24) == 127;
}

bool is_loopback_v6(const std::string& name) {
  in6_addr address{};
  if (inet_pton(AF_INET6, name.c_str(), &address) != 1) return false;
  return IN6_IS_ADDR_LOOPBACK(&address);
}

// The same address, however it is written ("::1" and "0:0::1").
bool same_address(const std::string& a, const std::string& b) {
  std::array<unsigned char, 16> x{};
  std::array<unsigned char, 16> y{};
  for (const int family : {AF_INET, AF_INET6}) {
    if (inet_pton(family, a.c_str(), x.data()) == 1 &&
        inet_pton(family, b.c_str(), y.data()) == 1) {
      return x == y;
    }
  }
  return false;
}

bool served_name(const AccessPolicy& policy, const HostPort& host) {
  if (host.bracketed) {
    return is_loopback_v6(host.name) || same_address(host.name, policy.bind_address) ||
           std::find(policy.allowed_hosts.begin(), policy.allowed_hosts.end(), host.name) !=
               policy.allowed_hosts.end();
  }
  return host.name == "localhost" || is_loopback_v4(host.name) ||
         same_address(host.name, policy.bind_address) ||
         std::find(policy.allowed_hosts.begin(), policy.allowed_hosts.end(), host.name) !=
             policy.allowed_hosts.end();
}

// "scheme://host[:port]" lower-cased, the default port of the scheme dropped.
std::optional<std::string> canonical_origin(std::string_view text) {
  const std::string origin = lower(text);
  for (const std::string_view scheme : {"http://", "https://"}) {
    if (!origin.starts_with(scheme)) continue;
    const auto host = split_host(std::string_view(origin).substr(scheme.size()));
    if (!host) return std::nullopt;
    const bool default_port =
        host->port.empty() || (scheme == "http://" ? host->port == "80" : host->port == "443");
    const std::string name = host->bracketed ? "[" + host->name + "]" : host->name;
    return std::string(scheme) + name + (default_port ? "" : ":" + host->port);
  }
  return std::nullopt;
}

}  // namespace

Expected<std::string> normalize_allowed_host(std::string_view text) {
  std::string_view name = text;
  if (name.size() > 2 && name.front() == '[' && name.back() == ']') {
    const std::string inside = lower(name.substr(1, name.size() - 2));
    in6_addr address{};
    if (inet_pton(AF_INET6, inside.c_str(), &address) != 1) {
      return Error{"'" + std::string(text) + "' is not an IPv6 address in brackets",
                   "--allow-host"};
    }
    return inside;
  }
  if (name.empty() || name.size() > kMaxHostChars || !name_chars(name)) {
    return Error{"'" + std::string(text) +
                     "' is not a host name: letters, digits, '.', '-' and '_', 1 to 253, no port",
                 "--allow-host"};
  }
  return lower(name);
}

Expected<std::string> normalize_allowed_origin(std::string_view text) {
  auto origin = canonical_origin(text);
  if (!origin) {
    return Error{"'" + std::string(text) +
                     "' is not an origin: http://host[:port] or https://host[:port], no path",
                 "--allow-origin"};
  }
  return *origin;
}

std::optional<std::string> refuse_host(const AccessPolicy& policy, std::string_view host_header) {
  if (host_header.empty()) return "a Host header is required";
  const auto host = split_host(host_header);
  if (!host) return "malformed Host header";
  if (!served_name(policy, *host)) {
    return "host '" + host->name +
           "' is not served: use localhost or a loopback address, or start the server with "
           "--allow-host";
  }
  return std::nullopt;
}

std::optional<std::string> refuse_origin(const AccessPolicy& policy, std::string_view host_header,
                                         std::optional<std::string_view> origin) {
  if (!origin) return std::nullopt;
  if (lower(*origin) == "null") return "origin 'null' is not allowed";
  const auto given = canonical_origin(*origin);
  const auto own = canonical_origin("http://" + std::string(host_header));
  if (given && own && *given == *own) return std::nullopt;
  if (given && std::find(policy.allowed_origins.begin(), policy.allowed_origins.end(), *given) !=
                   policy.allowed_origins.end()) {
    return std::nullopt;
  }
  return "origin '" + std::string(origin->substr(0, 200)) +
         "' is not allowed: only the server's own page, or one given with --allow-origin";
}

}  // namespace wheg::net
