// Issue 16's measurements against the real `wheg serve` (simulated robot, real time) as a
// child process, so that its memory is the server's alone and the tick timing is the real
// loop's (`get status`: tick_period_error_* over the last 60 s, tick_timing.hpp):
//   BM_HolderWith60WatchersFlooding  the control holder's reply latency (get scene, its own
//                                    slow lane; drive, the fast path) alone, then while 60
//                                    watchers flood `get scene`
//   BM_256TricklingSockets           the server's RSS and tick jitter, quiet and while 256
//                                    sockets trickle request heads (reopened when cut), and
//                                    what the operator sees meanwhile
// Figures, not a pass/fail test. WHEG_BENCH_N: holder requests per phase (default 500);
// WHEG_BENCH_SECONDS: each trickle phase (default 20).

#include <arpa/inet.h>
#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "bench_figures.hpp"
#include "child_process.hpp"
#include "ws_client.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using wheg::app::testing::ChildProcess;
using wheg::net::testing::ConnectOptions;
using wheg::net::testing::Json;
using wheg::net::testing::WsClient;

using wheg::bench::percentile;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// `wheg serve` with the token it made; port 0 when it did not come up.
struct Server {
  std::unique_ptr<ChildProcess> process;
  std::uint16_t port = 0;
  std::string token;

  ConnectOptions with_token() const {
    ConnectOptions options;
    options.target = "/ws?token=" + token;
    return options;
  }
};

Server start_server(const std::filesystem::path& data) {
  Server server;
  server.process = std::make_unique<ChildProcess>(
      WHEG_BINARY, std::vector<std::string>{"serve", "--port", "0", "--data", data});
  const std::string prefix = "wheg serve: http://127.0.0.1:";
  const auto url = server.process->wait_for_line(
      [&](const std::string& l) { return l.rfind(prefix, 0) == 0; }, 30s);
  if (!url) return server;
  server.port = static_cast<std::uint16_t>(std::stoi(url->substr(prefix.size())));
  const auto at = url->find("?token=");
  if (at != std::string::npos) {
    server.token = url->substr(at + 7, url->find(' ', at) - at - 7);
  }
  return server;
}

// VmRSS or VmHWM (the peak) of `pid`, in KiB.
double proc_kb(pid_t pid, const std::string& field) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::atof(line.c_str() + field.size() + 1);
  }
  return NAN;
}

struct Latencies {
  std::vector<double> slow_ms, drive_ms;
  int failed = 0;
};

// n rounds of the holder's `get scene` then `drive`, each waited for.
Latencies holder_round_trips(WsClient& holder, int n) {
  Latencies out;
  for (int i = 0; i < n; ++i) {
    auto start = Clock::now();
    Json reply = holder.request({{"op", "get"}, {"what", "scene"}}, 10s);
    if (reply.value("ok", false))
      out.slow_ms.push_back(ms_since(start));
    else
      ++out.failed;
    start = Clock::now();
    reply = holder.request({{"op", "drive"}, {"v", 0.0}, {"w", 0.0}}, 10s);
    if (reply.value("ok", false))
      out.drive_ms.push_back(ms_since(start));
    else
      ++out.failed;
  }
  return out;
}

void report(benchmark::State& state, const std::string& phase, const Latencies& l) {
  state.counters[phase + "_scene_p50_ms"] = percentile(l.slow_ms, 0.50);
  state.counters[phase + "_scene_p99_ms"] = percentile(l.slow_ms, 0.99);
  state.counters[phase + "_scene_max_ms"] = percentile(l.slow_ms, 1.0);
  state.counters[phase + "_drive_p50_ms"] = percentile(l.drive_ms, 0.50);
  state.counters[phase + "_drive_p99_ms"] = percentile(l.drive_ms, 0.99);
  state.counters[phase + "_drive_max_ms"] = percentile(l.drive_ms, 1.0);
  state.counters[phase + "_failed"] = l.failed;
}

struct TickTiming {
  double periods = NAN, p99_ms = NAN, max_ms = NAN, real_time_factor = NAN;
};

