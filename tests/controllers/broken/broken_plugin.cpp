// One source, several broken plugins: each build defines one BROKEN_* macro (see
// tests/controllers/CMakeLists.txt). They must be refused at load or stopped at run time.

#include <cmath>
#include <stdexcept>

// A plugin as the ABI 1 header built it: its table ends before set_params.
#if defined(BROKEN_V1_HOLD)
#define WHEG_PLUGIN_ABI_VERSION 1
#endif
#include <wheg/controller_plugin.hpp>

namespace {

// Unused by the no_entry case, which clang warns about.
[[maybe_unused]] const wheg_param_spec kParams[] = {
#if defined(BROKEN_BAD_DEFAULT)
    {"gain", "1/s", "default outside its own range", 50.0, 0.0, 10.0},
#else
    {"gain", "1/s", "a gain", 1.0, 0.0, 10.0},
#endif
};
[[maybe_unused]] const char* const kStates[] = {"tick", "gain"};

class Broken final : public wheg::plugin::ControllerBase {
 public:
  Broken(const wheg_robot_facts&, wheg::plugin::Params p) : gain_(p[0]) {
#if defined(BROKEN_PICKY)
    if (gain_ > 8.0) throw wheg::plugin::PluginError(WHEG_ERR_BAD_PARAMETER, "gain above 8");
#endif
  }
#if defined(BROKEN_PICKY) || defined(BROKEN_V1_HOLD)
  // Live parameters; refuses a gain above 5 (inside the schema's range) and keeps the old.
  int set_params(wheg::plugin::Params p, wheg::plugin::Message& msg) {
    if (p[0] > 5.0) return msg.fail(WHEG_ERR_BAD_PARAMETER, "gain %g above 5 while running", p[0]);
    gain_ = p[0];
    return WHEG_OK;
  }
#endif
  int reset(std::uint64_t, const wheg_controller_input&, wheg::plugin::Message&) override {
    ticks_ = 0;
    return WHEG_OK;
  }
  int update(const wheg_controller_input& in, wheg_controller_output& out,
             wheg::plugin::Message&) override {
    ++ticks_;
    for (int i = 0; i < WHEG_HUB_COUNT; ++i) {
      out.pos_rad[i] = in.hub_pos_rad[i];
      out.vel_rad_s[i] = 0.0;
    }
    if (out.state_count > 0) out.state[0] = ticks_;
    if (out.state_count > 1) out.state[1] = gain_;
#if defined(BROKEN_NAN_OUTPUT)
    if (ticks_ >= 3) out.pos_rad[3] = std::nan("");
#endif
#if defined(BROKEN_WRAPPED_THROW)
    if (ticks_ >= 3) throw std::runtime_error("wrapped plugin blew up");
#endif
    return WHEG_OK;
  }

 private:
  int ticks_ = 0;
  double gain_ = 0.0;
};

#if defined(BROKEN_RAW_THROW)
// A plugin written without the wrapper whose update lets an exception cross the C boundary.
int raw_create(const wheg_robot_facts*, const double*, size_t, void** instance, char*, size_t) {
  static int dummy = 0;
  *instance = &dummy;
  return WHEG_OK;
}
void raw_destroy(void*) {}
int raw_reset(void*, uint64_t, const wheg_controller_input*, char*, size_t) {
  return WHEG_OK;
}
int raw_update(void*, const wheg_controller_input*, wheg_controller_output*, char*, size_t) {
  throw std::runtime_error("raw plugin blew up");
}
#endif

}  // namespace

#if !defined(BROKEN_NO_ENTRY)
WHEG_CONTROLLER_ENTRY() {
#if defined(BROKEN_RAW_THROW)
  static const wheg_controller_plugin table{WHEG_CONTROLLER_ABI_VERSION,
                                            sizeof(wheg_controller_plugin),
                                            "raw_throw",
                                            "update throws through the C boundary",
                                            kParams,
                                            1,
                                            kStates,
                                            1,
                                            &raw_create,
                                            &raw_destroy,
                                            &raw_reset,
                                            &raw_update,
                                            nullptr};
  return &table;
#elif defined(BROKEN_WRONG_ABI)
  static wheg_controller_plugin table =
      *wheg::plugin::table<Broken>("wrong_abi", "claims the next ABI", kParams, kStates);
  table.abi_version = WHEG_CONTROLLER_ABI_VERSION + 1;
  return &table;
#elif defined(BROKEN_SHORT_TABLE)
  // Says ABI 2 but is only as long as a version 1 table.
  static wheg_controller_plugin table =
      *wheg::plugin::table<Broken>("short_table", "ABI 2, v1 size", kParams, kStates);
  table.struct_size = WHEG_CONTROLLER_PLUGIN_V1_SIZE;
  return &table;
#elif defined(BROKEN_PICKY)
  return wheg::plugin::table<Broken>("picky", "refuses some gains", kParams, kStates);
#elif defined(BROKEN_V1_HOLD)
  return wheg::plugin::table<Broken>("v1_hold", "holds the hubs, ABI 1", kParams, kStates);
#elif defined(BROKEN_DUPLICATE_NAME)
  return wheg::plugin::table<Broken>("kuramoto", "a second kuramoto", kParams, kStates);
#elif defined(BROKEN_NAN_OUTPUT)
  return wheg::plugin::table<Broken>("nan_output", "NaN target from the third tick", kParams,
                                     kStates);
#elif defined(BROKEN_WRAPPED_THROW)
  return wheg::plugin::table<Broken>("wrapped_throw", "throws from the third tick", kParams,
                                     kStates);
#elif defined(BROKEN_BAD_DEFAULT)
  return wheg::plugin::table<Broken>("bad_default", "parameter default out of range", kParams,
                                     kStates);
#else
  return wheg::plugin::table<Broken>("hold", "holds the measured hubs", kParams, kStates);
#endif
}
#else
extern "C" WHEG_PLUGIN_EXPORT int not_a_controller(void) {
  return 42;
}
#endif
