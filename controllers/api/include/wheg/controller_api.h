/* wheg controller plugin ABI, version 2 (the host still loads version 1 plugins).
 *
 * A controller plugin is a shared library that exports one C function,
 *
 *     const wheg_controller_plugin* wheg_controller_plugin_entry(void);
 *
 * returning a static table: ABI version, name, parameter schema, state names for
 * telemetry, and the create / destroy / reset / update functions (and, from version 2, an
 * optional set_params). The host (wheg's controller_host library) checks the version
 * before it reads anything else.
 *
 * Versions: the version 1 table is a prefix of the version 2 table, so a plugin built
 * against either header loads. The host reads set_params only from a table that says
 * abi_version 2 and is long enough to hold it; a version 1 plugin's parameters change by
 * creating a new instance (which resets its state).
 *
 * Rules for both sides:
 *  - Plain C: no exception, no C++ type and no ownership crosses this boundary. A function
 *    that can fail returns a wheg_status code and writes one line of text into the
 *    caller's message buffer (always NUL-terminated, truncated if needed).
 *  - Units are SI and in the field names. Hub order: hub 2i is the outer hub of wheel i
 *    (phi_O), hub 2i+1 the inner hub or planet carrier (phi_I); the hub offset is
 *    e = phi_I - phi_O. Wheel order: 0 front-left, 1 front-right, 2 rear-left,
 *    3 rear-right (left = even). A positive hub angle rolls the robot forward on every
 *    wheel; mirroring of the right-hand motors happens in the host's gearing, not here.
 *  - update() runs on the control thread once per tick: it must not allocate, block or
 *    throw. The host treats an error code, an escaped exception or a non-finite output as
 *    a fault and stops the robot.
 *
 * See docs/controllers.md for the full description and an example.
 */
#ifndef WHEG_CONTROLLER_API_H
#define WHEG_CONTROLLER_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define WHEG_CONTROLLER_ABI_VERSION 2u
/* The oldest ABI version the host still loads. */
#define WHEG_CONTROLLER_ABI_VERSION_MIN 1u
#define WHEG_CONTROLLER_ENTRY_NAME "wheg_controller_plugin_entry"
#define WHEG_WHEEL_COUNT 4
#define WHEG_HUB_COUNT 8

#if defined(_WIN32)
#define WHEG_PLUGIN_EXPORT __declspec(dllexport)
#else
#define WHEG_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

/* Return codes. */
typedef enum wheg_status {
  WHEG_OK = 0,
  WHEG_ERR_BAD_PARAMETER = 1, /* a parameter value the plugin cannot use */
  WHEG_ERR_BAD_COMMAND = 2,   /* the operator's command is refused (h out of range, ...) */
  WHEG_ERR_BAD_ROBOT = 3,     /* the robot facts do not suit this controller */
  WHEG_ERR_BAD_INPUT = 4,     /* dt or measured state unusable */
  WHEG_ERR_NO_MEMORY = 5,
  WHEG_ERR_INTERNAL = 6 /* anything else, e.g. an exception caught by the C++ wrapper */
} wheg_status;

typedef enum wheg_wheel_mode {
  WHEG_MODE_ROLLING = 0, /* arcs collapsed, round wheel */
  WHEG_MODE_LEGGED = 1   /* arcs extended, extension modulated once per step */
} wheg_wheel_mode;

/* One entry of the parameter schema. The host refuses values outside [min, max]. */
typedef struct wheg_param_spec {
  const char* name; /* identifier, unique within the plugin */
  const char* unit; /* "1/s", "rad", "" for dimensionless */
  const char* description;
  double default_value;
  double min_value;
  double max_value;
} wheg_param_spec;

/* Extension targets of one wheel for a wheel-centre height h (Section III-B). */
typedef struct wheg_extension {
  /* X: hub offset when the tip in contact is at a stance end (maximum extension). */
  double offset_max_extension_rad;
  /* Hub offset when a tip is straight below the wheel centre (minimum extension). */
  double offset_below_rad;
  /* R = X - offset_below. Its sign depends on the linkage branch: use it as given. */
  double amplitude_rad;
  /* Outer hub angle, in [0, 2 pi / n_arcs), at which a tip is straight below the centre
   * with the offset at offset_below_rad. Controllers align their extension to it. */
  double outer_below_rad;
} wheg_extension;

/* Kinematics callback provided by the host: fills `out` for wheel `wheel` (0..3) and
 * height h_m. Returns WHEG_OK, or WHEG_ERR_BAD_COMMAND with the valid height range in
 * `message`. Does not allocate on success; cheap enough to call when h changes. */
