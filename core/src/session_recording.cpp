#include <wheg/core/session_recording.hpp>

namespace wheg {

bool is_plain_csv_name(std::string_view name) {
  if (name.size() <= 4 || name.size() > 128 || name.front() == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return name.ends_with(".csv");
}

SessionRecording::SessionRecording(std::filesystem::path data_dir)
    : data_dir_(std::move(data_dir)) {}

Expected<RecordInfo> SessionRecording::apply(const RecordRequest& request, std::uint64_t seq,
                                             std::span<const std::string> controller_state_names) {
  if (!request.start) {
    if (!recorder_) return Error{"no recording is running", "action"};
    auto closed = recorder_->close();
    recorder_.reset();
    const std::lock_guard lock(mutex_);
    info_.recording = false;
    if (!closed) return closed.error();
    return info_;
  }
  if (recorder_) return Error{"a recording is already running", "action"};
  const std::string file =
      request.file.empty() ? "record-" + std::to_string(seq) + ".csv" : request.file;
  if (!is_plain_csv_name(file)) {
    return Error{"must be a plain file name of letters, digits, '.', '_', '-' ending in .csv",
                 "file"};
  }
  auto opened = Recorder::open(data_dir_ / file, controller_state_names);
  if (!opened) return opened.error();
  recorder_.emplace(std::move(opened).value());
  const std::lock_guard lock(mutex_);
  info_ = RecordInfo{true, file, 0};
  return info_;
}

void SessionRecording::write(const TickRecord& tick, std::span<const double> controller_state) {
  if (!recorder_) return;
  recorder_->write(tick, controller_state);
  const std::lock_guard lock(mutex_);
  info_.rows = recorder_->rows();
}

void SessionRecording::close() {
  if (!recorder_) return;
  (void)recorder_->close();
  recorder_.reset();
  const std::lock_guard lock(mutex_);
  info_.recording = false;
}

RecordInfo SessionRecording::info() const {
  const std::lock_guard lock(mutex_);
  return info_;
}

}  // namespace wheg
