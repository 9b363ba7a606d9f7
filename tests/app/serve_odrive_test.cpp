// `wheg serve --backend odrive` against `wheg odrive-emu --sim flat`, both real child
// processes, joined by two pseudo-terminals back to back (pty_relay.hpp): the websocket
// client drives, the emulator's physics world must move the robot forward; killing the
// emulator must fault the server (heartbeat lost, every axis IDLE) without stopping it;
// `sim reset` with fresh boards re-activates; SIGTERM stops serve with exit code 0 and the
// boards see every axis go IDLE. Also measures the 50 Hz command stream's period jitter as
// it leaves serve (recorded as test properties, printed).

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>
#include <variant>

#include "child_process.hpp"
#include "pty_relay.hpp"
#include "ws_client.hpp"

namespace wheg::app::testing {
namespace {

using namespace std::chrono_literals;
using net::testing::ConnectOptions;
using net::testing::Json;
using net::testing::WsClient;
namespace cs = hardware::cansimple;

constexpr const char* kWheg = WHEG_BINARY;
constexpr std::uint8_t kFirstNode = 0x0A;
constexpr std::uint8_t kLastNode = 0x11;

// The x of the emulator's latest "sim t=... x=..." status line, if any.
std::optional<double> latest_x(const ChildProcess& emu) {
  std::optional<double> x;
  for (const auto& line : emu.lines()) {
    const auto at = line.find(" x=");
    if (line.find("odrive-emu: sim t=") == std::string::npos || at == std::string::npos) continue;
    x = std::strtod(line.c_str() + at + 3, nullptr);
  }
  return x;
}

std::unique_ptr<ChildProcess> start_emulator(const PtyRelay& relay) {
  auto emu = std::make_unique<ChildProcess>(
      kWheg, std::vector<std::string>{"odrive-emu", "--can", "slcan:" + relay.emulator_path(),
                                      "--sim", "flat"});
  const auto banner = emu->wait_for_line(
      [](const std::string& l) { return l.find("odrive-emu: 8 axes") != std::string::npos; }, 20s);
  EXPECT_TRUE(banner) << emu->output();
  return emu;
}

// Nodes whose latest Set_Axis_State from the host, sent at or after `since`, is IDLE.
std::set<std::uint8_t> idled_since(const PtyRelay& relay,
                                   std::chrono::steady_clock::time_point since) {
  std::map<std::uint8_t, std::uint32_t> last;
  for (const auto& f : relay.host_frames()) {
    if (f.at < since) continue;
    if (const auto* s = std::get_if<cs::SetAxisState>(&f.message.body)) {
      last[f.message.node_id] = s->requested_state;
    }
  }
  std::set<std::uint8_t> idle;
  for (const auto& [node, state] : last) {
    if (state == cs::axis_state::idle) idle.insert(node);
  }
  return idle;
}

bool all_nodes(const std::set<std::uint8_t>& nodes) {
  for (unsigned n = kFirstNode; n <= kLastNode; ++n) {
    if (!nodes.contains(static_cast<std::uint8_t>(n))) return false;
  }
  return true;
}

Json get_status(WsClient& c) {
  return c.request({{"op", "get"}, {"what", "status"}});
}

// Period statistics [ms] of the host's Set_Input_Pos to one node between two times.
struct Jitter {
  std::size_t periods = 0;
  double p50_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;
};
Jitter command_jitter(const PtyRelay& relay, std::chrono::steady_clock::time_point from,
                      std::chrono::steady_clock::time_point to) {
  std::vector<std::chrono::steady_clock::time_point> at;
  for (const auto& f : relay.host_frames()) {
    if (f.at >= from && f.at <= to && f.message.node_id == kFirstNode &&
        std::holds_alternative<cs::SetInputPos>(f.message.body)) {
      at.push_back(f.at);
    }
  }
  std::vector<double> error_ms;
  for (std::size_t i = 1; i < at.size(); ++i) {
    const double period_ms = std::chrono::duration<double, std::milli>(at[i] - at[i - 1]).count();
    error_ms.push_back(std::abs(period_ms - 20.0));
  }
  Jitter j;
  j.periods = error_ms.size();
  if (error_ms.empty()) return j;
  std::sort(error_ms.begin(), error_ms.end());
  auto pct = [&](double p) {
    return error_ms[std::min(error_ms.size() - 1, static_cast<std::size_t>(p * error_ms.size()))];
  };
  j.p50_ms = pct(0.50);
  j.p99_ms = pct(0.99);
  j.max_ms = error_ms.back();
  return j;
}

TEST(ServeOdrive, DrivesTheEmulatedRobotFaultsOnSilenceResetsAndStopsCleanly) {
  PtyRelay relay;
  auto emu = start_emulator(relay);
  ASSERT_TRUE(emu->running()) << emu->output();

  const auto data_dir =
      std::filesystem::temp_directory_path() / ("wheg-serve-odrive-" + std::to_string(::getpid()));
  std::filesystem::remove_all(data_dir);
  ChildProcess serve(kWheg, {"serve", "--backend", "odrive", "--can", "slcan:" + relay.host_path(),
                             "--port", "0", "--data", data_dir.string()});
  const auto url = serve.wait_for_line(
      [](const std::string& l) { return l.find("wheg serve: http://127.0.0.1:") == 0; }, 20s);
  ASSERT_TRUE(url) << serve.output();
  const auto port = static_cast<std::uint16_t>(
      std::stoi(url->substr(std::string("wheg serve: http://127.0.0.1:").size())));

  // The token wheg serve made (on by default, never off with odrive): "/?token=T  (robot".
  const auto token_at = url->find("?token=");
  ASSERT_NE(token_at, std::string::npos) << *url;
  const std::string token = url->substr(token_at + 7, url->find(' ', token_at) - token_at - 7);
  EXPECT_FALSE(WsClient::connect(port)) << "a websocket without the token";
  ConnectOptions with_token;
  with_token.target = "/ws?token=" + token;
  auto client = WsClient::connect(port, with_token);
  ASSERT_TRUE(client);
  const Json hello = client->request({{"op", "hello"}, {"control", true}, {"name", "e2e"}});
  ASSERT_EQ(hello["ok"], true) << hello.dump();
  const Json events = client->request({{"op", "subscribe"}, {"streams", {"events"}}});
  ASSERT_EQ(events["ok"], true) << events.dump();
  Json status = get_status(*client);
  ASSERT_EQ(status["ok"], true) << status.dump();
  ASSERT_EQ(status["result"]["faulted"], false) << status.dump() << "\n" << serve.output();

  // The page's scene: flat ground and the robot's parts (chassis, 2 hubs and 5 arcs a wheel).
  const Json scene = client->request({{"op", "get"}, {"what", "scene"}});
  ASSERT_EQ(scene["ok"], true) << scene.dump();
  EXPECT_EQ(scene["result"]["terrain"]["kind"], "plane");
  EXPECT_EQ(scene["result"]["parts"].size(), 1u + 4u * (2u + 5u));

  // --- drive forward at 0.2 m/s for 4 s: the world's chassis must move forward. -----------
  const auto x0_line = emu->wait_for_line(
      [](const std::string& l) { return l.find("odrive-emu: sim t=") != std::string::npos; }, 5s);
  ASSERT_TRUE(x0_line) << emu->output();
  const double x0 = *latest_x(*emu);
  // Record the drive: the same CSV as in the simulation, one row a tick.
  const Json rec = client->request({{"op", "record"}, {"action", "start"}, {"file", "hw.csv"}});
  ASSERT_EQ(rec["ok"], true) << rec.dump();
  const auto drive_from = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - drive_from < 4s) {
    const Json r = client->request({{"op", "drive"}, {"v", 0.2}, {"w", 0.0}, {"h", 0.10}});
    ASSERT_EQ(r["ok"], true) << r.dump();
    std::this_thread::sleep_for(100ms);
  }
  const auto drive_to = std::chrono::steady_clock::now();
  const Json recorded = client->request({{"op", "record"}, {"action", "stop"}});
  ASSERT_EQ(recorded["ok"], true) << recorded.dump();
  EXPECT_GT(recorded["result"]["rows"].get<int>(), 150) << recorded.dump();  // ~4 s at 50 Hz
  {
    std::ifstream csv(data_dir / "hw.csv");
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(header.rfind("t_s,x_m,", 0), 0U) << header;
    EXPECT_NE(header.find("hub7_pos_rad"), std::string::npos) << header;
    std::size_t rows = 0;
    for (std::string line; std::getline(csv, line);) ++rows;
    EXPECT_EQ(rows, recorded["result"]["rows"].get<std::size_t>());
  }
  // Stand still: a moving command left to go stale would trip the deadman (tested below).
  ASSERT_EQ(client->request({{"op", "drive"}, {"v", 0.0}, {"w", 0.0}, {"h", 0.10}})["ok"], true);
  // The status line comes once a second: wait for one written after the drive.
  const std::size_t lines_then = emu->lines().size();
  ASSERT_TRUE(emu->wait_for_line(
      [&, n = std::size_t{0}](const std::string& l) mutable {
        return ++n > lines_then && l.find("odrive-emu: sim t=") != std::string::npos;
      },
      3s))
      << emu->output();
  const double x1 = *latest_x(*emu);
  std::printf("chassis x from %.4f m to %.4f m while driving\n", x0, x1);
  EXPECT_GT(x1 - x0, 0.2) << "x from " << x0 << " to " << x1 << " m\n" << emu->output();
  status = get_status(*client);
  EXPECT_EQ(status["result"]["faulted"], false) << status.dump();

