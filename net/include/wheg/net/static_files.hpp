#pragma once
// Request target -> file under the web root, or a recording under the data folder, as pure
// functions (tested without sockets).

#include <filesystem>
#include <string>
#include <string_view>

namespace wheg::net {

struct StaticLookup {
  enum class Result { found, bad_request, forbidden, not_found };
  Result result = Result::not_found;
  std::filesystem::path file;  // when found: a regular file inside the root
  bool listing = false;        // data route only: found, and the target is the folder itself
  std::string reason;          // when not found, for logs and the error page
};

// `target` is the HTTP request target ("/", "/js/app.js?v=2"). Percent-escapes are decoded;
// "..", hidden segments (".git"), backslashes and NUL are refused, and so is anything whose
// real path (symlinks followed) leaves `root`. A folder maps to its index.html.
StaticLookup resolve_static_path(const std::filesystem::path& root, std::string_view target);

// The data route: recordings (docs/api.md, record) are served from the data folder at
// /data/<file>.csv, and /data/ lists them.
inline constexpr std::string_view kDataPrefix = "/data/";

// True when the path of `target` (query and fragment cut) is "/data" or starts with "/data/".
bool is_data_target(std::string_view target);

// "/data/<file>.csv" -> that regular file directly in `root`. The name is percent-decoded and
// must be a plain csv name (no folders: "..", "/", backslashes and NUL are forbidden, other names
// not_found); symlinks out of `root` are forbidden. "/data" and "/data/" are found with
// `listing` set.
StaticLookup resolve_data_path(const std::filesystem::path& root, std::string_view target);

// The /data/ listing: {"files": [{"name": "a.csv", "bytes": 123, "url": "/data/a.csv"}, ...]},
// the regular files with plain csv names directly in `root`, sorted by name (none when `root`
// does not exist yet).
std::string data_listing_json(const std::filesystem::path& root);

// Content-Type for a file name by its extension; application/octet-stream when unknown.
std::string_view mime_type(std::string_view file_name);

}  // namespace wheg::net
