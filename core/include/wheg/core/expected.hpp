#pragma once
// Result type for anything that can fail on user input (files, JSON, flags, targets).
// C++20 has no std::expected; this is the small subset we need.

#include <cassert>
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

template <typename T>
class Expected {
 public:
  Expected(T value) : data_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Expected(Error error) : data_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    assert(ok());
    return std::get<T>(data_);
  }
  T& value() & {
    assert(ok());
    return std::get<T>(data_);
  }
  T&& value() && {
    assert(ok());
    return std::get<T>(std::move(data_));
  }
  const T& operator*() const& { return value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const {
    assert(!ok());
    return std::get<Error>(data_);
  }

 private:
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
    assert(!ok_);
    return error_;
  }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace wheg
