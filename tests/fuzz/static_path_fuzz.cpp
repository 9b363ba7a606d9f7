// Fuzz target for the static-file resolver: any request target in, and whatever it finds
// must be a regular file inside the web root (no traversal, no hidden files, no symlink out).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <wheg/net/static_files.hpp>

namespace {

namespace fs = std::filesystem;

// A small web root with a folder, an index, a hidden folder and a symlink out of the root.
struct WebRoot {
  WebRoot() {
    base = fs::temp_directory_path() / ("wheg-fuzz-static-" + std::to_string(::getpid()));
    root = base / "web";
    fs::create_directories(root / "js");
    fs::create_directories(root / ".git");
    std::ofstream(root / "index.html") << "x";
    std::ofstream(root / "js" / "app.js") << "x";
    std::ofstream(root / ".git" / "config") << "x";
    std::ofstream(base / "secret.txt") << "x";
    std::error_code ec;
    fs::create_symlink(base / "secret.txt", root / "link.txt", ec);
    real_root = fs::canonical(root);
  }
  ~WebRoot() {
    std::error_code ec;
    fs::remove_all(base, ec);
  }
  fs::path base, root, real_root;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const WebRoot web;
  const std::string_view target(reinterpret_cast<const char*>(data), size);
  const auto lookup = wheg::net::resolve_static_path(web.root, target);
  if (lookup.result == wheg::net::StaticLookup::Result::found) {
    const auto relative = lookup.file.lexically_relative(web.real_root);
    const std::string text = relative.string();
    if (relative.empty() || text.rfind("..", 0) == 0 || text.find("/.") != std::string::npos ||
        text.front() == '.' || !fs::is_regular_file(lookup.file)) {
      std::fprintf(stderr, "escaped the web root: '%s' -> %s\n", std::string(target).c_str(),
                   lookup.file.c_str());
      std::abort();
    }
  }
  (void)wheg::net::mime_type(target);
  return 0;
}