typedef int (*wheg_extension_fn)(void* context, int wheel, double h_m, wheg_extension* out,
                                 char* message, size_t message_size);

/* What the host tells a plugin about the robot. Valid for the lifetime of the instance. */
typedef struct wheg_robot_facts {
  uint32_t struct_size; /* sizeof(wheg_robot_facts) as the host compiled it */
  int32_t n_arcs[WHEG_WHEEL_COUNT];
  double half_track_m; /* L1: half the distance between left and right wheel centres */
  double wheel_base_m; /* front to rear wheel centres */
  double tip_radius_m[WHEG_WHEEL_COUNT];
  /* Heights every wheel accepts (the intersection of their ranges). */
  double height_min_m;
  double height_max_m;
  /* Hub offset with the arcs collapsed onto the rim (rolling mode). */
  double rolling_offset_rad[WHEG_WHEEL_COUNT];
  /* Effective rolling radius of the collapsed wheel. */
  double rolling_radius_m[WHEG_WHEEL_COUNT];
  void* extension_context;
  wheg_extension_fn extension_for_height;
} wheg_robot_facts;

/* Inputs of one tick (and of reset, where the command fields are the defaults). */
typedef struct wheg_controller_input {
  double t_s;
  double dt_s;
  /* Operator command. */
  double v_m_s;   /* forward speed */
  double w_rad_s; /* yaw rate, counter-clockwise positive */
  double h_m;     /* wheel-centre height */
  int32_t mode;   /* wheg_wheel_mode */
  /* Measured hubs, in hub order. */
  double hub_pos_rad[WHEG_HUB_COUNT];
  double hub_vel_rad_s[WHEG_HUB_COUNT];
  /* Body pose, valid only when has_body_pose != 0. */
  int32_t has_body_pose;
  double p_world_body_m[3];
  double q_world_body[4]; /* w, x, y, z */
} wheg_controller_input;

/* Outputs of one tick. `state` points to host memory of state_count doubles, in the order
 * of the table's state_names. */
typedef struct wheg_controller_output {
  double pos_rad[WHEG_HUB_COUNT];
  double vel_rad_s[WHEG_HUB_COUNT];
  double* state;
  size_t state_count;
} wheg_controller_output;

typedef struct wheg_controller_plugin {
  /* Read first; nothing below is touched unless it is between WHEG_CONTROLLER_ABI_VERSION_MIN
   * and WHEG_CONTROLLER_ABI_VERSION. */
  uint32_t abi_version;
  /* sizeof(wheg_controller_plugin) as the plugin compiled it (WHEG_CONTROLLER_PLUGIN_V1_SIZE
   * for a version 1 table) */
  uint32_t struct_size;
  const char* name; /* unique among loaded plugins: [a-z0-9_-]+ */
  const char* description;
  const wheg_param_spec* params;
  size_t param_count;
  const char* const* state_names; /* e.g. "phase_0_rad"; see docs/controllers.md */
  size_t state_count;

  /* `params` holds param_count values in schema order, already range-checked by the
   * host. `robot` outlives the instance. On success *instance is set. */
  int (*create)(const wheg_robot_facts* robot, const double* params, size_t param_count,
                void** instance, char* message, size_t message_size);
  void (*destroy)(void* instance);
  /* Back to the initial state. `seed` draws the random initial phases; `state` holds the
   * measured hubs so that the first targets can start where the hubs are. */
  int (*reset)(void* instance, uint64_t seed, const wheg_controller_input* state, char* message,
               size_t message_size);
  int (*update)(void* instance, const wheg_controller_input* input, wheg_controller_output* output,
                char* message, size_t message_size);

  /* ---- ABI version 2; a version 1 table ends here. ---- */

  /* Optional (NULL: parameters change only by creating a new instance). Changes the
   * parameter values of a live instance and keeps its state (oscillator phases, filters):
   * the next update carries on from where the last one ended, with the new values.
   * `params` holds param_count values in schema order, already range-checked by the host.
   * Returns WHEG_OK, or WHEG_ERR_BAD_PARAMETER with the reason in `message` for a
   * combination the plugin cannot use; on any error the instance must keep its previous
   * values. Called on the control thread between two updates (never during one). */
  int (*set_params)(void* instance, const double* params, size_t param_count, char* message,
                    size_t message_size);
} wheg_controller_plugin;

/* struct_size of a version 1 table: everything before set_params. */
#define WHEG_CONTROLLER_PLUGIN_V1_SIZE offsetof(wheg_controller_plugin, set_params)

typedef const wheg_controller_plugin* (*wheg_controller_entry_fn)(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* WHEG_CONTROLLER_API_H */
