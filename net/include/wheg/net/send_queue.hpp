#pragma once
// A websocket client's bounded send queue: the frames waiting to go out, the one being
// written at the front. A telemetry frame replaces the waiting frame of its stream (a client
// that reads slowly gets the latest state, not a backlog); any other frame is appended, and
// when that takes the queue past its frame or byte limit the client is too slow and the
// server closes it. No sockets: tested directly.

#include <cstddef>
#include <deque>
#include <memory>
#include <string>

namespace wheg::net {

struct SendQueueLimits {
  std::size_t frames = 512;
  std::size_t bytes = std::size_t{8} << 20;
};

class SendQueue {
 public:
  using Text = std::shared_ptr<const std::string>;
  static constexpr int kNoSlot = -1;

  enum class Push {
    appended,    // at the back
    replaced,    // took the place of the waiting frame of its slot (that one is dropped)
    over_limit,  // appended, and now past a limit: the client is too slow, close it
  };

  explicit SendQueue(SendQueueLimits limits) : limits_(limits) {}

  // `slot`: 0.. for a telemetry stream (replaces its waiting frame), kNoSlot otherwise.
  Push push(Text text, int slot);

  // The frame at the front is being written (it must exist); it is never replaced.
  const std::string& begin_write();
  // The write ended: the front frame leaves the queue.
  void end_write();
  // The write failed: nothing is being written any more (the queue is cleared after).
  void abandon_write() { writing_ = false; }
  bool writing() const { return writing_; }

  // Keeps only the frame being written (a close frame is to follow it).
  void keep_in_flight_only();
  // Forgets every frame, the one being written included (whose write still ends).
  void clear();

  bool empty() const { return queue_.empty(); }
  std::size_t frames() const { return queue_.size(); }
  std::size_t bytes() const { return bytes_; }

 private:
  struct Out {
    Text text;
    int slot = kNoSlot;
  };

  const SendQueueLimits limits_;
  std::deque<Out> queue_;
  std::size_t bytes_ = 0;
  bool writing_ = false;
};

}  // namespace wheg::net
