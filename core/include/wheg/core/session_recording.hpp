#pragma once
// The `record` op of a session (session.hpp), the same for the simulation and the robot: a
// CSV of the control loop (recorder.hpp) under the session's data folder, started and
// stopped on request, one row a tick. start/stop/write/close run on the loop thread;
// info() from any thread.

#include <filesystem>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <wheg/core/control_loop.hpp>
#include <wheg/core/expected.hpp>
#include <wheg/core/recorder.hpp>
#include <wheg/core/session.hpp>

namespace wheg {

// Letters, digits, '.', '_', '-', ending in .csv, not starting with '.', at most 128
// characters: a recording's name, never a path.
bool is_plain_csv_name(std::string_view name);

class SessionRecording {
 public:
  explicit SessionRecording(std::filesystem::path data_dir);

  // Loop thread. Start: `request.file` or record-<seq>.csv; errors name the field.
  Expected<RecordInfo> apply(const RecordRequest& request, std::uint64_t seq,
                             std::span<const std::string> controller_state_names);
  void write(const TickRecord& tick, std::span<const double> controller_state);
  void close();  // closes a running recording (the session stops)

  RecordInfo info() const;

 private:
  std::filesystem::path data_dir_;
  std::optional<Recorder> recorder_;
  mutable std::mutex mutex_;  // guards info_
  RecordInfo info_{};
};

}  // namespace wheg
