// Soak: 50 clients connecting, subscribing and leaving at random (seeded) for WHEG_SOAK_S
// seconds (default 60; the soak is 600). Memory must stay flat and the loop's tick
// rate unchanged. Memory is compared at two quiet points (every client gone), after a
// warm-up and after the soak, so that connections in flight do not count: the heap in use
// (malloc'd and not freed) must not grow; resident memory is reported too.

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <random>
#include <thread>
#include <vector>

#include <wheg/net/server.hpp>

#include "fake_session.hpp"
#include "ws_client.hpp"

namespace {

using namespace wheg;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using net::testing::WsClient;

double resident_kb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0;
  long resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1024.0;
}

// Bytes handed out by malloc and not freed (glibc, all arenas).
double heap_in_use_kb() {
  return static_cast<double>(mallinfo2().uordblks) / 1024.0;
}

struct Churn {
  std::uint64_t sessions = 0;
  std::uint64_t failures = 0;
};

// 50 clients come and go for `duration`; returns once every one of them has left.
Churn churn(std::uint16_t port, std::chrono::duration<double> duration, std::uint64_t seed,
            const net::Server& server) {
  std::atomic<std::uint64_t> count{0}, failures{0};
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(duration);
  std::vector<std::thread> threads;
  for (int worker = 0; worker < 50; ++worker) {
    threads.emplace_back([&, worker] {
      std::mt19937_64 rng(seed + static_cast<std::uint64_t>(worker));
      std::uniform_int_distribution<int> pick(0, 9);
      while (Clock::now() < end) {
        auto c = WsClient::connect(port);
        if (!c) {
          ++failures;
          std::this_thread::sleep_for(50ms);
          continue;
        }
        ++count;
        if (c->request({{"op", "subscribe"},
                        {"streams", {"state", "controller", "contacts", "events"}},
                        {"rate_hz", 5 + 5 * pick(rng)}})["ok"] != true) {
          ++failures;
        }
        const auto until = Clock::now() + std::chrono::milliseconds(100 + 100 * pick(rng));
        while (Clock::now() < until) {
          std::this_thread::sleep_for(50ms);
          c->take_all();
        }
        if (pick(rng) < 3) {
          c->abort();
        } else {
          c->close(1s);
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  const auto deadline = Clock::now() + 5s;
  while (server.stats().clients > 0 && Clock::now() < deadline) std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(200ms);
  return Churn{count, failures};
}

void BM_Soak50Clients(benchmark::State& state) {
  const char* env = std::getenv("WHEG_SOAK_S");
  const double soak_s = env ? std::atof(env) : 60.0;
  const double warmup_s = std::min(10.0, soak_s / 4);
  double rss_start = 0, rss_end = 0, heap_start = 0, heap_end = 0, tick_rate = 0;
  Churn main_phase;
  std::uint64_t clients_left = 0;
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
    churn(*port, std::chrono::duration<double>(warmup_s), 77, server);
    rss_start = resident_kb();
    heap_start = heap_in_use_kb();
    const auto ticks0 = session.ticks();
    const auto t0 = Clock::now();
    main_phase = churn(*port, std::chrono::duration<double>(soak_s - warmup_s), 1077, server);
    tick_rate = static_cast<double>(session.ticks() - ticks0) /
                std::chrono::duration<double>(Clock::now() - t0).count();
    clients_left = server.stats().clients;
    rss_end = resident_kb();
    heap_end = heap_in_use_kb();
    server.stop();
  }
  state.counters["client_sessions"] = static_cast<double>(main_phase.sessions);
  state.counters["failures"] = static_cast<double>(main_phase.failures);
  state.counters["clients_left"] = static_cast<double>(clients_left);
  state.counters["heap_start_kb"] = heap_start;
  state.counters["heap_growth_kb"] = heap_end - heap_start;
  state.counters["rss_start_kb"] = rss_start;
  state.counters["rss_growth_kb"] = rss_end - rss_start;
  state.counters["tick_hz"] = tick_rate;
}
BENCHMARK(BM_Soak50Clients)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
