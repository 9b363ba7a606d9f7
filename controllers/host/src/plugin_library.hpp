#pragma once
// Internal: an opened plugin library. Shared by the registry and the controllers made from
// it, so the code stays mapped while any instance lives.

#include <wheg/controller_api.h>
#include <wheg/controllers/host.hpp>

namespace wheg::controllers {

class PluginLibrary {
 public:
  PluginLibrary() = default;
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;
  ~PluginLibrary();

  // Only the version 1 prefix of the table may be read through this (see set_params()).
  const wheg_controller_plugin& table() const { return *table_; }
  const PluginInfo& info() const { return info_; }
  // The table's set_params, or null (a version 1 table, or none given).
  using SetParamsFn = int (*)(void*, const double*, std::size_t, char*, std::size_t);
  SetParamsFn set_params() const { return set_params_; }

 private:
  friend Expected<std::shared_ptr<const PluginLibrary>> load_plugin(
      const std::filesystem::path& file);

  void* handle_ = nullptr;
  const wheg_controller_plugin* table_ = nullptr;
  SetParamsFn set_params_ = nullptr;
  PluginInfo info_;
};

}  // namespace wheg::controllers
