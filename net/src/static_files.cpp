#include <algorithm>
#include <array>
#include <cctype>
#include <system_error>
#include <utility>
#include <vector>

#include <wheg/core/session_recording.hpp>
#include <wheg/net/static_files.hpp>

#include "json_writer.hpp"

namespace wheg::net {
namespace {

namespace fs = std::filesystem;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool percent_decode(std::string_view in, std::string& out) {
  out.clear();
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out += in[i];
      continue;
    }
    if (i + 2 >= in.size()) return false;
    const int hi = hex_value(in[i + 1]);
    const int lo = hex_value(in[i + 2]);
    if (hi < 0 || lo < 0) return false;
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return true;
}

StaticLookup refuse(StaticLookup::Result result, std::string reason) {
  StaticLookup lookup;
  lookup.result = result;
  lookup.reason = std::move(reason);
  return lookup;
}

// True when `inner` is `outer` or below it (both canonical).
bool is_within(const fs::path& outer, const fs::path& inner) {
  auto o = outer.begin();
  auto i = inner.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *o != *i) return false;
  }
  return true;
}

// True when `link` is a symlink whose target lies outside `real_root`, whether or not the
// target exists (a folder link out of the root is refused even where nothing is behind it).
bool links_outside(const fs::path& real_root, const fs::path& link) {
  std::error_code ec;
  if (!fs::is_symlink(link, ec)) return false;
  fs::path target = fs::read_symlink(link, ec);
  if (ec) return true;
  if (target.is_relative()) target = link.parent_path() / target;
  const fs::path real = fs::weakly_canonical(target, ec);
  return ec || !is_within(real_root, real);
}

}  // namespace

StaticLookup resolve_static_path(const fs::path& root, std::string_view target) {
  using Result = StaticLookup::Result;
  const auto cut = target.find_first_of("?#");
  const std::string_view raw = target.substr(0, cut);
  if (raw.empty() || raw.front() != '/')
    return refuse(Result::bad_request, "target must be a path");

  std::string decoded;
  if (!percent_decode(raw, decoded)) return refuse(Result::bad_request, "bad percent-escape");
  if (decoded.find('\0') != std::string::npos || decoded.find('\\') != std::string::npos) {
    return refuse(Result::forbidden, "forbidden character");
  }

  std::vector<std::string> segments;
  std::size_t start = 1;
  while (start <= decoded.size()) {
    const auto end = std::min(decoded.find('/', start), decoded.size());
    const std::string segment = decoded.substr(start, end - start);
    if (segment == "..") return refuse(Result::forbidden, "path traversal");
    if (segment == ".") {
      start = end + 1;
      continue;
    }
    if (!segment.empty() && segment.front() == '.') return refuse(Result::forbidden, "hidden file");
    if (!segment.empty()) segments.push_back(segment);
    start = end + 1;
  }

  std::error_code ec;
  const fs::path real_root = fs::canonical(root, ec);
  if (ec) return refuse(Result::not_found, "no web root");
  // Each step is checked before anything below it is looked up: a link out of the root is a
  // 403 as documented, not a 404 for what is missing behind it.
  fs::path path = real_root;
  for (const auto& segment : segments) {
    path /= segment;
    if (links_outside(real_root, path)) return refuse(Result::forbidden, "outside the web root");
  }
  if (fs::is_directory(path, ec)) {
    path /= "index.html";
    if (links_outside(real_root, path)) return refuse(Result::forbidden, "outside the web root");
  }

  const fs::path real = fs::canonical(path, ec);
  if (ec) return refuse(Result::not_found, "no such file");
  if (!is_within(real_root, real)) return refuse(Result::forbidden, "outside the web root");
  if (!fs::is_regular_file(real, ec)) return refuse(Result::not_found, "not a file");
  StaticLookup found;
  found.result = Result::found;
  found.file = real;
  return found;
}

bool is_data_target(std::string_view target) {
  const std::string_view path = target.substr(0, target.find_first_of("?#"));
  return path == "/data" || path.starts_with(kDataPrefix);
}

