// Drive command to session latency under load: 20 watchers subscribed to every stream at
// 30 Hz while an operator drives at 50 Hz (the paper's command rate). Target: p99 of
// client send -> Session::drive() under 20 ms, one 50 Hz control tick.
// WHEG_BENCH_SECONDS sets the driving time (default 10).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <wheg/net/server.hpp>

#include "bench_figures.hpp"
#include "fake_session.hpp"
#include "ws_client.hpp"

namespace {

using namespace wheg;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using net::testing::Json;
using net::testing::WsClient;

using wheg::bench::percentile;

void BM_DriveLatencyWith20Watchers(benchmark::State& state) {
  const double run_s = wheg::bench::number_from_env("WHEG_BENCH_SECONDS", 10.0);
  std::vector<double> to_session_ms, reply_ms, applied_ms;
  std::uint64_t dropped = 0;
  double tick_rate = 0.0;
  for (auto _ : state) {
    net::testing::FakeSession session;
    net::ServerConfig config;
    config.port = 0;
    net::Server server(session, config);
    const auto port = server.start();
    if (!port) {
      state.SkipWithError(port.error().describe().c_str());
      return;
    }
    std::vector<std::unique_ptr<WsClient>> watchers;
    for (int i = 0; i < 20; ++i) {
      watchers.push_back(WsClient::connect(*port));
      watchers.back()->request({{"op", "subscribe"},
                                {"streams", {"state", "controller", "contacts", "events"}},
                                {"rate_hz", 30}});
    }
    auto driver = WsClient::connect(*port);
    driver->request({{"op", "hello"}, {"control", true}});
    driver->request({{"op", "subscribe"}, {"streams", {"state"}}, {"rate_hz", 50}});

    const int commands = static_cast<int>(run_s * 50.0);
    std::mutex mutex;
    std::map<long, Clock::time_point> arrived;
    session.set_drive_hook([&](const DriveRequest& request) {
      const auto now = Clock::now();
      const std::lock_guard lock(mutex);
      arrived.emplace(std::lround(request.command.v_m_s * 1e4), now);
    });
    std::vector<Clock::time_point> sent(static_cast<std::size_t>(commands) + 1);
    const auto ticks0 = session.ticks();
    const auto t0 = Clock::now();
    auto next = t0;
    for (int k = 1; k <= commands; ++k) {
      sent[static_cast<std::size_t>(k)] = Clock::now();
      driver->send_json({{"op", "drive"}, {"id", k}, {"v", k * 1e-4}, {"w", 0.0}});
      if (k % 25 == 0) {
        for (auto& w : watchers) w->take_all();  // keep the watchers' inboxes small
      }
      next += 20ms;
      std::this_thread::sleep_until(next);
    }
    std::this_thread::sleep_for(200ms);
    tick_rate = static_cast<double>(session.ticks() - ticks0) /
                std::chrono::duration<double>(Clock::now() - t0).count();
    session.set_drive_hook({});

    std::map<long, Clock::time_point> first_seen;
    for (const auto& r : driver->take_all()) {
      const Json& m = r.message;
      if (m.value("op", "") == "reply" && m.contains("id") && m["id"].is_number_integer()) {
        const long k = m["id"].get<long>();
        if (k >= 1 && k <= commands) {
          reply_ms.push_back(
              std::chrono::duration<double, std::milli>(r.at - sent[static_cast<std::size_t>(k)])
                  .count());
        }
      } else if (m.value("op", "") == "state") {
        const long k = std::lround(m["command"]["v"].get<double>() * 1e4);
        first_seen.emplace(k, r.at);
      }
    }
    {
      const std::lock_guard lock(mutex);
      for (const auto& [k, at] : arrived) {
        if (k < 1 || k > commands) continue;
        to_session_ms.push_back(
            std::chrono::duration<double, std::milli>(at - sent[static_cast<std::size_t>(k)])
                .count());
      }
    }
    for (const auto& [k, at] : first_seen) {
      if (k < 1 || k > commands) continue;
      applied_ms.push_back(
          std::chrono::duration<double, std::milli>(at - sent[static_cast<std::size_t>(k)])
              .count());
    }
    dropped = server.stats().telemetry_dropped;
    server.stop();
  }
  state.counters["commands"] = static_cast<double>(to_session_ms.size());
  state.counters["session_p50_ms"] = percentile(to_session_ms, 0.50);
  state.counters["session_p99_ms"] = percentile(to_session_ms, 0.99);
  state.counters["session_max_ms"] = percentile(to_session_ms, 1.0);
  state.counters["reply_p99_ms"] = percentile(reply_ms, 0.99);
  // Send -> a state frame back showing the command applied: includes waiting for the next
  // tick (up to 20 ms) and the telemetry path; not the net-only figure.
  state.counters["applied_p50_ms"] = percentile(applied_ms, 0.50);
  state.counters["applied_p99_ms"] = percentile(applied_ms, 0.99);
  state.counters["tick_hz"] = tick_rate;
  state.counters["telemetry_dropped"] = static_cast<double>(dropped);
}
BENCHMARK(BM_DriveLatencyWith20Watchers)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
