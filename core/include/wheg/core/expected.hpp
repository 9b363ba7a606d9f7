#pragma once
// Result type for anything that can fail on user input (files, JSON, flags, targets).
// C++20 has no std::expected; this is the small subset we need.

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <variant>

namespace wheg {

// What went wrong with user input: `field` names the JSON path, flag or quantity
// (e.g. "wheels[2].four_bar.CB_m"), `message` says the allowed range.
// `code` is machine-readable for callers that must tell failures apart ("out_of_range",
// "unknown_name", "bad_parameter", "unsupported", ...); empty where nobody needs to.
struct Error {
  std::string message;
  std::string field;
  std::string code{};

  // "field: message", or just the message when no field applies.
  std::string describe() const { return field.empty() ? message : field + ": " + message; }
};

namespace detail {
// Misuse is a programming error (design habit 5): it aborts in every build type, where an
// assert would vanish under NDEBUG and leave std::get to throw or read the wrong member.
[[noreturn]] inline void expected_misuse(const char* what, const std::string& detail) {
  std::fprintf(stderr, "wheg: %s%s\n", what, detail.c_str());
  std::fflush(stderr);
  std::abort();
}
}  // namespace detail

template <typename T>
class Expected {
 public:
  Expected(T value) : data_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Expected(Error error) : data_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    check_value();
    return std::get<T>(data_);
  }
  T& value() & {
    check_value();
    return std::get<T>(data_);
  }
  T&& value() && {
    check_value();
    return std::get<T>(std::move(data_));
  }
  const T& operator*() const& { return value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const {
    if (ok()) detail::expected_misuse("Expected::error() called on a value", "");
    return std::get<Error>(data_);
  }

 private:
  void check_value() const {
    if (!ok()) {
      detail::expected_misuse("Expected::value() called on an error: ",
                              std::get<Error>(data_).describe());
    }
  }

  std::variant<T, Error> data_;
};

// Expected<void>: success or an Error.
class Status {
 public:
  Status() = default;
  Status(Error error)
      : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)
  static Status success() { return {}; }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const {
    if (ok_) detail::expected_misuse("Status::error() called on success", "");
    return error_;
  }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace wheg
