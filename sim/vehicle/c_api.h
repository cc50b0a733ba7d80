#ifndef CABSIM_VEHICLE_C_API_H
#define CABSIM_VEHICLE_C_API_H
/*
 * The cabsim vehicle model for outside tools (hardware in the loop, co-simulation, MATLAB/Python
 * through a foreign-function interface): libcabsim_vehicle_c.so drives one vehicle on one ground,
 * stepped by the caller, with the same physics set-up as `cabsim maneuver` (the game manager's
 * 1 ms physics tick, the Bullet world, the vehicle and its tyres). Pure C, no C++ types.
 *
 * Units: SI throughout (m, s, m/s, rad, rad/s, N, m/s^2); angles in radians; engine speed in rpm
 * (the one exception, as on a dashboard). World frame: x east, y north, z up. Vehicle frame (ISO
 * 8855): x forward, y left, z up; attitude R = Rz(yaw) Ry(pitch) Rx(roll), so pitch is positive
 * nose down and yaw is measured from east (world x) towards north.
 *
 * Every function returns an int status: CABSIM_OK (0) or a negative CABSIM_ERR_* code. After a
 * failure, cabsim_last_error() gives the reason in words (the file, line, key and the allowed
 * range where the input was at fault). Nothing throws across this boundary.
 *
 * Life cycle (the HWIL DLL sequence: initial point and angles, init, sample time, step, release):
 *   create -> set_initial_* (optional) -> init -> [set_sample_time] -> { set_input, step,
 *   get_state / get_signal } ... -> release.
 * The initial conditions are read by init; init may be called again to start over from them.
 * The sample time (default 0.01 s) may be changed at any time.
 *
 * Usage:
 *
 *   #include "sim/vehicle/c_api.h"
 *
 *   cabsim_vehicle* v = NULL;
 *   if (cabsim_vehicle_create_flat("content/vehicles/light_utility_4x4.toml", NULL, "asphalt_dry", &v) != CABSIM_OK) {
 *     char why[512];
 *     cabsim_last_error(why, sizeof why);
 *     fprintf(stderr, "%s\n", why);
 *     return 1;
 *   }
 *   cabsim_vehicle_set_initial_position_on_ground(v, 0.0, 0.0);
 *   cabsim_vehicle_set_initial_angles(v, 0.0, 0.0, 0.0);
 *   cabsim_vehicle_init(v);
 *   cabsim_vehicle_set_sample_time(v, 0.005);               // 5 physics ticks per step
 *   cabsim_driver_input in;
 *   cabsim_driver_input_default(&in);                        // engine on, gear 1, pedals up
 *   in.throttle = 0.5;
 *   cabsim_vehicle_set_input(v, &in);
 *   cabsim_vehicle_state s;
 *   for (int k = 0; k < 1000; ++k) {                         // 5 s
 *     if (cabsim_vehicle_step(v) != CABSIM_OK) break;        // physics failed: see last error
 *     cabsim_vehicle_get_state(v, &s);
 *   }
 *   double torque;
 *   cabsim_vehicle_get_signal(v, "engine/torque_nm", &torque);  // any signal of CONTRACT
 *   cabsim_vehicle_release(v);
 *
 * Relative paths are tried from the working directory first, then from the source tree the
 * library was built from (as the cabsim program does). One handle must be used by one thread at
 * a time; separate handles are independent.
 */
#include <stddef.h>

#if defined(CABSIM_BUILDING_C_API)
#define CABSIM_API __attribute__((visibility("default")))
#else
#define CABSIM_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

#define CABSIM_C_API_VERSION 1

/* Status codes. */
#define CABSIM_OK 0
#define CABSIM_ERR_NULL_POINTER (-1)     /* a required pointer argument was NULL */
#define CABSIM_ERR_INVALID_ARGUMENT (-2) /* NaN, infinite or out of the documented range */
#define CABSIM_ERR_INPUT_FILE (-3)       /* a vehicle, terrain or surface file is missing or wrong */
#define CABSIM_ERR_STATE (-4)            /* called out of order (e.g. step before init) */
#define CABSIM_ERR_UNKNOWN_SIGNAL (-5)   /* no signal of that name */
#define CABSIM_ERR_PHYSICS (-6)          /* the physics diverged; init again to restart */
#define CABSIM_ERR_INTERNAL (-7)         /* anything else (out of memory, a bug) */

/* Driver buttons: the bits of CONTRACT's $CABIN <buttons> field. */
#define CABSIM_BUTTON_HANDBRAKE (1u << 0)
#define CABSIM_BUTTON_IGNITION (1u << 1)
#define CABSIM_BUTTON_STARTER (1u << 2)
#define CABSIM_BUTTON_HORN (1u << 3)
#define CABSIM_BUTTON_INDICATOR_LEFT (1u << 4)
#define CABSIM_BUTTON_INDICATOR_RIGHT (1u << 5)
#define CABSIM_BUTTON_HEADLIGHTS (1u << 6)
#define CABSIM_BUTTON_DIFFERENTIAL_LOCK (1u << 7)
#define CABSIM_BUTTON_LOW_RANGE (1u << 8)
#define CABSIM_BUTTON_EMERGENCY_STOP (1u << 9)
#define CABSIM_BUTTONS_ALL 0x03FFu

#define CABSIM_MAX_WHEELS 8
#define CABSIM_PHYSICS_TICK_S 0.001 /* the sample time is a whole multiple of this */

typedef struct cabsim_vehicle cabsim_vehicle; /* opaque handle */

