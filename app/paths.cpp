#include "paths.hpp"

#include <cstdlib>
#include <string_view>

namespace wheg::app {

Paths discover_paths(const char* /*argv0*/) {
  Paths paths;
  // An installed binary finds its plugins next to it (<prefix>/lib/wheg/plugins).
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const auto installed =
      ec ? std::filesystem::path() : exe.parent_path().parent_path() / "lib" / "wheg" / "plugins";
  const char* asset_env = std::getenv("WHEG_ASSET_DIR");
  paths.asset_dir = asset_env != nullptr && *asset_env != '\0' ? asset_env : WHEG_ASSET_DIR;
  // The build's own plugins while the build folder exists, else the installed ones.
  if (std::filesystem::is_directory(WHEG_PLUGIN_DIR, ec) || installed.empty()) {
    paths.plugin_dirs.emplace_back(WHEG_PLUGIN_DIR);
  } else {
    paths.plugin_dirs.push_back(installed);
  }
  if (const char* env = std::getenv("WHEG_PLUGIN_PATH"); env != nullptr) {
    std::string_view rest(env);
    while (!rest.empty()) {
      const auto colon = rest.find(':');
      const auto part = rest.substr(0, colon);
      if (!part.empty()) paths.plugin_dirs.emplace_back(std::string(part));
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  return paths;
}

Expected<std::filesystem::path> resolve_asset(const Paths& paths, const std::string& kind,
                                              const std::string& spec) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(spec, ec)) return std::filesystem::path(spec);
  const bool looks_like_path =
      spec.find('/') != std::string::npos || spec.find(".json") != std::string::npos;
  if (!looks_like_path) {
    auto candidate = paths.asset_dir / kind / (spec + ".json");
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
  }
  std::string known;
  for (const auto& entry : std::filesystem::directory_iterator(paths.asset_dir / kind, ec)) {
    if (entry.path().extension() == ".json") {
      known += (known.empty() ? "" : ", ") + entry.path().stem().string();
    }
  }
  return Error{"no such file, and no " + kind + " of that name" +
                   (known.empty() ? std::string() : " (known: " + known + ")"),
               spec};
}

Expected<RobotDescription> load_robot(const Paths& paths, const std::string& spec) {
  if (spec.empty()) return default_robot_description();
  auto file = resolve_asset(paths, "robots", spec);
  if (!file) return Error{file.error().message, "--robot " + file.error().field};
  return load_robot_description(*file);
}

}  // namespace wheg::app