TickTiming tick_timing(WsClient& client) {
  const Json reply = client.request({{"op", "get"}, {"what", "status"}});
  if (!reply.value("ok", false)) return {};
  const Json& r = reply["result"];
  return {r.value("tick_periods", NAN), 1e3 * r.value("tick_period_error_p99_s", NAN),
          1e3 * r.value("tick_period_error_max_s", NAN), r.value("rtf", NAN)};
}

void report(benchmark::State& state, const std::string& phase, const TickTiming& t) {
  state.counters[phase + "_tick_periods"] = t.periods;
  state.counters[phase + "_tick_err_p99_ms"] = t.p99_ms;
  state.counters[phase + "_tick_err_max_ms"] = t.max_ms;
  state.counters[phase + "_rtf"] = t.real_time_factor;
}

// A watcher keeping its 16 slow requests (its cap) waiting: 15 sent blind, the 16th
// waited for, its inbox emptied; counts the replies and the busy refusals.
void flood(WsClient& watcher, const std::atomic<bool>& stop, std::atomic<std::uint64_t>& replies,
           std::atomic<std::uint64_t>& busy) {
  while (!stop) {
    for (int i = 0; i < 15; ++i) watcher.send_json({{"op", "get"}, {"what", "scene"}});
    watcher.request({{"op", "get"}, {"what", "scene"}}, 10s);
    for (const auto& r : watcher.take_all()) {
      if (r.message.value("op", "") != "reply") continue;
      ++replies;
      if (!r.message.value("ok", true)) ++busy;
    }
  }
}

void BM_HolderWith60WatchersFlooding(benchmark::State& state) {
  const int n = static_cast<int>(wheg::bench::number_from_env("WHEG_BENCH_N", 500));
  const auto data = std::filesystem::temp_directory_path() / "wheg-hostile-bench";
  for (auto _ : state) {
    Server server = start_server(data);
    if (server.port == 0) {
      state.SkipWithError(("wheg serve did not start: " + server.process->output()).c_str());
      return;
    }
    auto holder = WsClient::connect(server.port, server.with_token());
    if (!holder || !holder->request({{"op", "hello"}, {"control", true}}).value("ok", false)) {
      state.SkipWithError("the holder could not take control");
      return;
    }
    report(state, "alone", holder_round_trips(*holder, n));

    std::vector<std::unique_ptr<WsClient>> watchers;
    for (int i = 0; i < 60; ++i) {
      watchers.push_back(WsClient::connect(server.port, server.with_token()));
      if (!watchers.back()) {
        state.SkipWithError("a watcher could not connect");
        return;
      }
    }
    std::atomic<bool> stop{false};
    std::atomic<std::uint64_t> replies{0}, busy{0};
    std::vector<std::thread> threads;
    for (auto& w : watchers)
      threads.emplace_back([&, c = w.get()] { flood(*c, stop, replies, busy); });
    std::this_thread::sleep_for(1s);  // let the watchers' lane fill
    const auto t0 = Clock::now();
    report(state, "flooded", holder_round_trips(*holder, n));
    const double flood_s = ms_since(t0) / 1000.0;
    stop = true;
    for (auto& t : threads) t.join();
    state.counters["watcher_replies_per_s"] = static_cast<double>(replies.load()) / flood_s;
    state.counters["watcher_busy"] = static_cast<double>(busy.load());
    report(state, "flooded", tick_timing(*holder));  // the last 60 s: mostly the flood
    state.counters["server_rss_kb"] = proc_kb(server.process->pid(), "VmRSS");
  }
  std::filesystem::remove_all(data);
}
BENCHMARK(BM_HolderWith60WatchersFlooding)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

// A socket sending a request head one byte at a time; reopened when the server cuts it.
class Trickler {
 public:
  explicit Trickler(std::uint16_t port) : port_(port) { open(); }
  ~Trickler() { ::close(fd_); }
  Trickler(const Trickler&) = delete;
  Trickler& operator=(const Trickler&) = delete;

