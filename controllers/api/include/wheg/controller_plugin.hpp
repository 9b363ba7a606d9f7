#pragma once
// C++ side of the controller plugin ABI (controller_api.h) for plugin authors.
//
//   class MyController final : public wheg::plugin::ControllerBase {
//    public:
//     MyController(const wheg_robot_facts& robot, wheg::plugin::Params params);
//     int reset(std::uint64_t seed, const wheg_controller_input& state,
//               wheg::plugin::Message& msg) override;
//     int update(const wheg_controller_input& in, wheg_controller_output& out,
//                wheg::plugin::Message& msg) override;
//     // Optional (ABI 2): new parameter values on the live instance, state kept.
//     int set_params(wheg::plugin::Params params, wheg::plugin::Message& msg);
//   };
//   WHEG_CONTROLLER_ENTRY() {
//     return wheg::plugin::table<MyController>("my_controller", "what it does", kParams,
//                                              kStateNames);
//   }
//
// The generated C functions catch every exception and turn it into an error code plus
// message, so nothing but C crosses the boundary. update() should still report refusals by
// returning msg.fail(...): that path neither throws nor allocates.
// Needs C++17 and nothing but this header and controller_api.h.
//
// The table says ABI version 2, with set_params when the class has a member
//   int set_params(wheg::plugin::Params, wheg::plugin::Message&)
// (not virtual: the table is NULL there when the class has none). Define
// WHEG_PLUGIN_ABI_VERSION to 1 before including this header to build a version 1 table
// (what a plugin built against the version 1 header exports; any set_params is left out).

#include <array>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <wheg/controller_api.h>

#ifndef WHEG_PLUGIN_ABI_VERSION
#define WHEG_PLUGIN_ABI_VERSION WHEG_CONTROLLER_ABI_VERSION
#endif
#if WHEG_PLUGIN_ABI_VERSION < WHEG_CONTROLLER_ABI_VERSION_MIN || \
    WHEG_PLUGIN_ABI_VERSION > WHEG_CONTROLLER_ABI_VERSION
#error "WHEG_PLUGIN_ABI_VERSION must be between WHEG_CONTROLLER_ABI_VERSION_MIN and _VERSION"
#endif

namespace wheg::plugin {

// The host's message buffer: formats into it without allocating.
class Message {
 public:
  Message(char* buffer, std::size_t size) : buffer_(buffer), size_(size) {
    if (buffer_ != nullptr && size_ > 0) buffer_[0] = '\0';
  }

  // Writes the message and returns `code`, so that `return msg.fail(...)` reads naturally.
#if defined(__GNUC__)
  __attribute__((format(printf, 3, 4)))
#endif
  int
  fail(int code, const char* format, ...) {
    if (buffer_ != nullptr && size_ > 0) {
      va_list args;
      va_start(args, format);
      std::vsnprintf(buffer_, size_, format, args);
      va_end(args);
    }
    return code;
  }

  const char* text() const {
    return buffer_ != nullptr ? buffer_ : "";
  }
  // For passing the buffer on to a C callback (the host's kinematics).
  char* buffer() const {
    return buffer_;
  }
  std::size_t size() const {
    return size_;
  }

