#include <charconv>
#include <cmath>
#include <fstream>
#include <ostream>

#include <wheg/core/recorder.hpp>
#include <wheg/core/rotation.hpp>

namespace wheg {
namespace {

constexpr std::size_t kFixedColumns = 9 + 4 * kHubCount + 4;

void append(std::string& line, double x) {
  char buf[32];
  if (!std::isfinite(x)) {
    line += std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
    return;
  }
  const auto r = std::to_chars(buf, buf + sizeof(buf), x);
  line.append(buf, r.ptr);
}

}  // namespace

RecordRow record_row(const TickRecord& tick, std::span<const double> controller_state) {
  return RecordRow{&tick.state, &tick.command, &tick.targets, controller_state};
}

RecordRow record_row(const Snapshot& snapshot) {
  return RecordRow{&snapshot.state, &snapshot.command, &snapshot.targets,
                   snapshot.controller_state_values};
}

std::vector<std::string> Recorder::columns(std::span<const std::string> names) {
  std::vector<std::string> c = {"t_s", "x_m", "y_m", "z_m", "qw", "qx", "qy", "qz", "yaw_rad"};
  for (std::size_t i = 0; i < kHubCount; ++i) {
    const std::string n = std::to_string(i);
    c.push_back("hub" + n + "_pos_rad");
    c.push_back("hub" + n + "_vel_rad_s");
    c.push_back("target" + n + "_pos_rad");
    c.push_back("target" + n + "_vel_rad_s");
  }
  for (const char* k : {"cmd_v_m_s", "cmd_w_rad_s", "cmd_h_m", "cmd_mode"}) c.emplace_back(k);
  for (const auto& n : names) c.push_back("ctl_" + n);
  return c;
}

Expected<Recorder> Recorder::open(const std::filesystem::path& file,
                                  std::span<const std::string> controller_state_names) {
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  if (ec) return Error{"cannot create the folder: " + ec.message(), file.string()};
  auto stream = std::make_unique<std::ofstream>(file, std::ios::binary | std::ios::trunc);
  if (!*stream) return Error{"cannot open for writing", file.string()};
  return Recorder(std::move(stream), file, controller_state_names);
}

Recorder::Recorder(std::ostream& out, std::span<const std::string> names) : out_(&out) {
  header(names);
}

Recorder::Recorder(std::unique_ptr<std::ostream> owned, std::filesystem::path file,
                   std::span<const std::string> names)
    : owned_(std::move(owned)), out_(owned_.get()), file_(std::move(file)) {
  header(names);
}

Recorder::Recorder(Recorder&&) noexcept = default;
Recorder& Recorder::operator=(Recorder&&) noexcept = default;
Recorder::~Recorder() {
  if (out_ != nullptr) out_->flush();
}

void Recorder::header(std::span<const std::string> names) {
  state_count_ = names.size();
  columns_ = kFixedColumns + names.size();
  const auto cols = columns(names);
  line_.clear();
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (i > 0) line_ += ',';
    line_ += cols[i];
  }
  line_ += '\n';
  out_->write(line_.data(), static_cast<std::streamsize>(line_.size()));
  line_.reserve(24 * columns_);
}

void Recorder::write(const RecordRow& row) {
  line_.clear();
  const RobotState& s = *row.state;
  const auto& p = s.body_pose.p_world_body_m;
  const auto& q = s.body_pose.q_world_body;
  auto cell = [this](double x) {
    append(line_, x);
    line_ += ',';
  };
  cell(s.t_s);
  for (double x : p) cell(x);
  for (double x : q) cell(x);
  cell(math::yaw_rad(q));
  for (std::size_t i = 0; i < kHubCount; ++i) {
    cell(s.hubs[i].pos_rad);
    cell(s.hubs[i].vel_rad_s);
    cell(row.targets->pos_rad[i]);
    cell(row.targets->vel_rad_s[i]);
  }
  cell(row.command->v_m_s);
  cell(row.command->w_rad_s);
  cell(row.command->h_m);
  cell(row.command->mode == WheelMode::legged ? 1.0 : 0.0);
  for (std::size_t i = 0; i < state_count_; ++i) {
    if (i < row.controller_state.size()) append(line_, row.controller_state[i]);
    line_ += ',';
  }
  line_.back() = '\n';
  out_->write(line_.data(), static_cast<std::streamsize>(line_.size()));
  ++rows_;
}

Status Recorder::close() {
  if (out_ == nullptr) return {};
  out_->flush();
  const bool good = static_cast<bool>(*out_);
  if (owned_) {
    if (auto* f = dynamic_cast<std::ofstream*>(owned_.get()); f != nullptr) f->close();
    const bool closed_ok = static_cast<bool>(*owned_);
    owned_.reset();
    out_ = nullptr;
    if (!good || !closed_ok) return Error{"write failed", file_.string()};
    return {};
  }
  out_ = nullptr;
  if (!good) return Error{"write failed", "recorder"};
  return {};
}

}  // namespace wheg
