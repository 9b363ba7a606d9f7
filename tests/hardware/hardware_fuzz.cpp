// Fuzz target for the two parsers of the hardware path (design habit 7): the SLCAN line
// parser on an arbitrary byte stream, and the CANSimple decoder on every frame it yields,
// in both firmware layouts. Neither may crash, hang or read out of bounds, and whatever
// decodes must encode to a frame that decodes and encodes to the same bytes again.
//
// With clang this is a libFuzzer target; with GCC the main() below mutates random inputs
// for -max_total_time seconds (seeded, so a failure repeats).

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/hardware/cansimple.hpp>
#include <wheg/hardware/slcan.hpp>

namespace {

namespace cs = wheg::hardware::cansimple;
using wheg::hardware::CanFrame;
using wheg::hardware::slcan::Event;

void check_frame(const CanFrame& f) {
  for (cs::Firmware fw : {cs::Firmware::v0_5, cs::Firmware::v0_6}) {
    auto m = cs::decode(f, fw);
    if (!m) continue;
    (void)cs::describe(*m, fw);
    // Compared as frames, bit for bit (a NaN payload is not equal to itself as a float).
    const CanFrame once = cs::encode(*m, fw);
    auto again = cs::decode(once, fw);
    if (!again || !(cs::encode(*again, fw) == once)) {
      std::fprintf(stderr, "round trip broke for %s\n", wheg::hardware::to_string(f).c_str());
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  wheg::hardware::slcan::Parser parser;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  // Two feeds split in the middle: partial lines must carry over.
  const std::size_t half = size / 2;
  for (std::string_view part : {bytes.substr(0, half), bytes.substr(half)}) {
    parser.feed(part, [](const Event& e) {
      if (e.line.size() > wheg::hardware::slcan::kMaxLine) std::abort();
      if (e.kind == Event::Kind::frame) {
        if (!e.frame.valid()) std::abort();
        check_frame(e.frame);
      }
    });
  }
  // The raw bytes as one frame too.
  if (size >= 2) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(data[0] | (data[1] << 8)) & 0x7FF;
    f.dlc = static_cast<std::uint8_t>(std::min<std::size_t>(size - 2, 8));
    std::memcpy(f.data.data(), data + 2, f.dlc);
    check_frame(f);
  }
  return 0;
}

#ifndef WHEG_LIBFUZZER
int main(int argc, char** argv) {
  double seconds = 2.0;
  unsigned long long seed = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "-max_total_time=", 16) == 0) seconds = std::atof(argv[i] + 16);
    if (std::strncmp(argv[i], "-seed=", 6) == 0) seed = std::strtoull(argv[i] + 6, nullptr, 10);
  }
  std::mt19937_64 rng(seed);
  const std::vector<std::string> seeds = {"t14C80000803FD2040CFE\r",
                                          "t1418785634120801008\r",
                                          "r1490\r",
                                          "\r\a",
                                          "T1FFFFFFF0\r",
                                          "z\rV1013\r"};
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::size_t runs = 0;
  while (std::chrono::steady_clock::now() < end) {
    std::string input;
    const int pieces = 1 + static_cast<int>(rng() % 8);
    for (int p = 0; p < pieces; ++p) {
      std::string piece = seeds[rng() % seeds.size()];
      for (int k = static_cast<int>(rng() % 4); k > 0 && !piece.empty(); --k) {
        piece[rng() % piece.size()] = static_cast<char>(rng());
      }
      if (rng() % 8 == 0) piece.assign(rng() % 64, static_cast<char>(rng()));
      input += piece;
    }
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
    ++runs;
  }
  std::printf("hardware_fuzz: %zu inputs in %.1f s, no failure\n", runs, seconds);
  return 0;
}
#endif