StaticLookup resolve_data_path(const fs::path& root, std::string_view target) {
  using Result = StaticLookup::Result;
  const std::string_view path = target.substr(0, target.find_first_of("?#"));
  if (path == "/data" || path == kDataPrefix) {
    StaticLookup listing;
    listing.result = Result::found;
    listing.listing = true;
    return listing;
  }
  if (!path.starts_with(kDataPrefix)) return refuse(Result::not_found, "not a data path");
  std::string name;
  if (!percent_decode(path.substr(kDataPrefix.size()), name)) {
    return refuse(Result::bad_request, "bad percent-escape");
  }
  if (name.find('\0') != std::string::npos || name.find('\\') != std::string::npos) {
    return refuse(Result::forbidden, "forbidden character");
  }
  if (name.find('/') != std::string::npos || name == "..") {
    return refuse(Result::forbidden, "recordings are plain file names, without folders");
  }
  if (!is_plain_csv_name(name)) {
    return refuse(Result::not_found,
                  "no recording named '" + name +
                      "': recordings are plain .csv names of letters, digits, '.', '_', '-'");
  }
  std::error_code ec;
  const fs::path real_root = fs::canonical(root, ec);
  if (ec)
    return refuse(Result::not_found, "no recording named '" + name + "' (no data folder yet)");
  const fs::path real = fs::canonical(real_root / name, ec);
  if (ec) return refuse(Result::not_found, "no recording named '" + name + "'");
  if (real.parent_path() != real_root) return refuse(Result::forbidden, "outside the data folder");
  if (!fs::is_regular_file(real, ec))
    return refuse(Result::not_found, "'" + name + "' is not a file");
  StaticLookup found;
  found.result = Result::found;
  found.file = real;
  return found;
}

std::string data_listing_json(const fs::path& root) {
  struct Entry {
    std::string name;
    std::uintmax_t bytes;
  };
  std::vector<Entry> entries;
  std::error_code ec;
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code file_ec;
    // Recordings are regular files; symlinks are left out of the listing.
    if (!is_plain_csv_name(name) || it->is_symlink(file_ec)) continue;
    if (!it->is_regular_file(file_ec) || file_ec) continue;
    const auto bytes = it->file_size(file_ec);
    if (file_ec) continue;
    entries.push_back({name, bytes});
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.name < b.name; });
  std::string out;
  detail::JsonWriter w(out);
  w.begin_object();
  w.key("files").begin_array();
  for (const auto& entry : entries) {
    w.begin_object();
    w.key("name").string(entry.name);
    w.key("bytes").integer(static_cast<std::uint64_t>(entry.bytes));
    w.key("url").string(std::string(kDataPrefix) + entry.name);
    w.end_object();
  }
  w.end_array();
  w.end_object();
  return out;
}

std::string_view mime_type(std::string_view file_name) {
  struct Entry {
    std::string_view extension;
    std::string_view type;
  };
  static constexpr std::array<Entry, 28> kTypes{{
      {"html", "text/html; charset=utf-8"},
      {"htm", "text/html; charset=utf-8"},
      {"css", "text/css; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"},
      {"mjs", "text/javascript; charset=utf-8"},
      {"json", "application/json"},
      {"map", "application/json"},
      {"txt", "text/plain; charset=utf-8"},
      {"csv", "text/csv; charset=utf-8"},
      {"md", "text/markdown; charset=utf-8"},
      {"xml", "application/xml"},
      {"wasm", "application/wasm"},
      {"png", "image/png"},
      {"jpg", "image/jpeg"},
      {"jpeg", "image/jpeg"},
      {"gif", "image/gif"},
      {"webp", "image/webp"},
      {"svg", "image/svg+xml"},
      {"ico", "image/vnd.microsoft.icon"},
      {"woff", "font/woff"},
      {"woff2", "font/woff2"},
      {"ttf", "font/ttf"},
      {"glb", "model/gltf-binary"},
      {"gltf", "model/gltf+json"},
      {"obj", "model/obj"},
      {"stl", "model/stl"},
      {"ply", "application/octet-stream"},
      {"bin", "application/octet-stream"},
  }};
  const auto dot = file_name.rfind('.');
  if (dot == std::string_view::npos) return "application/octet-stream";
  std::string extension(file_name.substr(dot + 1));
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const auto& entry : kTypes) {
    if (entry.extension == extension) return entry.type;
  }
  return "application/octet-stream";
}

}  // namespace wheg::net
