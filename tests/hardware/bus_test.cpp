// CanFrame, bus specs, the in-memory bus and SocketCAN's refusal on a kernel without CAN.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <wheg/hardware/can_bus.hpp>
#include <wheg/hardware/memory_bus.hpp>
#include <wheg/hardware/socketcan_bus.hpp>

namespace wheg::hardware {
namespace {

using namespace std::chrono_literals;

TEST(CanFrame, PrintsLikeCandump) {
  EXPECT_EQ(to_string(CanFrame::make(0x14C, 3, {0x01, 0xAB, 0xFF})), "14C#01ABFF");
  EXPECT_EQ(to_string(CanFrame::make(0x142, 0)), "142#");
  EXPECT_EQ(to_string(CanFrame::remote(0x149)), "149#R0");
  EXPECT_EQ(to_string(CanFrame::make(0x12345, 1, {0x42})), "00012345#42");
}

TEST(CanFrame, MakeZeroesBytesPastTheLength) {
  const CanFrame f = CanFrame::make(0x100, 2, {1, 2, 3, 4, 5, 6, 7, 8});
  EXPECT_EQ(f.data[1], 2);
  EXPECT_EQ(f.data[2], 0);
  EXPECT_TRUE(f.valid());
  CanFrame bad = f;
  bad.data[5] = 9;
  EXPECT_FALSE(bad.valid());
  CanFrame big = f;
  big.id = 0x800;  // not standard, not marked extended
  EXPECT_FALSE(big.valid());
}

TEST(BusSpec, ParsesTheThreeKindsAndOptions) {
  auto a = parse_bus_spec("slcan:/dev/ttyACM0");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->kind, BusSpec::Kind::slcan);
  EXPECT_EQ(a->target, "/dev/ttyACM0");
  EXPECT_EQ(a->bitrate_bps, 1'000'000u);
  EXPECT_FALSE(a->create_pty);
  auto b = parse_bus_spec("slcan:/dev/ttyUSB1,bitrate=500000,baud=115200");
  ASSERT_TRUE(b.ok()) << b.error().describe();
  EXPECT_EQ(b->bitrate_bps, 500'000u);
  EXPECT_EQ(b->serial_baud, 115'200u);
  EXPECT_TRUE(parse_bus_spec("slcan:pty")->create_pty);
  EXPECT_FALSE(parse_bus_spec("slcan:./pty")->create_pty);
  auto c = parse_bus_spec("socketcan:can0");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->kind, BusSpec::Kind::socketcan);
  EXPECT_EQ(to_string(*c), "socketcan:can0");
  auto d = parse_bus_spec("mem:test");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->kind, BusSpec::Kind::memory);
}

TEST(BusSpec, ErrorsSayWhatIsWrongAndWhatIsAccepted) {
  struct Case {
    const char* text;
    const char* says;
  };
  for (const Case& c :
       {Case{"", "empty bus"}, Case{"/dev/ttyACM0", "no bus kind"},
        Case{"can:can0", "unknown bus kind \"can\""}, Case{"slcan:", "slcan needs a device path"},
        Case{"socketcan:", "interface name"}, Case{"socketcan:averyveryverylongname", "at most 15"},
        Case{"slcan:/dev/x,bitrate=300000", "bitrate must be one of"},
        Case{"slcan:/dev/x,baud=12", "baud must be"},
        Case{"slcan:/dev/x,speed=1", "unknown slcan option"}, Case{"mem:", "mem needs"}}) {
    auto s = parse_bus_spec(c.text);
    ASSERT_FALSE(s.ok()) << c.text;
    EXPECT_NE(s.error().message.find(c.says), std::string::npos)
        << c.text << " -> " << s.error().message;
    EXPECT_NE(s.error().message.find("expected slcan:PATH"), std::string::npos);
  }
}

TEST(OpenBus, MemoryBusesComeFromTheRegistryTheCallerOwns) {
  MemoryBusRegistry registry;
  BusOpenOptions o;
  EXPECT_FALSE(open_bus(*parse_bus_spec("mem:a"), o).ok());  // no registry: refused
  o.memory = &registry;
  auto x = open_bus(*parse_bus_spec("mem:a"), o);
  auto y = open_bus(*parse_bus_spec("mem:a"), o);
  ASSERT_TRUE(x.ok() && y.ok());
  ASSERT_TRUE(x.value()->send(CanFrame::make(0x1, 0)).ok());
  auto r = y.value()->receive(0ns);
  ASSERT_TRUE(r.ok() && r->has_value());
  EXPECT_EQ(y.value()->describe(), "mem:a");
}

TEST(OpenBus, SlcanPtyIsForTheEmulatorSide) {
  auto r = open_bus(*parse_bus_spec("slcan:pty"), BusOpenOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("emulator"), std::string::npos);
}

TEST(SocketCan, OpensOrSaysWhyNot) {
  auto bus = open_socketcan("can0");
  if (bus.ok()) {
    GTEST_SKIP() << "this machine has a can0: nothing to check about the refusal";
  }
  const std::string m = bus.error().message;
  EXPECT_EQ(bus.error().field, "socketcan:can0");
  EXPECT_TRUE(m.find("no CAN support") != std::string::npos ||
              m.find("no such CAN interface") != std::string::npos)
      << m;
  EXPECT_FALSE(open_socketcan("").ok());
  EXPECT_FALSE(open_socketcan("a-name-longer-than-ifnamsiz").ok());
}

TEST(MemoryBus, DeliversToEveryOtherEndpointInOrder) {
  MemoryBus bus("t");
  auto a = bus.connect();
  auto b = bus.connect();
  auto c = bus.connect();
  for (std::uint32_t i = 0; i < 5; ++i) ASSERT_TRUE(a->send(CanFrame::make(i, 0)).ok());
  for (auto* rx : {b.get(), c.get()}) {
    for (std::uint32_t i = 0; i < 5; ++i) {
      auto r = rx->receive(0ns);
      ASSERT_TRUE(r.ok() && r->has_value());
      EXPECT_EQ((*r)->id, i);
    }
    EXPECT_FALSE(rx->receive(0ns)->has_value());
  }
  EXPECT_FALSE(a->receive(0ns)->has_value());  // the sender does not hear itself
  EXPECT_EQ(a->stats().frames_sent, 5u);
}

TEST(MemoryBus, FullQueueDropsAndCountsForThatReceiverOnly) {
  MemoryBus bus("t", 3);
  auto a = bus.connect();
  auto b = bus.connect();
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(a->send(CanFrame::make(0x10, 0)).ok());
  EXPECT_EQ(b->stats().rx_overruns, 2u);
  int n = 0;
  while (b->receive(0ns)->has_value()) ++n;
  EXPECT_EQ(n, 3);
}

TEST(MemoryBus, ReceiveWaitsForAFrameOrTheTimeout) {
  auto [a, b] = MemoryBus::pair();
  const auto t0 = std::chrono::steady_clock::now();
  auto none = b->receive(20ms);
  EXPECT_TRUE(none.ok() && !none->has_value());
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 15ms);
  std::thread sender([&a = a] {
    std::this_thread::sleep_for(5ms);
    (void)a->send(CanFrame::make(0x7, 0));
  });
  auto got = b->receive(2s);
  sender.join();
  ASSERT_TRUE(got.ok() && got->has_value());
  EXPECT_EQ((*got)->id, 7u);
}

