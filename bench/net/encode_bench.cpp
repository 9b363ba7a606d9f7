// The hot paths of the protocol: one state frame per tick per subscriber stream (target:
// under 20 us), and reading the 50 Hz drive commands.

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <wheg/net/protocol.hpp>

namespace {

using namespace wheg;

// A snapshot as the articulated model produces it: 49 parts (chassis, 8 hubs, 20 arcs,
// 20 links), 8 arcs in contact, a 12-value oscillator state, values with all their digits.
Snapshot realistic_snapshot(std::size_t parts) {
  Snapshot s;
  s.seq = 123456;
  s.state.t_s = 2469.12;
  s.state.has_body_pose = true;
  s.state.body_pose.p_world_body_m = {12.3456789012, -3.21098765432, 0.10234567891};
  s.state.body_pose.q_world_body = {0.99875234, 0.00123456, -0.0234567, 0.04321234};
  for (std::size_t i = 0; i < kHubCount; ++i) {
    s.state.hubs[i] = {1234.5678901234 + static_cast<double>(i), 6.2831853 * 0.77};
    s.targets.pos_rad[i] = 1234.6 + 0.1 * static_cast<double>(i);
    s.targets.vel_rad_s[i] = 4.8380526;
  }
  s.command = {0.25, -0.1, 0.1, WheelMode::legged};
  s.controller = "kuramoto";
  std::vector<std::string> names;
  for (int i = 0; i < 12; ++i) names.push_back("phi_" + std::to_string(i));
  s.controller_state_names = std::make_shared<const std::vector<std::string>>(names);
  for (int i = 0; i < 12; ++i) s.controller_state_values.push_back(std::sin(i * 0.7) * 3.1);
  for (std::uint32_t i = 0; i < 8; ++i) {
    s.contacts.push_back(ArcContact{i % 4, i % 5, {0.512, -0.0321, 9.8123}, {12.3, -3.2, 0.0}});
  }
  s.parts.resize(parts);
  for (std::size_t i = 0; i < parts; ++i) {
    const double a = 0.1 * static_cast<double>(i);
    s.parts[i] = PartPose{{12.34 + std::cos(a) * 0.05, -3.21 + std::sin(a) * 0.05, 0.1 + a * 1e-3},
                          {std::cos(a / 2), 0.0, std::sin(a / 2), 0.0}};
  }
  s.real_time_factor = 0.998;
  return s;
}

void BM_EncodeStateFrame(benchmark::State& state) {
  const Snapshot snapshot = realistic_snapshot(static_cast<std::size_t>(state.range(0)));
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::string frame = net::encode_state(snapshot);
    bytes = frame.size();
    benchmark::DoNotOptimize(frame.data());
  }
  state.counters["frame_bytes"] = static_cast<double>(bytes);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_EncodeStateFrame)->Arg(29)->Arg(49)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_EncodeStateFrameReusingBuffer(benchmark::State& state) {
  const Snapshot snapshot = realistic_snapshot(49);
  std::string frame;
  for (auto _ : state) {
    frame.clear();
    net::encode_state_into(snapshot, frame);
    benchmark::DoNotOptimize(frame.data());
  }
}
BENCHMARK(BM_EncodeStateFrameReusingBuffer)->Unit(benchmark::kMicrosecond);

void BM_EncodeControllerAndContacts(benchmark::State& state) {
  const Snapshot snapshot = realistic_snapshot(49);
  for (auto _ : state) {
    benchmark::DoNotOptimize(net::encode_controller_frame(snapshot));
    benchmark::DoNotOptimize(net::encode_contacts_frame(snapshot));
  }
}
BENCHMARK(BM_EncodeControllerAndContacts)->Unit(benchmark::kMicrosecond);

void BM_ParseDrive(benchmark::State& state) {
  const std::string text =
      R"({"op":"drive","id":1234,"v":0.25,"w":-0.1,"h":0.1,"mode":"legged","deadman_s":0.5})";
  for (auto _ : state) {
    auto parsed = net::parse_request(text);
    benchmark::DoNotOptimize(parsed);
  }
}
BENCHMARK(BM_ParseDrive)->Unit(benchmark::kMicrosecond);

void BM_ParseRejectsGarbage(benchmark::State& state) {
  const std::string text = std::string(64 * 1024, '[');
  for (auto _ : state) {
    auto parsed = net::parse_request(text);
    benchmark::DoNotOptimize(parsed);
  }
}
BENCHMARK(BM_ParseRejectsGarbage)->Unit(benchmark::kMicrosecond);

}  // namespace
