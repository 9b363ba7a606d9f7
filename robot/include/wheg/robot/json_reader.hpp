#pragma once
// Reads a JSON object field by field, checking type and range, and remembers the first
// problem with its JSON path ("wheels[2].four_bar.CB_m: must be > 0"). Shared by every
// reader of description files (robots here; scenes and scenarios in engine/).

#include <limits>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <wheg/core/expected.hpp>

namespace wheg {

// A closed or open interval for a number field; the message says it in words.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  // true: value must be > min
  bool max_open = false;  // true: value must be < max

  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity()}; }
  static Range closed(double lo, double hi) { return {lo, hi}; }
  static Range any() { return {}; }

  bool contains(double x) const;
  std::string describe() const;  // "must be > 0", "must be in [0, 1]"
};

class JsonReader {
 public:
  // `path` is the path of `object` itself ("" for the document root).
  JsonReader(const nlohmann::json& object, std::string path);

  double number(std::string_view key, Range range);
  double number_or(std::string_view key, double fallback, Range range);
  int integer(std::string_view key, int min, int max);
  int integer_or(std::string_view key, int fallback, int min, int max);
  bool boolean_or(std::string_view key, bool fallback);
  std::string string(std::string_view key);
  std::string string_or(std::string_view key, std::string fallback);
  // One of `allowed`; the message lists them.
  std::string choice(std::string_view key, const std::vector<std::string>& allowed);
  std::string choice_or(std::string_view key, std::string fallback,
                        const std::vector<std::string>& allowed);
  // A fixed-size array of numbers.
  std::vector<double> numbers(std::string_view key, std::size_t count, Range range);
  std::vector<std::string> strings_or(std::string_view key);

  bool has(std::string_view key) const;
  JsonReader object(std::string_view key);
  // The elements of an array of objects, each with its own path ("wheels[2]").
  std::vector<JsonReader> objects(std::string_view key, std::size_t min_count,
                                  std::size_t max_count);

  // Flags every key of this object that no call above asked for.
  void reject_unknown_keys();

  // Reports a problem found by the caller (a cross-field check) at `key` of this object.
  void fail(std::string_view key, std::string message);

  const std::string& path() const { return path_; }
  std::string path_of(std::string_view key) const;
  bool ok() const { return !first_error_->has_value(); }
  Status status() const;

 private:
  JsonReader(const nlohmann::json& object, std::string path,
             std::shared_ptr<std::optional<Error>> sink);
  const nlohmann::json* find(std::string_view key, bool required);

  const nlohmann::json* object_;
  std::string path_;
  std::set<std::string, std::less<>> seen_;
  std::shared_ptr<std::optional<Error>> first_error_;  // shared by a reader and its children
};

}  // namespace wheg