 private:
  char* buffer_;
  std::size_t size_;
};

// Thrown from a constructor or reset() to report a specific code; anything else thrown
// becomes WHEG_ERR_INTERNAL.
class PluginError : public std::runtime_error {
 public:
  PluginError(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

// Parameter values in schema order, range-checked by the host.
class Params {
 public:
  Params(const double* values, std::size_t count) : values_(values), count_(count) {}
  std::size_t size() const { return count_; }
  double operator[](std::size_t i) const {
    if (i >= count_) throw PluginError(WHEG_ERR_BAD_PARAMETER, "parameter index out of range");
    return values_[i];
  }

 private:
  const double* values_;
  std::size_t count_;
};

class ControllerBase {
 public:
  virtual ~ControllerBase() = default;
  virtual int reset(std::uint64_t seed, const wheg_controller_input& state, Message& msg) = 0;
  virtual int update(const wheg_controller_input& input, wheg_controller_output& output,
                     Message& msg) = 0;
};

namespace detail {

inline int from_exception(Message& msg) {
  try {
    throw;
  } catch (const PluginError& e) {
    return msg.fail(e.code(), "%s", e.what());
  } catch (const std::bad_alloc&) {
    return msg.fail(WHEG_ERR_NO_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    return msg.fail(WHEG_ERR_INTERNAL, "exception: %s", e.what());
  } catch (...) {
    return msg.fail(WHEG_ERR_INTERNAL, "unknown exception");
  }
}

// Whether T has `int set_params(Params, Message&)`.
template <class T, class = void>
struct has_set_params : std::false_type {};
template <class T>
struct has_set_params<T, std::void_t<decltype(std::declval<T&>().set_params(
                             std::declval<Params>(), std::declval<Message&>()))>> : std::true_type {
};

template <class T>
struct Thunks {
  static int create(const wheg_robot_facts* robot, const double* params, std::size_t param_count,
                    void** instance, char* message, std::size_t message_size) noexcept {
    Message msg(message, message_size);
    if (robot == nullptr || instance == nullptr) {
      return msg.fail(WHEG_ERR_BAD_INPUT, "create: null robot or instance pointer");
    }
    try {
      ControllerBase* base = new T(*robot, Params(params, param_count));
      *instance = base;
      return WHEG_OK;
    } catch (...) {
      return from_exception(msg);
    }
  }

  static void destroy(void* instance) noexcept {
    try {
      delete static_cast<ControllerBase*>(instance);
    } catch (...) {
      // A throwing destructor is a plugin bug; the host must survive it.
    }
  }

  static int reset(void* instance, std::uint64_t seed, const wheg_controller_input* state,
                   char* message, std::size_t message_size) noexcept {
    Message msg(message, message_size);
    if (instance == nullptr || state == nullptr) {
      return msg.fail(WHEG_ERR_BAD_INPUT, "reset: null pointer");
    }
    try {
      return static_cast<ControllerBase*>(instance)->reset(seed, *state, msg);
    } catch (...) {
      return from_exception(msg);
    }
  }

  static int update(void* instance, const wheg_controller_input* input,
                    wheg_controller_output* output, char* message,
                    std::size_t message_size) noexcept {
    Message msg(message, message_size);
    if (instance == nullptr || input == nullptr || output == nullptr) {
      return msg.fail(WHEG_ERR_BAD_INPUT, "update: null pointer");
    }
    try {
      return static_cast<ControllerBase*>(instance)->update(*input, *output, msg);
    } catch (...) {
      return from_exception(msg);
    }
  }

  static int set_params(void* instance, const double* params, std::size_t param_count,
                        char* message, std::size_t message_size) noexcept {
    Message msg(message, message_size);
    if (instance == nullptr || (params == nullptr && param_count > 0)) {
      return msg.fail(WHEG_ERR_BAD_INPUT, "set_params: null pointer");
    }
    try {
      // create() made a T and handed it out as its ControllerBase.
      T* self = static_cast<T*>(static_cast<ControllerBase*>(instance));
      return self->set_params(Params(params, param_count), msg);
    } catch (...) {
      return from_exception(msg);
    }
  }
};

template <class T>
constexpr auto set_params_entry() {
  using Fn = int (*)(void*, const double*, std::size_t, char*, std::size_t);
  if constexpr (has_set_params<T>::value) {
    return static_cast<Fn>(&Thunks<T>::set_params);
  } else {
    return static_cast<Fn>(nullptr);
  }
}

template <class T>
const wheg_controller_plugin* make_table(const char* name, const char* description,
                                         const wheg_param_spec* params, std::size_t param_count,
                                         const char* const* state_names, std::size_t state_count) {
  // ABI 1: what the version 1 header built; the host reads nothing past update.
  constexpr bool v1 = WHEG_PLUGIN_ABI_VERSION == 1;
  static const wheg_controller_plugin table{
      v1 ? 1u : WHEG_CONTROLLER_ABI_VERSION,
      static_cast<std::uint32_t>(v1 ? WHEG_CONTROLLER_PLUGIN_V1_SIZE
                                    : sizeof(wheg_controller_plugin)),
      name,
      description,
      params,
      param_count,
      state_names,
      state_count,
      &Thunks<T>::create,
      &Thunks<T>::destroy,
      &Thunks<T>::reset,
      &Thunks<T>::update,
      v1 ? nullptr : set_params_entry<T>()};
  return &table;
}

}  // namespace detail

// The table of controller T. The arrays must be static (they are pointed to, not copied).
template <class T, std::size_t P, std::size_t S>
const wheg_controller_plugin* table(const char* name, const char* description,
                                    const wheg_param_spec (&params)[P],
                                    const char* const (&state_names)[S]) {
  return detail::make_table<T>(name, description, params, P, state_names, S);
}

// The same from std::array (e.g. built by a constexpr function); static, as above.
template <class T, std::size_t P, std::size_t S>
const wheg_controller_plugin* table(const char* name, const char* description,
                                    const std::array<wheg_param_spec, P>& params,
                                    const std::array<const char*, S>& state_names) {
  return detail::make_table<T>(name, description, params.data(), P, state_names.data(), S);
}

// For a controller without parameters.
template <class T, std::size_t S>
const wheg_controller_plugin* table(const char* name, const char* description,
                                    const char* const (&state_names)[S]) {
  return detail::make_table<T>(name, description, nullptr, 0, state_names, S);
}

}  // namespace wheg::plugin

// Defines the plugin's one exported symbol; follow it with the body returning the table.
#define WHEG_CONTROLLER_ENTRY() \
  extern "C" WHEG_PLUGIN_EXPORT const wheg_controller_plugin* wheg_controller_plugin_entry(void)
