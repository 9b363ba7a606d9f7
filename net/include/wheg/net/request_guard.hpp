#pragma once
// Who may talk to the server: the Host a request names (against DNS rebinding) and the
// Origin of a websocket upgrade (against cross-site websocket hijacking), as pure
// functions tested without sockets. docs/security.md says why; docs/api.md gives the rules.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/expected.hpp>

namespace wheg::net {

struct AccessPolicy {
  std::string bind_address;                  // the numeric address the server listens on
  std::vector<std::string> allowed_hosts;    // normalized by normalize_allowed_host
  std::vector<std::string> allowed_origins;  // normalized by normalize_allowed_origin
};

// A --allow-host value: a DNS name or a numeric address, without port; lower-cased.
Expected<std::string> normalize_allowed_host(std::string_view text);
// A --allow-origin value: "http://host[:port]" or "https://host[:port]", no path; lower-cased,
// without a default port.
Expected<std::string> normalize_allowed_origin(std::string_view text);

// The reason `host_header` is refused, or nothing when it is served: localhost, a loopback
// address (127.0.0.0/8, [::1]), the bound address or an allowed host, each with or without a
// port. An absent Host is refused.
std::optional<std::string> refuse_host(const AccessPolicy& policy, std::string_view host_header);

// The reason a websocket upgrade from `origin` (nullopt: no Origin header, a non-browser
// client) is refused, or nothing: allowed are no Origin, the server's own origin
// ("http://" + the Host it was reached by) and the allowed origins; "null" never is.
std::optional<std::string> refuse_origin(const AccessPolicy& policy, std::string_view host_header,
                                         std::optional<std::string_view> origin);

}  // namespace wheg::net
