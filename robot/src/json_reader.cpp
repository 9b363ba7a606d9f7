#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include <wheg/robot/json_reader.hpp>

namespace wheg {
namespace {

std::string format_number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

}  // namespace

bool Range::contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (min_open ? !(x > min) : !(x >= min)) return false;
  if (max_open ? !(x < max) : !(x <= max)) return false;
  return true;
}

std::string Range::describe() const {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return "must be in " + std::string(min_open ? "(" : "[") + format_number(min) + ", " +
           format_number(max) + (max_open ? ")" : "]");
  }
  if (has_min) return std::string("must be ") + (min_open ? "> " : ">= ") + format_number(min);
  if (has_max) return std::string("must be ") + (max_open ? "< " : "<= ") + format_number(max);
  return "must be a finite number";
}

JsonReader::JsonReader(const nlohmann::json& object, std::string path)
    : JsonReader(object, std::move(path), std::make_shared<std::optional<Error>>()) {}

JsonReader::JsonReader(const nlohmann::json& object, std::string path,
                       std::shared_ptr<std::optional<Error>> sink)
    : object_(&object), path_(std::move(path)), first_error_(std::move(sink)) {
  if (!object_->is_object()) {
    if (!first_error_->has_value()) {
      *first_error_ = Error{"must be an object", path_.empty() ? "(document)" : path_};
    }
  }
}

std::string JsonReader::path_of(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void JsonReader::fail(std::string_view key, std::string message) {
  if (!first_error_->has_value()) *first_error_ = Error{std::move(message), path_of(key)};
}

Status JsonReader::status() const {
  if (first_error_->has_value()) return **first_error_;
  return {};
}

bool JsonReader::has(std::string_view key) const {
  return object_->is_object() && object_->contains(key);
}

const nlohmann::json* JsonReader::find(std::string_view key, bool required) {
  seen_.emplace(key);
  if (!object_->is_object()) return nullptr;
  auto it = object_->find(key);
  if (it == object_->end()) {
    if (required) fail(key, "is required");
    return nullptr;
  }
  return &*it;
}

double JsonReader::number(std::string_view key, Range range) {
  const auto* j = find(key, true);
  if (j == nullptr) return 0.0;
  if (!j->is_number()) {
    fail(key, "must be a number");
    return 0.0;
  }
  const double x = j->get<double>();
  if (!range.contains(x)) fail(key, range.describe() + " (got " + format_number(x) + ")");
  return x;
}

double JsonReader::number_or(std::string_view key, double fallback, Range range) {
  if (!has(key)) {
    seen_.emplace(key);
    return fallback;
  }
  return number(key, range);
}

int JsonReader::integer(std::string_view key, int min, int max) {
  const auto* j = find(key, true);
  if (j == nullptr) return min;
  if (!j->is_number_integer()) {
    fail(key, "must be an integer");
    return min;
  }
  const auto x = j->get<long long>();
  if (x < min || x > max) {
    fail(key, "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
                  "] (got " + std::to_string(x) + ")");
    return min;
  }
  return static_cast<int>(x);
}

int JsonReader::integer_or(std::string_view key, int fallback, int min, int max) {
  if (!has(key)) {
    seen_.emplace(key);
    return fallback;
  }
  return integer(key, min, max);
}

bool JsonReader::boolean_or(std::string_view key, bool fallback) {
  const auto* j = find(key, false);
  if (j == nullptr) return fallback;
  if (!j->is_boolean()) {
    fail(key, "must be true or false");
    return fallback;
  }
  return j->get<bool>();
}

std::string JsonReader::string(std::string_view key) {
  const auto* j = find(key, true);
  if (j == nullptr) return {};
  if (!j->is_string()) {
    fail(key, "must be a string");
    return {};
  }
  return j->get<std::string>();
}

std::string JsonReader::string_or(std::string_view key, std::string fallback) {
  if (!has(key)) {
    seen_.emplace(key);
    return fallback;
  }
  return string(key);
}

std::string JsonReader::choice(std::string_view key, const std::vector<std::string>& allowed) {
  std::string value = string(key);
  if (!ok()) return value;
  for (const auto& a : allowed) {
    if (a == value) return value;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "must be one of " + list + " (got \"" + value + "\")");
  return value;
}

std::string JsonReader::choice_or(std::string_view key, std::string fallback,
                                  const std::vector<std::string>& allowed) {
  if (!has(key)) {
    seen_.emplace(key);
    return fallback;
  }
  return choice(key, allowed);
}

std::vector<double> JsonReader::numbers(std::string_view key, std::size_t count, Range range) {
  std::vector<double> out;
  const auto* j = find(key, true);
  if (j == nullptr) return std::vector<double>(count, 0.0);
  if (!j->is_array() || j->size() != count) {
    fail(key, "must be an array of " + std::to_string(count) + " numbers");
    return std::vector<double>(count, 0.0);
  }
  for (std::size_t i = 0; i < count; ++i) {
    const auto& e = (*j)[i];
    const std::string at = std::string(key) + "[" + std::to_string(i) + "]";
    if (!e.is_number()) {
      fail(at, "must be a number");
      out.push_back(0.0);
      continue;
    }
    const double x = e.get<double>();
    if (!range.contains(x)) fail(at, range.describe() + " (got " + format_number(x) + ")");
    out.push_back(x);
  }
  return out;
}

std::vector<std::string> JsonReader::strings_or(std::string_view key) {
  std::vector<std::string> out;
  const auto* j = find(key, false);
  if (j == nullptr) return out;
  if (!j->is_array()) {
    fail(key, "must be an array of strings");
    return out;
  }
  for (std::size_t i = 0; i < j->size(); ++i) {
    if (!(*j)[i].is_string()) {
      fail(std::string(key) + "[" + std::to_string(i) + "]", "must be a string");
      continue;
    }
    out.push_back((*j)[i].get<std::string>());
  }
  return out;
}

JsonReader JsonReader::object(std::string_view key) {
  static const nlohmann::json kEmpty = nlohmann::json::object();
  const auto* j = find(key, true);
  if (j == nullptr) return JsonReader(kEmpty, path_of(key), first_error_);
  return JsonReader(*j, path_of(key), first_error_);
}

std::vector<JsonReader> JsonReader::objects(std::string_view key, std::size_t min_count,
                                            std::size_t max_count) {
  std::vector<JsonReader> out;
  const auto* j = find(key, true);
  if (j == nullptr) return out;
  if (!j->is_array()) {
    fail(key, "must be an array");
    return out;
  }
  if (j->size() < min_count || j->size() > max_count) {
    fail(key, min_count == max_count ? "must have exactly " + std::to_string(min_count) + " entries"
                                     : "must have " + std::to_string(min_count) + " to " +
                                           std::to_string(max_count) + " entries");
    return out;
  }
  for (std::size_t i = 0; i < j->size(); ++i) {
    out.push_back(JsonReader((*j)[i], path_of(key) + "[" + std::to_string(i) + "]", first_error_));
  }
  return out;
}

void JsonReader::reject_unknown_keys() {
  if (!object_->is_object()) return;
  for (const auto& item : object_->items()) {
    if (seen_.find(item.key()) == seen_.end()) {
      std::string known;
      for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
      fail(item.key(), "unknown key (allowed: " + known + ")");
      return;
    }
  }
}

}  // namespace wheg