  const Jitter j = command_jitter(relay, drive_from + 500ms, drive_to);
  std::printf("serve -> pty: %zu periods, |period - 20 ms| p50 %.3f ms, p99 %.3f ms, max %.3f ms\n",
              j.periods, j.p50_ms, j.p99_ms, j.max_ms);
  ::testing::Test::RecordProperty("period_error_p99_ms", std::to_string(j.p99_ms));
  ::testing::Test::RecordProperty("period_error_max_ms", std::to_string(j.max_ms));
  EXPECT_GT(j.periods, 150u);  // ~3.5 s at 50 Hz

  // --- the boards fall silent: heartbeat lost, every axis IDLE, serve keeps running. -----
  relay.forward_to_emulator(false);
  const auto killed_at = std::chrono::steady_clock::now();
  emu->signal(SIGKILL);
  ASSERT_TRUE(emu->wait_exit(5s));
  Json faulted;
  for (auto end = std::chrono::steady_clock::now() + 5s; std::chrono::steady_clock::now() < end;) {
    faulted = get_status(*client);
    if (faulted["result"]["faulted"] == true) break;
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(faulted["result"]["faulted"], true) << faulted.dump();
  const std::string fault = faulted["result"]["fault"];
  EXPECT_NE(fault.find("heartbeat_lost"), std::string::npos) << fault;
  EXPECT_NE(fault.find("all axes commanded IDLE"), std::string::npos) << fault;
  for (auto end = std::chrono::steady_clock::now() + 2s;
       !all_nodes(idled_since(relay, killed_at)) && std::chrono::steady_clock::now() < end;) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(all_nodes(idled_since(relay, killed_at))) << "IDLE not sent to all eight axes";
  EXPECT_TRUE(serve.running()) << serve.output();
  // One fault event names the cause.
  const auto event = client->wait_for(
      [](const Json& m) { return m.value("op", "") == "event" && m.value("kind", "") == "fault"; },
      2s);
  ASSERT_TRUE(event);
  EXPECT_NE(event->message.value("message", "").find("heartbeat_lost"), std::string::npos)
      << event->message.dump();
  // Resuming is refused while faulted.
  const Json resume = client->request({{"op", "sim"}, {"action", "resume"}});
  EXPECT_EQ(resume["ok"], false) << resume.dump();
  // Scene ops are refused, naming the op.
  const Json spawn = client->request(
      {{"op", "spawn"}, {"kind", "box"}, {"p", {1.0, 0.0, 0.0}}, {"size", {0.1, 0.1, 0.1}}});
  EXPECT_EQ(spawn["ok"], false) << spawn.dump();
  EXPECT_EQ(spawn.value("error", Json::object()).value("field", ""), "op") << spawn.dump();

  // --- fresh boards behind the same adapter; sim reset re-activates. ---------------------
  auto emu2 = start_emulator(relay);
  relay.open_emulator_channel();
  relay.forward_to_emulator(true);
  const Json reset = client->request({{"op", "sim"}, {"action", "reset"}}, 10s);
  ASSERT_EQ(reset["ok"], true) << reset.dump() << "\n" << serve.output();
  EXPECT_EQ(reset["result"]["faulted"], false) << reset.dump();
  ASSERT_TRUE(emu2->wait_for_line(
      [](const std::string& l) {
        return l.find("axis 0x11 CLOSED_LOOP_CONTROL") != std::string::npos;
      },
      5s))
      << emu2->output();

  // --- the operator falls silent while driving: the deadman idles every axis. ----------
  // Then the page's emergency stop (a zero drive and sim pause) does the same; each
  // latches a fault that names the cause until a sim reset.
  auto wait_fault = [&](const std::string& cause) {
    Json st;
    for (auto end = std::chrono::steady_clock::now() + 3s;
         std::chrono::steady_clock::now() < end;) {
      st = get_status(*client);
      if (st["result"]["faulted"] == true) break;
      std::this_thread::sleep_for(10ms);
    }
    EXPECT_EQ(st["result"]["faulted"], true) << st.dump();
    EXPECT_NE(st["result"].value("fault", "").find(cause), std::string::npos) << st.dump();
  };
  // Waits for IDLE on all eight axes after `since` and prints how long the last one took
  // (the 100 ms budget is a figure to read, not a pass/fail timing on a shared machine).
  auto expect_idle = [&](const char* what, std::chrono::steady_clock::time_point since) {
    for (auto end = std::chrono::steady_clock::now() + 2s;
         !all_nodes(idled_since(relay, since)) && std::chrono::steady_clock::now() < end;) {
      std::this_thread::sleep_for(5ms);
    }
    EXPECT_TRUE(all_nodes(idled_since(relay, since))) << what << ": IDLE not sent to all axes";
    auto last_idle = since;
    for (const auto& f : relay.host_frames()) {
      const auto* st = std::get_if<cs::SetAxisState>(&f.message.body);
      if (f.at >= since && st != nullptr && st->requested_state == cs::axis_state::idle) {
        last_idle = std::max(last_idle, f.at);
      }
    }
    std::printf("%s: all axes IDLE %.1f ms after the event\n", what,
                std::chrono::duration<double, std::milli>(last_idle - since).count());
  };
  auto reset_and_wait_closed_loop = [&] {
    const Json r = client->request({{"op", "sim"}, {"action", "reset"}}, 10s);
    ASSERT_EQ(r["ok"], true) << r.dump() << "\n" << serve.output();
    EXPECT_EQ(r["result"]["faulted"], false) << r.dump();
  };
  {
    const Json d =
        client->request({{"op", "drive"}, {"v", 0.2}, {"w", 0.0}, {"h", 0.10}, {"deadman_s", 0.2}});
    ASSERT_EQ(d["ok"], true) << d.dump();
    const auto sent = std::chrono::steady_clock::now();
    expect_idle("deadman (from its expiry, 0.2 s after the drive)", sent + 200ms);
    wait_fault("deadman");
    reset_and_wait_closed_loop();
  }
  {
    ASSERT_EQ(client->request({{"op", "drive"}, {"v", 0.0}, {"w", 0.0}, {"h", 0.10}})["ok"], true);
    const auto pressed = std::chrono::steady_clock::now();
    const Json p = client->request({{"op", "sim"}, {"action", "pause"}});
    ASSERT_EQ(p["ok"], true) << p.dump();
    expect_idle("e-stop", pressed);
    wait_fault("e-stop");
    // While faulted the telemetry goes on: time runs, the hubs are what the boards report.
    const double t0_s = get_status(*client)["result"]["t"];
    std::this_thread::sleep_for(300ms);
    const double t1_s = get_status(*client)["result"]["t"];
    EXPECT_GT(t1_s - t0_s, 0.2) << "the state froze at the fault";
    reset_and_wait_closed_loop();
  }

  // --- SIGTERM: exit 0, and the boards see every axis go IDLE. -------------------------
  client->close();
  serve.signal(SIGTERM);
  const auto code = serve.wait_exit(10s);
  ASSERT_TRUE(code) << serve.output();
  EXPECT_EQ(*code, 0) << serve.output();
  for (unsigned n = kFirstNode; n <= kLastNode; ++n) {
    char want[64];
    std::snprintf(want, sizeof want, "axis 0x%02X IDLE", n);
    EXPECT_TRUE(emu2->wait_for_line(
        [&](const std::string& l) { return l.find(want) != std::string::npos; }, 3s))
        << want << "\n"
        << emu2->output();
  }
  emu2->signal(SIGTERM);
  EXPECT_EQ(emu2->wait_exit(5s), std::optional<int>(0)) << emu2->output();
  std::filesystem::remove_all(data_dir);
}

}  // namespace
}  // namespace wheg::app::testing
