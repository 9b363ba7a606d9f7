// Fuzz target for the wheg.v1 protocol reader: any bytes in, a typed request or an error out,
// and whatever the server would send back must be valid JSON. Built for libFuzzer with clang
// and with standalone_driver.cpp otherwise (see CMakeLists.txt).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>

#include <wheg/net/protocol.hpp>

namespace {

[[noreturn]] void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "invariant broken: %s: %s\n", what, detail.c_str());
  std::abort();
}

void check_json(const char* what, const std::string& text) {
  if (!nlohmann::json::accept(text)) fail(what, text.substr(0, 200));
}

void check_request(const wheg::net::Parsed& parsed) {
  using namespace wheg;
  using namespace wheg::net;
  const Request& request = *parsed.request;
  if (const auto* drive = std::get_if<DriveOp>(&request)) {
    if (!std::isfinite(drive->v_m_s) || !std::isfinite(drive->w_rad_s)) fail("drive", "non-finite");
    if (drive->deadman_s < kDeadmanMinS || drive->deadman_s > kDeadmanMaxS) fail("deadman", "");
    const DriveCommand command = resolve_drive(*drive, DriveCommand{});
    (void)check_drive(command, DriveLimits{});
    check_json("drive result", encode_drive_result(command, drive->deadman_s));
  } else if (const auto* sub = std::get_if<SubscribeOp>(&request)) {
    if (sub->streams.empty() || sub->streams.size() > kStreamCount) fail("streams", "count");
  } else if (const auto* scene = std::get_if<SceneOp>(&request)) {
    if (scene->source.name.empty() == scene->source.inline_json.empty()) fail("scene", "one of");
    if (!scene->source.inline_json.empty()) check_json("inline scene", scene->source.inline_json);
  } else if (const auto* sim = std::get_if<SimOp>(&request)) {
    if (sim->action.steps < 1 || sim->action.steps > kMaxSimSteps) fail("steps", "");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace wheg::net;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const Parsed parsed = parse_request(text);
  if (!parsed.id.empty()) check_json("id", parsed.id);
  if (parsed.ok()) {
    check_request(parsed);
    check_json("ok reply", encode_ok(parsed.id, parsed.op, "{}"));
  } else {
    if (parsed.error.message.empty()) fail("error", "empty message");
    check_json("error reply", encode_error(parsed.id, parsed.op, parsed.error));
  }
  return 0;
}
