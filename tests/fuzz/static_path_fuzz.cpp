// Fuzz target for the static-file and recording resolvers: any request target in, and
// whatever they find must be a regular file inside the web root (no traversal, no hidden
// files, no symlink out), or a plain .csv file directly in the data folder.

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
    fs::create_directories(base / "data" / "sub");
    std::ofstream(base / "data" / "run-1.csv") << "t_s\n0\n";
    std::ofstream(base / "data" / "sub" / "deep.csv") << "x";
    fs::create_symlink(base / "secret.txt", base / "data" / "link.csv", ec);
    data_root = fs::canonical(base / "data");
  }
  ~WebRoot() {
    std::error_code ec;
    fs::remove_all(base, ec);
  }
  fs::path base, root, real_root, data_root;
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
  if (wheg::net::is_data_target(target)) {
    const auto found = wheg::net::resolve_data_path(web.data_root, target);
    if (found.result == wheg::net::StaticLookup::Result::found && !found.listing &&
        (found.file.parent_path() != web.data_root || found.file.extension() != ".csv" ||
         !fs::is_regular_file(found.file))) {
      std::fprintf(stderr, "escaped the data folder: '%s' -> %s\n", std::string(target).c_str(),
                   found.file.c_str());
      std::abort();
    }
  }
  (void)wheg::net::mime_type(target);
  return 0;
}
