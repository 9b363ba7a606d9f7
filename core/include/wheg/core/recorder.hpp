#pragma once
// A CSV time series of the control loop, one row a tick: time, chassis pose, the eight hubs
// (measured angle and rate, target angle and rate), the command and the controller's state.
// Written by the scenario runner for every trial; the server's `record` op writes the same
// columns from a Snapshot. Numbers are printed in their shortest round-trip form, so a
// file read back gives the same doubles and two identical runs give identical files.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <wheg/core/control_loop.hpp>
#include <wheg/core/expected.hpp>
#include <wheg/core/session.hpp>

namespace wheg {

// One row, as pointers into whatever holds the tick (a TickRecord, a Snapshot).
struct RecordRow {
  const RobotState* state = nullptr;
  const DriveCommand* command = nullptr;
  const HubTargets* targets = nullptr;
  std::span<const double> controller_state;  // same length as the recorder's state names
};

RecordRow record_row(const TickRecord& tick, std::span<const double> controller_state);
RecordRow record_row(const Snapshot& snapshot);

class Recorder {
 public:
  // Column names: t_s, x_m, y_m, z_m, qw, qx, qy, qz, yaw_rad, then per hub i (0..7, hub
  // order of robot_state.hpp) hub<i>_pos_rad, hub<i>_vel_rad_s, target<i>_pos_rad,
  // target<i>_vel_rad_s, then cmd_v_m_s, cmd_w_rad_s, cmd_h_m, cmd_mode (0 rolling,
  // 1 legged), then ctl_<name> for each controller state value.
  static std::vector<std::string> columns(std::span<const std::string> controller_state_names);

  // Creates (truncates) the file, with its parent folders, and writes the header.
  static Expected<Recorder> open(const std::filesystem::path& file,
                                 std::span<const std::string> controller_state_names);
  // Writes into a stream the caller owns (it must outlive the recorder).
  Recorder(std::ostream& out, std::span<const std::string> controller_state_names);

  Recorder(Recorder&&) noexcept;
  Recorder& operator=(Recorder&&) noexcept;
  ~Recorder();

  // A row whose controller state has another length than the header is padded with empty
  // cells or cut, so the file stays rectangular.
  void write(const RecordRow& row);
  void write(const TickRecord& tick, std::span<const double> controller_state) {
    write(record_row(tick, controller_state));
  }
  void write(const Snapshot& snapshot) { write(record_row(snapshot)); }

  std::uint64_t rows() const { return rows_; }
  std::size_t column_count() const { return columns_; }
  // Flushes; an error names the file when the disk refused it.
  Status close();

 private:
  Recorder(std::unique_ptr<std::ostream> owned, std::filesystem::path file,
           std::span<const std::string> names);
  void header(std::span<const std::string> names);

  std::unique_ptr<std::ostream> owned_;
  std::ostream* out_ = nullptr;
  std::filesystem::path file_;
  std::size_t state_count_ = 0;
  std::size_t columns_ = 0;
  std::uint64_t rows_ = 0;
  std::string line_;  // reused between rows
};

}  // namespace wheg