/* What the driver does. Out-of-range or NaN values are refused, not clamped. */
typedef struct cabsim_driver_input {
  double steer;     /* -1..1, positive turns left (full lock at +-1) */
  double throttle;  /* 0..1 */
  double brake;     /* 0..1 service brake pedal */
  double clutch;    /* 0..1, 1 = pedal fully down (disengaged); manual gearboxes only */
  int gear;         /* -1 reverse, 0 neutral, 1..9 forward (an automatic: 1 = drive) */
  unsigned buttons; /* CABSIM_BUTTON_* bits */
} cabsim_driver_input;

typedef struct cabsim_wheel_state {
  double omega_rad_s;    /* spin, positive rolling forward */
  double slip_ratio;     /* longitudinal slip, -1 (locked) .. positive (spinning) */
  double slip_angle_rad; /* tyre slip angle */
  double fz_n;           /* vertical tyre load */
  double sinkage_m;      /* tyre bottom below the undisturbed soil surface (0 on hard ground) */
} cabsim_wheel_state;

typedef struct cabsim_vehicle_state {
  double time_s;                  /* simulation time since init */
  double position_m[3];           /* CG in the world frame */
  double roll_rad, pitch_rad, yaw_rad;
  double velocity_mps[3];         /* CG velocity in the vehicle frame (forward, left, up) */
  double angular_rate_rad_s[3];   /* p, q, r in the vehicle frame */
  double specific_force_mps2[3];  /* at the CG, vehicle frame (at rest: 0, 0, +9.81) */
  double speed_mps;               /* forward speed */
  double engine_rpm;
  int gear;                       /* engaged gear: -1 reverse, 0 neutral, 1.. forward */
  int engine_running;             /* 0 or 1 */
  int physics_ok;                 /* 0 once the physics has diverged */
  int wheel_count;                /* 4..8; wheels[] beyond it are zero */
  cabsim_wheel_state wheels[CABSIM_MAX_WHEELS]; /* 0 front left, 1 front right, 2 next axle left ... */
} cabsim_vehicle_state;

/* Copies the message of this thread's most recent failed call (NUL-terminated, truncated to
 * buffer_size) into buffer; "" if none failed yet. */
CABSIM_API int cabsim_last_error(char* buffer, size_t buffer_size);

/* Fills *input with the resting driver: pedals up, steer 0, gear 1, ignition on. */
CABSIM_API int cabsim_driver_input_default(cabsim_driver_input* input);

/* A vehicle file (TOML, content/vehicles/) on a flat plane 5 km square, centred on the origin,
 * of one surface (a name in the surface table, e.g. "asphalt_dry", "gravel", "mud"). surfaces_toml
 * NULL means content/surfaces.toml. On success *out is the new handle. */
CABSIM_API int cabsim_vehicle_create_flat(const char* vehicle_toml, const char* surfaces_toml, const char* surface_name,
                                          cabsim_vehicle** out);
/* A vehicle file on a terrain file (e.g. content/terrains/training_ground.toml). */
CABSIM_API int cabsim_vehicle_create_terrain(const char* vehicle_toml, const char* terrain_toml, const char* surfaces_toml,
                                             cabsim_vehicle** out);

/* The initial point of the CG. Default: (0, 0) on the ground. "On the ground" puts the CG at the
 * vehicle's ride height above the ground at (x, y), resting on its springs; an explicit z must be
 * above the ground there (the vehicle falls onto it). The point must lie on the ground's grid. */
CABSIM_API int cabsim_vehicle_set_initial_position(cabsim_vehicle* vehicle, double x_m, double y_m, double z_m);
CABSIM_API int cabsim_vehicle_set_initial_position_on_ground(cabsim_vehicle* vehicle, double x_m, double y_m);
/* Initial attitude; roll and pitch within +-1.2 rad (about 70 degrees). Default 0, 0, 0. */
CABSIM_API int cabsim_vehicle_set_initial_angles(cabsim_vehicle* vehicle, double roll_rad, double pitch_rad,
                                                 double yaw_rad);
/* Initial forward speed, 0..100 m/s; the wheels start rolling with it. Default 0. */
CABSIM_API int cabsim_vehicle_set_initial_speed(cabsim_vehicle* vehicle, double speed_mps);

/* Builds the physics world and the vehicle at the initial conditions (time 0). Again: starts over. */
CABSIM_API int cabsim_vehicle_init(cabsim_vehicle* vehicle);

/* The time one cabsim_vehicle_step advances: a whole multiple of the 1 ms physics tick, from
 * 0.001 to 1 s. Default 0.01 s. */
CABSIM_API int cabsim_vehicle_set_sample_time(cabsim_vehicle* vehicle, double sample_time_s);

/* The driver's input, held until the next call (before or after init). */
CABSIM_API int cabsim_vehicle_set_input(cabsim_vehicle* vehicle, const cabsim_driver_input* input);

/* Advances one sample time. CABSIM_ERR_PHYSICS if the physics diverged (then every later step
 * fails the same way until init). */
CABSIM_API int cabsim_vehicle_step(cabsim_vehicle* vehicle);

/* The state at the end of the last step; CABSIM_ERR_STATE before the first step after init
 * (the vehicle publishes its state as it steps). */
CABSIM_API int cabsim_vehicle_get_state(const cabsim_vehicle* vehicle, cabsim_vehicle_state* state);

/* Any named signal (CONTRACT's signal names: "engine/torque_nm", "wheel/0/fx", "brakes/abs_active"
 * ...), as a double. CABSIM_ERR_UNKNOWN_SIGNAL if there is none of that name (the message names
 * the nearest one). */
CABSIM_API int cabsim_vehicle_get_signal(const cabsim_vehicle* vehicle, const char* name, double* value);

/* Frees the handle and everything it holds. NULL is allowed and does nothing. */
CABSIM_API int cabsim_vehicle_release(cabsim_vehicle* vehicle);

#ifdef __cplusplus
}
#endif

#endif /* CABSIM_VEHICLE_C_API_H */
