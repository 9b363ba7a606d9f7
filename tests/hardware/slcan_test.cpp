// SLCAN text codec and line parser (pure), then SlcanBus over a real pseudo-terminal: the
// handshake, frames both ways, an adapter that refuses, a peer that never answers, a
// garbled stream, and a peer that goes away.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <wheg/hardware/slcan.hpp>

namespace wheg::hardware {
namespace {

using namespace std::chrono_literals;
using slcan::Event;

std::vector<Event> feed_all(slcan::Parser& p, std::string_view bytes,
                            std::vector<std::string>* lines = nullptr) {
  std::vector<Event> events;
  p.feed(bytes, [&](const Event& e) {
    events.push_back(e);
    if (lines != nullptr) lines->emplace_back(e.line);
  });
  return events;
}

TEST(SlcanCodec, EncodesStandardExtendedAndRemoteFrames) {
  EXPECT_EQ(
      slcan::encode(CanFrame::make(0x14C, 8, {0x00, 0x00, 0x80, 0x3F, 0xD2, 0x04, 0x0C, 0xFE})),
      "t14C80000803FD2040CFE\r");
  EXPECT_EQ(slcan::encode(CanFrame::make(0x142, 0)), "t1420\r");
  EXPECT_EQ(slcan::encode(CanFrame::remote(0x149)), "r1490\r");
  CanFrame ext = CanFrame::make(0x1234567, 2, {0xAA, 0xBB});
  EXPECT_TRUE(ext.extended);
  EXPECT_EQ(slcan::encode(ext), "T012345672AABB\r");
  CanFrame ext_rtr = CanFrame::remote(0x1FFFFFFF, 8);
  EXPECT_EQ(slcan::encode(ext_rtr), "R1FFFFFFF8\r");
}

TEST(SlcanCodec, BitrateCodesFollowTheTable) {
  EXPECT_EQ(slcan::bitrate_code(10'000), '0');
  EXPECT_EQ(slcan::bitrate_code(125'000), '4');
  EXPECT_EQ(slcan::bitrate_code(500'000), '6');
  EXPECT_EQ(slcan::bitrate_code(1'000'000), '8');
  EXPECT_FALSE(slcan::bitrate_code(300'000).has_value());
}

TEST(SlcanCodec, ParsesFramesWithLowercaseHexAndTimestamps) {
  auto f = slcan::parse_frame("t14c80000803fd2040cfe");
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(f->id, 0x14Cu);
  EXPECT_EQ(f->dlc, 8);
  EXPECT_EQ(f->data[7], 0xFE);
  auto ts = slcan::parse_frame("t1412ABCD1F2E");  // Z1 timestamp after the data
  ASSERT_TRUE(ts.ok());
  EXPECT_EQ(ts->dlc, 2);
  EXPECT_EQ(ts->data[0], 0xAB);
  auto r = slcan::parse_frame("r1498");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->rtr);
  EXPECT_EQ(r->dlc, 8);
  auto t = slcan::parse_frame("T1FFFFFFF0");
  ASSERT_TRUE(t.ok());
  EXPECT_TRUE(t->extended);
  EXPECT_EQ(t->id, 0x1FFFFFFFu);
}

TEST(SlcanCodec, RefusesBadFrameLines) {
  for (const char* bad : {"t8000",        // standard id above 0x7FF
                          "t1239",        // length 9
                          "t1232001",     // says 2 bytes, has 1.5
                          "t12X0",        // id not hex
                          "t1232001G",    // data not hex
                          "t123100AB",    // 2 stray characters after the data
                          "T2000000000",  // extended id above 29 bits
                          "t12",          // too short
                          "x1230"}) {
    EXPECT_FALSE(slcan::parse_frame(bad).ok()) << bad;
  }
}

TEST(SlcanCodec, RoundTripsEveryLength) {
  std::mt19937_64 rng(7);
  for (std::uint8_t dlc = 0; dlc <= 8; ++dlc) {
    std::array<std::uint8_t, 8> data{};
    for (std::size_t i = 0; i < dlc; ++i) data[i] = static_cast<std::uint8_t>(rng());
    for (std::uint32_t id : {0x000u, 0x141u, 0x7FFu, 0x800u, 0x1FFFFFFFu}) {
      const CanFrame f = CanFrame::make(id, dlc, data);
      std::string text = slcan::encode(f);
      ASSERT_EQ(text.back(), '\r');
      text.pop_back();
      auto back = slcan::parse_frame(text);
      ASSERT_TRUE(back.ok()) << text;
      EXPECT_EQ(*back, f) << text;
    }
  }
}

TEST(SlcanParser, JoinsPartialLinesAcrossFeeds) {
  slcan::Parser p;
  std::vector<Event> events;
  for (char c : std::string("t1412ABCD\rt14")) {
    p.feed(std::string_view(&c, 1), [&](const Event& e) { events.push_back(e); });
  }
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, Event::Kind::frame);
  auto more = feed_all(p, "20\r");
  ASSERT_EQ(more.size(), 1u);
  EXPECT_EQ(more[0].kind, Event::Kind::frame);
  EXPECT_EQ(more[0].frame.id, 0x142u);
}

TEST(SlcanParser, SortsAcksErrorsRepliesAndFrames) {
  slcan::Parser p;
  std::vector<std::string> lines;
  auto ev = feed_all(p, "\r\az\rV1013\rt1420\r\r\nZ\r", &lines);
  ASSERT_EQ(ev.size(), 7u);
  EXPECT_EQ(ev[0].kind, Event::Kind::ok);
  EXPECT_EQ(ev[1].kind, Event::Kind::error);
  EXPECT_EQ(ev[2].kind, Event::Kind::tx_ack);
  EXPECT_EQ(ev[3].kind, Event::Kind::text);
  EXPECT_EQ(lines[3], "V1013");
  EXPECT_EQ(ev[4].kind, Event::Kind::frame);
  EXPECT_EQ(ev[5].kind, Event::Kind::ok);      // the CR of "\r\n"
  EXPECT_EQ(ev[6].kind, Event::Kind::tx_ack);  // the LF was skipped
}

TEST(SlcanParser, GarbageBecomesMalformedLinesAndTheStreamRecovers) {
  slcan::Parser p;
  std::string garbage =
      "t14\x01\xff"
      "2AB\r";                       // control and non-ASCII bytes in a line
  garbage += std::string(200, 'Q');  // an endless line
  garbage += "\r";
  garbage += "#!$\r";       // not a command at all
  garbage += "t1232001\r";  // a broken frame
  garbage += "t1420\r";     // and a good one after all that
  auto ev = feed_all(p, garbage);
  ASSERT_EQ(ev.size(), 5u);
  EXPECT_EQ(ev[0].kind, Event::Kind::malformed);
  EXPECT_EQ(ev[1].kind, Event::Kind::malformed);
  EXPECT_EQ(ev[1].why, "line too long");
  EXPECT_EQ(ev[2].kind, Event::Kind::malformed);
  EXPECT_EQ(ev[3].kind, Event::Kind::malformed);
  EXPECT_EQ(ev[4].kind, Event::Kind::frame);
  EXPECT_EQ(ev[4].frame.id, 0x142u);
}

TEST(SlcanParser, RandomBytesNeverCrashAndNeverOverrunTheLine) {
  std::mt19937_64 rng(42);
  slcan::Parser p;
  std::size_t events = 0;
  for (int round = 0; round < 2000; ++round) {
    std::string chunk(1 + rng() % 64, '\0');
    for (auto& c : chunk) c = static_cast<char>(rng());
    p.feed(chunk, [&](const Event& e) {
      ++events;
      EXPECT_LE(e.line.size(), slcan::kMaxLine);
    });
  }
  EXPECT_GT(events, 0u);
}

// ---- SlcanBus over a pseudo-terminal -------------------------------------------------------

struct Pump {
  // Runs receive() on an adapter-role bus in a thread, so that it answers the host.
  explicit Pump(SlcanBus& bus)
      : thread([&bus, this] {
          while (!stop.load()) {
            auto r = bus.receive(std::chrono::milliseconds(1));
            if (!r) break;
            if (r->has_value()) {
              std::lock_guard lock(mutex);
              got.push_back(**r);
            }
          }
        }) {}
  ~Pump() {
    stop.store(true);
    thread.join();
  }
  std::vector<CanFrame> frames() {
    std::lock_guard lock(mutex);
    return got;
  }
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::vector<CanFrame> got;
  std::thread thread;
};

std::optional<CanFrame> receive_within(CanBus& bus, std::chrono::milliseconds t) {
  auto r = bus.receive(t);
  if (!r) return std::nullopt;
  return *r;
}

TEST(SlcanBus, HostAndAdapterHandshakeAndExchangeFrames) {
  auto pty = open_pty_pair();
  ASSERT_TRUE(pty.ok()) << pty.error().describe();
  SlcanOptions ao;
  ao.role = SlcanRole::adapter;
  auto adapter = SlcanBus::adopt(pty->master_fd, "adapter", ao);
  ASSERT_TRUE(adapter.ok());
  EXPECT_FALSE(adapter.value()->channel_open());
  auto pump = std::make_unique<Pump>(*adapter.value());
  auto host = SlcanBus::adopt(pty->slave_fd, pty->slave_path, SlcanOptions{});
  ASSERT_TRUE(host.ok()) << host.error().describe();
  EXPECT_TRUE(adapter.value()->channel_open());

  // host -> adapter
  const CanFrame cmd = CanFrame::make(0x14C, 8, {1, 2, 3, 4, 5, 6, 7, 8});
  ASSERT_TRUE(host.value()->send(cmd).ok());
  for (int i = 0; i < 200 && pump->frames().empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(pump->frames().size(), 1u);
  EXPECT_EQ(pump->frames()[0], cmd);
  pump.reset();

  // adapter -> host (the host skips the adapter's z acknowledgements)
  const CanFrame hb = CanFrame::make(0x141, 8, {0, 0, 0, 0, 8, 0, 0, 0});
  ASSERT_TRUE(adapter.value()->send(hb).ok());
  auto got = receive_within(*host.value(), std::chrono::milliseconds(500));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, hb);
  EXPECT_FALSE(host.value()->error().has_value());
  EXPECT_EQ(host.value()->stats().frames_received, 1u);
}

TEST(SlcanBus, HandshakeTimesOutWhenNothingAnswers) {
  auto pty = open_pty_pair();
  ASSERT_TRUE(pty.ok());
  SlcanOptions o;
  o.open_timeout = std::chrono::milliseconds(150);
  auto host = SlcanBus::adopt(pty->slave_fd, pty->slave_path, o);
  ASSERT_FALSE(host.ok());
  EXPECT_NE(host.error().message.find("no answer to S8 within 0.15 s"), std::string::npos)
      << host.error().message;
  EXPECT_NE(host.error().field.find(pty->slave_path), std::string::npos);
  ::close(pty->master_fd);
}

TEST(SlcanBus, AdapterThatRefusesTheBitRateIsAnError) {
  auto pty = open_pty_pair();
  ASSERT_TRUE(pty.ok());
  const int master = pty->master_fd;
  ASSERT_EQ(fcntl(master, F_SETFL, O_NONBLOCK), 0);
  std::thread fake([master] {
    // Answers C with CR, everything else with BEL.
    std::string seen;
    char buf[64];
    for (int i = 0; i < 200; ++i) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n > 0) {
        for (ssize_t k = 0; k < n; ++k) {
          if (buf[k] == '\r') {
            const char* answer = seen == "C" ? "\r" : "\a";
            (void)!::write(master, answer, 1);
            if (seen != "C") return;
            seen.clear();
          } else {
            seen.push_back(buf[k]);
          }
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  SlcanOptions o;
  o.bitrate_bps = 500'000;
  auto host = SlcanBus::adopt(pty->slave_fd, pty->slave_path, o);
  fake.join();
  ASSERT_FALSE(host.ok());
  EXPECT_NE(host.error().message.find("refused the bit rate (S6)"), std::string::npos)
      << host.error().message;
  ::close(master);
}

TEST(SlcanBus, GarbledStreamFailsTheBusWithAReason) {
  auto pty = open_pty_pair();
  ASSERT_TRUE(pty.ok());
  SlcanOptions ao;
  ao.role = SlcanRole::adapter;
  auto adapter = std::move(SlcanBus::adopt(pty->master_fd, "adapter", ao)).value();
  std::unique_ptr<SlcanBus> host;
  {
    Pump pump(*adapter);
    host = std::move(SlcanBus::adopt(pty->slave_fd, pty->slave_path, SlcanOptions{})).value();
  }
  // A few bad lines are tolerated...
  ASSERT_TRUE(adapter->write_raw("t1?20\rt14\x02\r").ok());
  ASSERT_TRUE(adapter->send(CanFrame::make(0x141, 1, {7})).ok());
  auto ok = receive_within(*host, std::chrono::milliseconds(500));
  ASSERT_TRUE(ok.has_value());
  EXPECT_EQ(ok->data[0], 7);
  EXPECT_EQ(host->stats().bad_input, 2u);
  // ... a stream of garbage is not.
  std::mt19937_64 rng(1);
  std::string junk(4000, '\0');
  for (auto& c : junk) c = static_cast<char>(rng() % 2 == 0 ? '\r' : rng());
  ASSERT_TRUE(adapter->write_raw(junk).ok());
  std::optional<Error> failure;
  for (int i = 0; i < 500 && !failure; ++i) {
    auto r = host->receive(std::chrono::milliseconds(2));
    if (!r) failure = r.error();
  }
  ASSERT_TRUE(failure.has_value());
  EXPECT_NE(failure->message.find("garbled input"), std::string::npos) << failure->message;
  EXPECT_TRUE(host->error().has_value());
  EXPECT_FALSE(host->receive(0ns).ok()) << "a failed bus stays failed";
  EXPECT_TRUE(host->send(CanFrame::make(0x147, 4, {1})).ok()) << "but a stop still gets out";
}

TEST(SlcanBus, PeerGoingAwayIsALostLink) {
  auto pty = open_pty_pair();
  ASSERT_TRUE(pty.ok());
  SlcanOptions ao;
  ao.role = SlcanRole::adapter;
  auto adapter = std::move(SlcanBus::adopt(pty->master_fd, "adapter", ao)).value();
  std::unique_ptr<SlcanBus> host;
  {
    Pump pump(*adapter);
    host = std::move(SlcanBus::adopt(pty->slave_fd, pty->slave_path, SlcanOptions{})).value();
  }
  adapter->close();
  std::optional<Error> failure;
  for (int i = 0; i < 100 && !failure; ++i) {
    auto r = host->receive(std::chrono::milliseconds(5));
    if (!r) failure = r.error();
  }
  ASSERT_TRUE(failure.has_value());
  EXPECT_NE(failure->message.find("link lost"), std::string::npos) << failure->message;
  EXPECT_FALSE(host->send(CanFrame::make(0x141, 0)).ok());
  host->close();
  host->close();  // idempotent
}

TEST(SlcanBus, PeerNotReadingFillsTheTransmitBufferWithoutFailingTheBus) {
  auto pty = open_pty_pair();
  ASSERT_TRUE(pty.ok());
  SlcanOptions ao;
  ao.role = SlcanRole::adapter;
  auto adapter = std::move(SlcanBus::adopt(pty->master_fd, "adapter", ao)).value();
  std::unique_ptr<SlcanBus> host;
  {
    Pump pump(*adapter);
    host = std::move(SlcanBus::adopt(pty->slave_fd, pty->slave_path, SlcanOptions{})).value();
  }
  // Nobody reads the adapter side now.
  int refused = 0;
  for (int i = 0; i < 20000 && refused == 0; ++i) {
    if (!host->send(CanFrame::make(0x14C, 8, {})).ok()) ++refused;
  }
  EXPECT_EQ(refused, 1);
  EXPECT_FALSE(host->error().has_value());
  EXPECT_GE(host->stats().send_failures, 1u);
}

TEST(SlcanBus, OpenRefusesWhatIsNotATerminal) {
  auto missing = SlcanBus::open("/nonexistent/ttyACM9", 921600, SlcanOptions{});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("no such device"), std::string::npos);
  auto file = SlcanBus::open("/dev/null", 921600, SlcanOptions{});
  ASSERT_FALSE(file.ok());
  EXPECT_NE(file.error().message.find("not a terminal"), std::string::npos);
}

TEST(SlcanBus, CreatedPtyServesAHostThatOpensItsPath) {
  SlcanOptions ao;
  ao.role = SlcanRole::adapter;
  auto adapter = SlcanBus::create_pty(ao);
  ASSERT_TRUE(adapter.ok()) << adapter.error().describe();
  const std::string path = adapter.value()->peer_path();
  ASSERT_FALSE(path.empty());
  Pump pump(*adapter.value());
  auto host = SlcanBus::open(path, 921600, SlcanOptions{});
  ASSERT_TRUE(host.ok()) << host.error().describe();
  EXPECT_EQ(host.value()->describe(), "slcan:" + path);
}

}  // namespace
}  // namespace wheg::hardware
