#include <condition_variable>
#include <deque>
#include <vector>

#include <wheg/hardware/memory_bus.hpp>

namespace wheg::hardware {

struct MemoryBus::Shared {
  struct Inbox {
    std::deque<CanFrame> frames;
    std::condition_variable ready;
    std::uint64_t overruns = 0;
  };

  std::string name;
  std::size_t capacity;
  mutable std::mutex mutex;
  std::vector<std::shared_ptr<Inbox>> inboxes;  // one per open endpoint
  std::optional<Error> failure;

  Shared(std::string n, std::size_t c) : name(std::move(n)), capacity(c) {}
};

namespace {

class MemoryEndpoint final : public CanBus {
 public:
  using Shared = MemoryBus::Shared;

  explicit MemoryEndpoint(std::shared_ptr<Shared> shared)
      : shared_(std::move(shared)), inbox_(std::make_shared<Shared::Inbox>()) {
    std::lock_guard lock(shared_->mutex);
    shared_->inboxes.push_back(inbox_);
  }
  ~MemoryEndpoint() override { close(); }

  Status send(const CanFrame& frame) override {
    if (!frame.valid()) return Error{"invalid frame " + to_string(frame), describe()};
    std::lock_guard lock(shared_->mutex);
    if (auto e = failed_locked()) {
      ++stats_.send_failures;
      return *e;
    }
    for (auto& box : shared_->inboxes) {
      if (box == inbox_) continue;
      if (box->frames.size() >= shared_->capacity) {
        ++box->overruns;  // the receiver's loss, as a CAN controller's rx overflow
        continue;
      }
      box->frames.push_back(frame);
      box->ready.notify_one();
    }
    ++stats_.frames_sent;
    return {};
  }

  Status send_many(std::span<const CanFrame> frames) override {
    for (const CanFrame& f : frames) {
      if (!f.valid()) return Error{"invalid frame " + to_string(f), describe()};
    }
    std::lock_guard lock(shared_->mutex);
    if (auto e = failed_locked()) {
      stats_.send_failures += frames.size();
      return *e;
    }
    for (auto& box : shared_->inboxes) {
      if (box == inbox_) continue;
      for (const CanFrame& f : frames) {
        if (box->frames.size() >= shared_->capacity) {
          ++box->overruns;
          continue;
        }
        box->frames.push_back(f);
      }
      box->ready.notify_one();
    }
    stats_.frames_sent += frames.size();
    return {};
  }

  Expected<std::optional<CanFrame>> receive(Nanoseconds timeout) override {
    std::unique_lock lock(shared_->mutex);
    auto has_news = [&] { return closed_ || shared_->failure || !inbox_->frames.empty(); };
    if (timeout > Nanoseconds(0) && !has_news()) inbox_->ready.wait_for(lock, timeout, has_news);
    if (auto e = failed_locked()) return *e;
    if (inbox_->frames.empty()) return std::optional<CanFrame>{};
    CanFrame f = inbox_->frames.front();
    inbox_->frames.pop_front();
    ++stats_.frames_received;
    return std::optional<CanFrame>{f};
  }

  void close() noexcept override {
    std::lock_guard lock(shared_->mutex);
    if (closed_) return;
    closed_ = true;
    std::erase(shared_->inboxes, inbox_);
    inbox_->ready.notify_all();
  }

  std::optional<Error> error() const override {
    std::lock_guard lock(shared_->mutex);
    return shared_->failure;
  }

  std::string describe() const override { return "mem:" + shared_->name; }

  BusStats stats() const override {
    std::lock_guard lock(shared_->mutex);
    BusStats s = stats_;
    s.rx_overruns = inbox_->overruns;
    return s;
  }

 private:
  std::optional<Error> failed_locked() const {
    if (shared_->failure) return shared_->failure;
    if (closed_) return Error{"bus closed", describe()};
    return std::nullopt;
  }

  std::shared_ptr<Shared> shared_;
  std::shared_ptr<Shared::Inbox> inbox_;
  bool closed_ = false;
  BusStats stats_{};
};

}  // namespace

MemoryBus::MemoryBus(std::string name, std::size_t queue_capacity)
    : shared_(std::make_shared<Shared>(std::move(name), queue_capacity)) {}

MemoryBus::~MemoryBus() = default;

const std::string& MemoryBus::name() const {
  return shared_->name;
}

std::unique_ptr<CanBus> MemoryBus::connect() {
  return std::make_unique<MemoryEndpoint>(shared_);
}

std::pair<std::unique_ptr<CanBus>, std::unique_ptr<CanBus>> MemoryBus::pair(
    std::string name, std::size_t queue_capacity) {
  MemoryBus bus(std::move(name), queue_capacity);
  auto a = bus.connect();
  auto b = bus.connect();
  return {std::move(a), std::move(b)};
}

void MemoryBus::fail(Error error) {
  std::lock_guard lock(shared_->mutex);
  if (!shared_->failure) shared_->failure = std::move(error);
  for (auto& box : shared_->inboxes) box->ready.notify_all();
}

MemoryBus& MemoryBusRegistry::get(const std::string& name) {
  std::lock_guard lock(mutex_);
  auto& slot = buses_[name];
  if (!slot) slot = std::make_unique<MemoryBus>(name);
  return *slot;
}

}  // namespace wheg::hardware
