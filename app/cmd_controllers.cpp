// `wheg controllers`: the controller plugins found in the plugin folders, with their
// parameters, and the files that were refused and why.

#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include <wheg/controllers/host.hpp>

#include "command.hpp"

namespace wheg::app {
namespace {

std::string range_text(const ParamSpec& p) {
  std::ostringstream s;
  s << "[" << p.min << ", " << p.max << "]";
  return s.str();
}

void print_text(std::ostream& out, const std::vector<std::filesystem::path>& dirs,
                const controllers::Registry& registry) {
  out << "plugin folders:";
  for (const auto& d : dirs) out << " " << d.string();
  out << "\n";
  for (const auto& info : registry.plugins()) {
    out << "\n" << info.name << "  (" << info.file.string() << ")\n  " << info.description << "\n";
    if (info.params.empty()) {
      out << "  no parameters\n";
      continue;
    }
    out << "  parameters:\n";
    for (const auto& p : info.params) {
      std::ostringstream head;
      head << p.name << " = " << p.default_value << (p.unit.empty() ? "" : " ") << p.unit;
      out << "    " << std::left << std::setw(24) << head.str() << std::setw(16) << range_text(p)
          << p.description << "\n";
    }
  }
  if (!registry.refused().empty()) {
    out << "\nrefused:\n";
    for (const auto& e : registry.refused()) out << "  " << e.field << ": " << e.message << "\n";
  }
}

nlohmann::ordered_json to_json(const std::vector<std::filesystem::path>& dirs,
                               const controllers::Registry& registry) {
  nlohmann::ordered_json doc;
  doc["plugin_dirs"] = nlohmann::ordered_json::array();
  for (const auto& d : dirs) doc["plugin_dirs"].push_back(d.string());
  doc["controllers"] = nlohmann::ordered_json::array();
  for (const auto& info : registry.plugins()) {
    nlohmann::ordered_json params = nlohmann::ordered_json::array();
    for (const auto& p : info.params) {
      params.push_back({{"name", p.name},
                        {"unit", p.unit},
                        {"default", p.default_value},
                        {"min", p.min},
                        {"max", p.max},
                        {"description", p.description}});
    }
    doc["controllers"].push_back({{"name", info.name},
                                  {"description", info.description},
                                  {"file", info.file.string()},
                                  {"parameters", params},
                                  {"state_names", info.state_names}});
  }
  doc["refused"] = nlohmann::ordered_json::array();
  for (const auto& e : registry.refused()) {
    doc["refused"].push_back({{"file", e.field}, {"reason", e.message}});
  }
  return doc;
}

}  // namespace

const char* cmd_controllers_summary() {
  return "list the controller plugins found, with their parameters";
}

int cmd_controllers(CommandContext& ctx) {
  if (ctx.args.wants_help()) {
    ctx.out << "usage: wheg controllers [--format text|json]\n"
               "Loads every *.so in the build's plugin folder and in the folders of\n"
               "WHEG_PLUGIN_PATH (colon-separated), checks it, and lists the controllers with\n"
               "their parameters (name, unit, default, range). Refused files are listed with\n"
               "the reason.\n";
    return kExitOk;
  }
  const std::string format = ctx.args.text_or("format", "text");
  if (auto s = ctx.args.finish(); !s) return report_bad_input(ctx, "controllers", s.error());
  if (format != "text" && format != "json") {
    return report_bad_input(ctx, "controllers", Error{"must be text or json", "--format"});
  }
  const auto registry = controllers::Registry::scan(ctx.paths.plugin_dirs);
  if (format == "json") {
    ctx.out << to_json(ctx.paths.plugin_dirs, registry).dump(2) << "\n";
  } else {
    print_text(ctx.out, ctx.paths.plugin_dirs, registry);
  }
  return kExitOk;
}

}  // namespace wheg::app
