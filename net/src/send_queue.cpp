// The bounded send queue of a websocket client (wheg/net/send_queue.hpp).

#include <algorithm>
#include <utility>

#include <wheg/net/send_queue.hpp>

namespace wheg::net {

SendQueue::Push SendQueue::push(Text text, int slot) {
  if (slot != kNoSlot) {
    const auto first = queue_.begin() + (writing_ ? 1 : 0);
    const auto waiting =
        std::find_if(first, queue_.end(), [&](const Out& o) { return o.slot == slot; });
    if (waiting != queue_.end()) {
      bytes_ = bytes_ - waiting->text->size() + text->size();
      waiting->text = std::move(text);
      return Push::replaced;
    }
  }
  bytes_ += text->size();
  queue_.push_back(Out{std::move(text), slot});
  if (queue_.size() > limits_.frames || bytes_ > limits_.bytes) return Push::over_limit;
  return Push::appended;
}

const std::string& SendQueue::begin_write() {
  writing_ = true;
  return *queue_.front().text;
}

void SendQueue::end_write() {
  writing_ = false;
  if (queue_.empty()) return;
  bytes_ -= queue_.front().text->size();
  queue_.pop_front();
}

void SendQueue::keep_in_flight_only() {
  while (queue_.size() > (writing_ ? 1u : 0u)) {
    bytes_ -= queue_.back().text->size();
    queue_.pop_back();
  }
}

void SendQueue::clear() {
  queue_.clear();
  bytes_ = 0;
}

}  // namespace wheg::net
