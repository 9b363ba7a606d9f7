// Opening and checking plugin files, and the registry of plugin folders.

#include "plugin_library.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <system_error>

#include <wheg/controller_api.h>
#include <wheg/controllers/host.hpp>

namespace wheg::controllers {
namespace {

Error refuse(const std::filesystem::path& file, std::string reason) {
  return Error{std::move(reason), file.string()};
}

bool valid_name(const char* name) {
  if (name == nullptr || *name == '\0' || std::strlen(name) > 64) return false;
  for (const char* c = name; *c != '\0'; ++c) {
    const bool ok = (*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') || *c == '_' || *c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string text_or_empty(const char* s) {
  return s != nullptr ? std::string(s) : std::string();
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// Checks the table and copies what the host needs into PluginInfo. `t` may be a version 1
// table, which ends before set_params: nothing past its struct_size is read.
Expected<PluginInfo> read_table(const wheg_controller_plugin& t,
                                const std::filesystem::path& file) {
  if (t.abi_version < WHEG_CONTROLLER_ABI_VERSION_MIN ||
      t.abi_version > WHEG_CONTROLLER_ABI_VERSION) {
    return refuse(file, "ABI version " + std::to_string(t.abi_version) + ", this host speaks " +
                            std::to_string(WHEG_CONTROLLER_ABI_VERSION_MIN) + " to " +
                            std::to_string(WHEG_CONTROLLER_ABI_VERSION));
  }
  const std::size_t needed =
      t.abi_version == 1 ? WHEG_CONTROLLER_PLUGIN_V1_SIZE : sizeof(wheg_controller_plugin);
  if (t.struct_size < needed) {
    return refuse(file, "plugin table is " + std::to_string(t.struct_size) + " bytes, ABI " +
                            std::to_string(t.abi_version) + " needs " + std::to_string(needed));
  }
  if (!valid_name(t.name)) {
    return refuse(file, "plugin name must be 1-64 characters of [a-z0-9_-]");
  }
  if (t.create == nullptr || t.destroy == nullptr || t.reset == nullptr || t.update == nullptr) {
    return refuse(file, "plugin table lacks create, destroy, reset or update");
  }
  PluginInfo info;
  info.name = t.name;
  info.description = text_or_empty(t.description);
  info.file = file;
  info.abi_version = t.abi_version;
  info.live_params = t.abi_version >= 2 && t.set_params != nullptr;
  if (t.param_count > 256 || (t.param_count > 0 && t.params == nullptr)) {
    return refuse(file, "malformed parameter schema");
  }
  std::set<std::string, std::less<>> seen;
  for (std::size_t i = 0; i < t.param_count; ++i) {
    const wheg_param_spec& p = t.params[i];
    if (!valid_name(p.name)) {
      return refuse(file, "parameter " + std::to_string(i) + ": name must be of [a-z0-9_-]");
    }
    if (!seen.insert(p.name).second) {
      return refuse(file, "parameter " + std::string(p.name) + " appears twice");
    }
    if (!(std::isfinite(p.default_value) && std::isfinite(p.min_value) &&
          std::isfinite(p.max_value) && p.min_value <= p.default_value &&
          p.default_value <= p.max_value)) {
      return refuse(file, "parameter " + std::string(p.name) + ": default " +
                              number(p.default_value) + " is out of its range [" +
                              number(p.min_value) + ", " + number(p.max_value) + "]");
    }
    info.params.push_back({p.name, text_or_empty(p.unit), text_or_empty(p.description),
                           p.default_value, p.min_value, p.max_value});
  }
  if (t.state_count > 4096 || (t.state_count > 0 && t.state_names == nullptr)) {
    return refuse(file, "malformed state names");
  }
  for (std::size_t i = 0; i < t.state_count; ++i) {
    if (t.state_names[i] == nullptr || *t.state_names[i] == '\0') {
      return refuse(file, "state name " + std::to_string(i) + " is empty");
    }
    info.state_names.emplace_back(t.state_names[i]);
  }
  return info;
}

}  // namespace

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

Expected<std::shared_ptr<const PluginLibrary>> load_plugin(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return refuse(file, "no such file");
  auto library = std::shared_ptr<PluginLibrary>(new PluginLibrary());
  dlerror();
  library->handle_ = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library->handle_ == nullptr) {
    const char* why = dlerror();
    return refuse(file, std::string("cannot load: ") + (why != nullptr ? why : "unknown error"));
  }
  void* symbol = dlsym(library->handle_, WHEG_CONTROLLER_ENTRY_NAME);
  if (symbol == nullptr) {
    return refuse(file, std::string("missing entry point ") + WHEG_CONTROLLER_ENTRY_NAME +
                            " (not a wheg controller plugin)");
  }
  // dlsym hands out an object pointer; copy its bits into the function pointer type.
  wheg_controller_entry_fn entry = nullptr;
  static_assert(sizeof(entry) == sizeof(symbol));
  std::memcpy(&entry, &symbol, sizeof(entry));
  const wheg_controller_plugin* table = nullptr;
  try {
    table = entry();
  } catch (...) {
    return refuse(file, "entry point threw an exception");
  }
  if (table == nullptr) return refuse(file, "entry point returned no table");
  auto info = read_table(*table, file);
  if (!info) return info.error();
  library->table_ = table;
  if (info->live_params) library->set_params_ = table->set_params;
  library->info_ = std::move(*info);
  return std::shared_ptr<const PluginLibrary>(std::move(library));
}

const PluginInfo& plugin_info(const PluginLibrary& library) {
  return library.info();
}

Registry Registry::scan(const std::vector<std::filesystem::path>& folders) {
  Registry registry;
  for (const auto& folder : folders) {
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec)) {
      registry.refused_.push_back(refuse(folder, "plugin folder does not exist"));
      continue;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
      if (entry.path().extension() == ".so" && entry.is_regular_file(ec)) {
        files.push_back(entry.path());
      }
    }
    std::sort(files.begin(), files.end());
    for (const auto& file : files) (void)registry.add(file);
  }
  return registry;
}

Status Registry::add(const std::filesystem::path& file) {
  auto library = load_plugin(file);
  if (!library) {
    refused_.push_back(library.error());
    return library.error();
  }
  const PluginInfo& info = (*library)->info();
  if (const PluginInfo* other = find(info.name); other != nullptr) {
    Error e = refuse(file, "duplicate controller name '" + info.name + "' (already loaded from " +
                               other->file.string() + ")");
    refused_.push_back(e);
    return e;
  }
  libraries_.push_back(std::move(*library));
  return {};
}

std::vector<PluginInfo> Registry::plugins() const {
  std::vector<PluginInfo> list;
  for (const auto& lib : libraries_) list.push_back(lib->info());
  return list;
}

const PluginInfo* Registry::find(std::string_view name) const {
  for (const auto& lib : libraries_) {
    if (lib->info().name == name) return &lib->info();
  }
  return nullptr;
}

Expected<std::unique_ptr<Controller>> Registry::create(std::string_view name,
                                                       const RobotDescription& robot,
                                                       const ControllerParams& params) const {
  for (const auto& lib : libraries_) {
    if (lib->info().name == name) return create_controller(lib, robot, params);
  }
  std::string known;
  for (const auto& lib : libraries_) known += (known.empty() ? "" : ", ") + lib->info().name;
  return Error{
      "no controller plugin of that name (found: " + (known.empty() ? "none" : known) + ")",
      std::string(name)};
}

Expected<ControllerParams> parse_param_list(std::string_view text) {
  ControllerParams values;
  while (!text.empty()) {
    const auto comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    text = comma == std::string_view::npos ? std::string_view() : text.substr(comma + 1);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0) {
      return Error{"expected name=value, got \"" + std::string(item) + "\"", "--param"};
    }
    const std::string name(item.substr(0, eq));
    const std::string value(item.substr(eq + 1));
    char* end = nullptr;
    const double x = std::strtod(value.c_str(), &end);
    if (value.empty() || end == nullptr || *end != '\0' || !std::isfinite(x)) {
      return Error{"\"" + value + "\" is not a number", "--param " + name};
    }
    values[name] = x;
  }
  return values;
}

}  // namespace wheg::controllers
