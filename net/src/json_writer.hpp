#pragma once
// A small append-only JSON writer for the hot paths (telemetry frames at 50 Hz per client):
// no DOM, no allocation beyond the output string, doubles through std::to_chars.
// Private to net/.

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <wheg/net/protocol.hpp>

namespace wheg::net::detail {

class JsonWriter {
 public:
  // Decimals for measured quantities: 1 um, 1 urad, 1 uN. Fixed-point is several times
  // faster than general formatting and keeps frames short; times use the exact form.
  static constexpr int kDecimals = 6;

  explicit JsonWriter(std::string& out) : out_(out) {}

  JsonWriter& begin_object() {
    value_prefix();
    out_ += '{';
    push();
    return *this;
  }
  JsonWriter& end_object() {
    out_ += '}';
    pop();
    return *this;
  }
  JsonWriter& begin_array() {
    value_prefix();
    out_ += '[';
    push();
    return *this;
  }
  JsonWriter& end_array() {
    out_ += ']';
    pop();
    return *this;
  }

  // Keys are our own literals: no escaping needed.
  JsonWriter& key(std::string_view name) {
    comma();
    out_ += '"';
    out_ += name;
    out_ += "\":";
    after_key_ = true;
    return *this;
  }

  // A key from outside (plugin parameter names): escaped like any string.
  JsonWriter& escaped_key(std::string_view name) {
    comma();
    append_json_string(out_, name);
    out_ += ':';
    after_key_ = true;
    return *this;
  }

  // `value` rounded to `decimals` places (6, 4 or 3; others give 9), trailing zeros dropped.
  JsonWriter& number(double value, int decimals = kDecimals) {
    const bool comma = take_separator();
    switch (decimals) {
      case 6:
        append_fixed<6>(value, comma);
        break;
      case 4:
        append_fixed<4>(value, comma);
        break;
      case 3:
        append_fixed<3>(value, comma);
        break;
      default:
        append_fixed<9>(value, comma);
        break;
    }
    return *this;
  }
  // Shortest text that reads back to the same double.
  JsonWriter& exact(double value) {
    value_prefix();
    if (!std::isfinite(value)) {
      out_ += "null";
      return *this;
    }
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out_.append(buffer, result.ptr);
    return *this;
  }
  JsonWriter& integer(std::uint64_t value) {
    value_prefix();
    char buffer[24];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    out_.append(buffer, result.ptr);
    return *this;
  }
  JsonWriter& boolean(bool value) {
    value_prefix();
    out_ += value ? "true" : "false";
    return *this;
  }
  JsonWriter& null() {
    value_prefix();
    out_ += "null";
    return *this;
  }
  JsonWriter& string(std::string_view text) {
    value_prefix();
    append_json_string(out_, text);
    return *this;
  }
  // Already-encoded JSON text.
  JsonWriter& raw(std::string_view json_text) {
    value_prefix();
    out_ += json_text;
    return *this;
  }

  template <std::size_t N>
  JsonWriter& numbers(const std::array<double, N>& values, int decimals = kDecimals) {
    begin_array();
    for (const double v : values) number(v, decimals);
    return end_array();
  }

 private:
  // Digits written backwards into a local buffer, divisions by constants only: this runs
  // some 400 times per state frame.
  // `comma`: a separator goes first (written with the digits, in one append).
  template <int Decimals>
  void append_fixed(double value, bool comma) {
    // JSON has no NaN or infinity: a non-finite measurement goes out as null.
    if (!std::isfinite(value)) {
      out_ += comma ? ",null" : "null";
      return;
    }
    constexpr std::uint64_t kScale = [] {
      std::uint64_t scale = 1;
      for (int i = 0; i < Decimals; ++i) scale *= 10;
      return scale;
    }();
    // Beyond about 9e9 the scaled value might not fit: general form, 9 significant digits.
    if (std::fabs(value) >= 9.0e9) {
      if (comma) out_ += ',';
      char buffer[40];
      const auto result =
          std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 9);
      out_.append(buffer, result.ptr);
      return;
    }
    const double scaled = value * static_cast<double>(kScale);
    const bool negative = scaled < 0.0;
    // Round half away from zero.
    auto magnitude = static_cast<std::uint64_t>((negative ? -scaled : scaled) + 0.5);
    auto whole = magnitude / kScale;
    auto fraction = magnitude % kScale;
    char buffer[40];
    char* const end = buffer + sizeof buffer;
    char* p = end;
    if (fraction != 0) {
      int digits = Decimals;
      while (fraction % 10 == 0) {
        fraction /= 10;
        --digits;
      }
      for (; digits > 0; --digits) {
        *--p = static_cast<char>('0' + fraction % 10);
        fraction /= 10;
      }
      *--p = '.';
    }
    do {
      *--p = static_cast<char>('0' + whole % 10);
      whole /= 10;
    } while (whole != 0);
    if (negative && (magnitude != 0)) *--p = '-';
    if (comma) *--p = ',';
    out_.append(p, static_cast<std::size_t>(end - p));
  }

  void comma() {
    if (first_[depth_]) {
      first_[depth_] = false;
    } else {
      out_ += ',';
    }
  }
  void value_prefix() {
    if (take_separator()) out_ += ',';
  }
  // Whether the next value needs a ',' before it; updates the state as if it were written.
  bool take_separator() {
    if (after_key_) {
      after_key_ = false;
      return false;
    }
    if (first_[depth_]) {
      first_[depth_] = false;
      return false;
    }
    return true;
  }
  void push() {
    if (depth_ + 1 < first_.size()) ++depth_;
    first_[depth_] = true;
  }
  void pop() {
    if (depth_ > 0) --depth_;
  }

  std::string& out_;
  std::array<bool, 16> first_{true};
  std::size_t depth_ = 0;
  bool after_key_ = false;
};

}  // namespace wheg::net::detail
