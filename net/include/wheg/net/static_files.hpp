#pragma once
// Request target -> file under the web root, as a pure function (tested without sockets).

#include <filesystem>
#include <string>
#include <string_view>

namespace wheg::net {

struct StaticLookup {
  enum class Result { found, bad_request, forbidden, not_found };
  Result result = Result::not_found;
  std::filesystem::path file;  // when found: a regular file inside the root
  std::string reason;          // when not found, for logs and the error page
};

// `target` is the HTTP request target ("/", "/js/app.js?v=2"). Percent-escapes are decoded;
// "..", hidden segments (".git"), backslashes and NUL are refused, and so is anything whose
// real path (symlinks followed) leaves `root`. A folder maps to its index.html.
StaticLookup resolve_static_path(const std::filesystem::path& root, std::string_view target);

// Content-Type for a file name by its extension; application/octet-stream when unknown.
std::string_view mime_type(std::string_view file_name);

}  // namespace wheg::net