  // One more byte; true when the connection had to be reopened.
  bool step() {
    constexpr std::string_view kHead = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ";
    const char byte = sent_ < kHead.size() ? kHead[sent_] : 'a';
    if (::send(fd_, &byte, 1, MSG_NOSIGNAL | MSG_DONTWAIT) == 1 && !cut()) {
      ++sent_;
      return false;
    }
    ::close(fd_);
    open();
    return true;
  }

 private:
  void open() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port_);
    ::inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
    ::connect(fd_, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    sent_ = 0;
  }
  // The server closed it (a read sees the end, or an error).
  bool cut() const {
    char chunk[256];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, MSG_DONTWAIT);
    return n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
  }

  std::uint16_t port_;
  int fd_ = -1;
  std::size_t sent_ = 0;
};

// What the operator sees during a phase: its (connected) drive round trips, and new
// connections (the page's reload or reconnect) tried every 250 ms.
struct Operator {
  std::vector<double> drive_ms;
  int connects = 0, connect_failures = 0;
};

Operator operate(const Server& server, WsClient& holder, Clock::time_point end) {
  Operator out;
  while (Clock::now() < end) {
    auto start = Clock::now();
    if (holder.request({{"op", "drive"}, {"v", 0.0}, {"w", 0.0}}, 5s).value("ok", false)) {
      out.drive_ms.push_back(ms_since(start));
    }
    ++out.connects;
    if (!WsClient::connect(server.port, server.with_token())) ++out.connect_failures;
    std::this_thread::sleep_until(start + 250ms);
  }
  return out;
}

// One fresh server: `trickling` sockets for `seconds` while the operator works, then its
// RSS (now and peak) and tick timing. The holder connects first, as the operator would.
void trickle_phase(benchmark::State& state, const std::string& phase, int trickling,
                   double seconds) {
  const auto data = std::filesystem::temp_directory_path() / "wheg-hostile-bench";
  Server server = start_server(data);
  if (server.port == 0) {
    state.SkipWithError(("wheg serve did not start: " + server.process->output()).c_str());
    return;
  }
  auto holder = WsClient::connect(server.port, server.with_token());
  if (!holder || !holder->request({{"op", "hello"}, {"control", true}}).value("ok", false)) {
    state.SkipWithError("the holder could not take control");
    return;
  }
  const double rss_before = proc_kb(server.process->pid(), "VmRSS");
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> reopened{0};
  std::thread attacker([&] {
    std::vector<std::unique_ptr<Trickler>> sockets;
    for (int i = 0; i < trickling; ++i) sockets.push_back(std::make_unique<Trickler>(server.port));
    while (!stop) {
      for (auto& s : sockets) reopened += s->step() ? 1 : 0;
      std::this_thread::sleep_for(200ms);  // each socket: 5 bytes a second
    }
  });
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(seconds));
  const Operator op = operate(server, *holder, end);
  stop = true;
  attacker.join();
  report(state, phase, tick_timing(*holder));
  state.counters[phase + "_rss_before_kb"] = rss_before;
  state.counters[phase + "_rss_kb"] = proc_kb(server.process->pid(), "VmRSS");
  state.counters[phase + "_rss_peak_kb"] = proc_kb(server.process->pid(), "VmHWM");
  state.counters[phase + "_reopened"] = static_cast<double>(reopened.load());
  state.counters[phase + "_drive_p50_ms"] = percentile(op.drive_ms, 0.50);
  state.counters[phase + "_drive_p99_ms"] = percentile(op.drive_ms, 0.99);
  state.counters[phase + "_drive_max_ms"] = percentile(op.drive_ms, 1.0);
  state.counters[phase + "_connects"] = op.connects;
  state.counters[phase + "_connect_failures"] = op.connect_failures;
  std::filesystem::remove_all(data);
}

void BM_256TricklingSockets(benchmark::State& state) {
  const double seconds = wheg::bench::number_from_env("WHEG_BENCH_SECONDS", 20);
  for (auto _ : state) {
    trickle_phase(state, "quiet", 0, seconds);
    trickle_phase(state, "trickle", 256, seconds);
  }
}
BENCHMARK(BM_256TricklingSockets)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