TEST(MemoryBus, FailureReachesEveryEndpointAndStays) {
  MemoryBus bus("t");
  auto a = bus.connect();
  auto b = bus.connect();
  bus.fail(Error{"bus-off", "mem:t"});
  EXPECT_FALSE(a->send(CanFrame::make(1, 0)).ok());
  auto r = b->receive(0ns);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "bus-off");
  ASSERT_TRUE(b->error().has_value());
}

TEST(MemoryBus, ClosedEndpointRefusesAndOthersCarryOn) {
  MemoryBus bus("t");
  auto a = bus.connect();
  auto b = bus.connect();
  auto c = bus.connect();
  b->close();
  b->close();
  EXPECT_FALSE(b->send(CanFrame::make(1, 0)).ok());
  EXPECT_FALSE(b->receive(0ns).ok());
  ASSERT_TRUE(a->send(CanFrame::make(2, 0)).ok());
  EXPECT_TRUE(c->receive(0ns)->has_value());
}

TEST(MemoryBus, ConcurrentSendersLoseNothing) {
  MemoryBus bus("t", 100000);
  auto rx = bus.connect();
  std::vector<std::unique_ptr<CanBus>> tx;
  for (int i = 0; i < 4; ++i) tx.push_back(bus.connect());
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] {
      for (int k = 0; k < 1000; ++k)
        (void)tx[static_cast<std::size_t>(i)]->send(
            CanFrame::make(static_cast<std::uint32_t>(i), 0));
    });
  }
  for (auto& t : threads) t.join();
  int n = 0;
  while (rx->receive(0ns)->has_value()) ++n;
  EXPECT_EQ(n, 4000);
}

}  // namespace
}  // namespace wheg::hardware
