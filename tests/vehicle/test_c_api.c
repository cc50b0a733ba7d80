/* The C API (sim/vehicle/c_api.h) from plain C11, linked only to libcabsim_vehicle_c.so: the
 * light utility 4x4 driven on flat asphalt (accelerate, brake to rest), a restart by init, a
 * vehicle on the training ground, and the refusals (missing file, bad sample time, NaN input,
 * unknown signal, calls out of order). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim/vehicle/c_api.h"

static int failures = 0;

#define CHECK(cond)                                                   \
  do {                                                                \
    if (!(cond)) {                                                    \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                     \
    }                                                                 \
  } while (0)

#define CONTENT(path) CABSIM_SOURCE_DIR "/" path

static const char* error_text(void) {
  static char text[1024];
  if (cabsim_last_error(text, sizeof text) != CABSIM_OK) text[0] = '\0';
  return text;
}

/* idle_rpm of content/vehicles/light_utility_4x4.toml [engine]. */
static const double kIdleRpm = 800.0;

static void run_seconds(cabsim_vehicle* v, double seconds, double sample_s) {
  const int steps = (int)lround(seconds / sample_s);
  for (int k = 0; k < steps; ++k) {
    const int rc = cabsim_vehicle_step(v);
    if (rc != CABSIM_OK) {
      fprintf(stderr, "step failed (%d): %s\n", rc, error_text());
      ++failures;
      return;
    }
  }
}

static void test_refusals_before_a_vehicle(void) {
  cabsim_vehicle* v = (cabsim_vehicle*)&v; /* must be set to NULL on failure */
  int rc = cabsim_vehicle_create_flat(CONTENT("content/vehicles/no_such_vehicle.toml"), NULL, "asphalt_dry", &v);
  CHECK(rc == CABSIM_ERR_INPUT_FILE);
  CHECK(v == NULL);
  CHECK(strstr(error_text(), "no_such_vehicle.toml") != NULL);

  rc = cabsim_vehicle_create_flat(CONTENT("content/vehicles/light_utility_4x4.toml"), NULL, "asphalt_dyr", &v);
  CHECK(rc == CABSIM_ERR_INVALID_ARGUMENT);
  CHECK(strstr(error_text(), "asphalt_dry") != NULL); /* names the nearest surface */

  CHECK(cabsim_vehicle_create_flat(NULL, NULL, "asphalt_dry", &v) == CABSIM_ERR_NULL_POINTER);
  CHECK(strlen(error_text()) > 0);
  CHECK(cabsim_vehicle_create_flat(CONTENT("content/vehicles/light_utility_4x4.toml"), NULL, "asphalt_dry", NULL) ==
        CABSIM_ERR_NULL_POINTER);
  CHECK(cabsim_vehicle_step(NULL) == CABSIM_ERR_NULL_POINTER);
  CHECK(cabsim_vehicle_release(NULL) == CABSIM_OK);
}

static void test_drive_on_flat_asphalt(void) {
  cabsim_vehicle* v = NULL;
  int rc = cabsim_vehicle_create_flat(CONTENT("content/vehicles/light_utility_4x4.toml"),
                                      CONTENT("content/surfaces.toml"), "asphalt_dry", &v);
  CHECK(rc == CABSIM_OK);
  if (rc != CABSIM_OK) {
    fprintf(stderr, "create failed: %s\n", error_text());
    return;
  }
  CHECK(cabsim_vehicle_step(v) == CABSIM_ERR_STATE); /* before init */
  CHECK(strstr(error_text(), "cabsim_vehicle_init") != NULL);

  CHECK(cabsim_vehicle_set_initial_position_on_ground(v, -2000.0, 10.0) == CABSIM_OK);
  CHECK(cabsim_vehicle_set_initial_angles(v, 0.0, 0.0, 0.0) == CABSIM_OK);
  CHECK(cabsim_vehicle_set_initial_angles(v, NAN, 0.0, 0.0) == CABSIM_ERR_INVALID_ARGUMENT);
  CHECK(cabsim_vehicle_set_initial_speed(v, -1.0) == CABSIM_ERR_INVALID_ARGUMENT);
  CHECK(cabsim_vehicle_init(v) == CABSIM_OK);

  /* The sample time: a whole multiple of the 1 ms tick, or refused naming the allowed value. */
  CHECK(cabsim_vehicle_set_sample_time(v, 0.0025) == CABSIM_ERR_INVALID_ARGUMENT);
  CHECK(strstr(error_text(), "0.001") != NULL);
  CHECK(cabsim_vehicle_set_sample_time(v, 0.0) == CABSIM_ERR_INVALID_ARGUMENT);
  CHECK(cabsim_vehicle_set_sample_time(v, NAN) == CABSIM_ERR_INVALID_ARGUMENT);
  const double sample_s = 0.005;
  CHECK(cabsim_vehicle_set_sample_time(v, sample_s) == CABSIM_OK);

  cabsim_vehicle_state s;
  CHECK(cabsim_vehicle_get_state(v, &s) == CABSIM_ERR_STATE); /* nothing published before a step */

  cabsim_driver_input in;
  CHECK(cabsim_driver_input_default(&in) == CABSIM_OK);
  CHECK(in.gear == 1 && (in.buttons & CABSIM_BUTTON_IGNITION));
  in.brake = 1.0;
  CHECK(cabsim_vehicle_set_input(v, &in) == CABSIM_OK);
  run_seconds(v, 1.0, sample_s); /* settle on the springs, engine idling, in drive */
  CHECK(cabsim_vehicle_get_state(v, &s) == CABSIM_OK);
  CHECK(fabs(s.time_s - 1.0) < 1e-9);
  CHECK(s.wheel_count == 4);
  CHECK(fabs(s.speed_mps) < 0.05);
  CHECK(fabs(s.specific_force_mps2[2] - 9.81) < 0.3); /* at rest the CG feels 1 g up */
  CHECK(s.physics_ok == 1 && s.engine_running == 1);
  for (int i = 0; i < 4; ++i) CHECK(s.wheels[i].fz_n > 1000.0);
  CHECK(s.wheels[4].fz_n == 0.0); /* beyond the wheel count: zero */
  const double x0 = s.position_m[0];
  CHECK(fabs(x0 - (-2000.0)) < 0.5 && fabs(s.position_m[1] - 10.0) < 0.5);

  /* Refused inputs leave the held input as it was. */
  cabsim_driver_input bad = in;
  bad.throttle = NAN;
  CHECK(cabsim_vehicle_set_input(v, &bad) == CABSIM_ERR_INVALID_ARGUMENT);
  CHECK(strstr(error_text(), "throttle") != NULL);
  bad = in;
  bad.steer = 1.5;
  CHECK(cabsim_vehicle_set_input(v, &bad) == CABSIM_ERR_INVALID_ARGUMENT);
  bad = in;
  bad.buttons = 1u << 12;
  CHECK(cabsim_vehicle_set_input(v, &bad) == CABSIM_ERR_INVALID_ARGUMENT);

  /* Full throttle for 5 s: forward along +x (yaw 0), engine above idle. */
  in.brake = 0.0;
  in.throttle = 1.0;
  CHECK(cabsim_vehicle_set_input(v, &in) == CABSIM_OK);
  run_seconds(v, 5.0, sample_s);
  CHECK(cabsim_vehicle_get_state(v, &s) == CABSIM_OK);
  printf("after 5 s of throttle: x - x0 = %.2f m, speed %.2f m/s, rpm %.0f, gear %d\n", s.position_m[0] - x0,
         s.speed_mps, s.engine_rpm, s.gear);
  CHECK(s.position_m[0] > x0 + 5.0);
  CHECK(s.speed_mps > 3.0);
  CHECK(s.engine_rpm > kIdleRpm);
  CHECK(s.gear >= 1);
  CHECK(fabs(s.velocity_mps[0] - s.speed_mps) < 0.05); /* vehicle frame: forward */
  CHECK(fabs(s.velocity_mps[1]) < 0.2);
  CHECK(s.specific_force_mps2[0] > 0.3); /* still accelerating */
  CHECK(s.wheels[0].omega_rad_s > 0.0);

  double rpm = 0.0;
  CHECK(cabsim_vehicle_get_signal(v, "engine/rpm", &rpm) == CABSIM_OK);
  CHECK(rpm == s.engine_rpm);
  double value = 12345.0;
  CHECK(cabsim_vehicle_get_signal(v, "engine/rpmm", &value) == CABSIM_ERR_UNKNOWN_SIGNAL);
  CHECK(value == 12345.0);
  CHECK(strstr(error_text(), "engine/rpmm") != NULL);
  CHECK(cabsim_vehicle_get_signal(v, NULL, &value) == CABSIM_ERR_NULL_POINTER);

  /* Brake to rest. */
  const double x_braking = s.position_m[0];
  in.throttle = 0.0;
  in.brake = 1.0;
  CHECK(cabsim_vehicle_set_input(v, &in) == CABSIM_OK);
  run_seconds(v, 6.0, sample_s);
  CHECK(cabsim_vehicle_get_state(v, &s) == CABSIM_OK);
  printf("after 6 s of braking: %.2f m further, speed %.3f m/s\n", s.position_m[0] - x_braking, s.speed_mps);
  CHECK(fabs(s.speed_mps) < 0.05);
  CHECK(s.position_m[0] > x_braking);
  CHECK(s.physics_ok == 1);

  /* init again starts over from the initial conditions, at time 0: now heading 1 rad north of
   * east at 10 m/s, coasting. The velocity in the vehicle frame stays forward. */
  CHECK(cabsim_vehicle_set_initial_speed(v, 10.0) == CABSIM_OK);
  CHECK(cabsim_vehicle_set_initial_angles(v, 0.0, 0.0, 1.0) == CABSIM_OK);
  in.brake = 0.0;
  CHECK(cabsim_vehicle_set_input(v, &in) == CABSIM_OK);
  CHECK(cabsim_vehicle_init(v) == CABSIM_OK);
  CHECK(cabsim_vehicle_step(v) == CABSIM_OK);
  CHECK(cabsim_vehicle_get_state(v, &s) == CABSIM_OK);
  CHECK(fabs(s.time_s - sample_s) < 1e-9);
  CHECK(fabs(s.position_m[0] - (-2000.0)) < 0.2);
  CHECK(fabs(s.speed_mps - 10.0) < 0.5);
  run_seconds(v, 1.0, sample_s);
  CHECK(cabsim_vehicle_get_state(v, &s) == CABSIM_OK);
  CHECK(fabs(s.yaw_rad - 1.0) < 0.02);
  CHECK(fabs(s.velocity_mps[0] - s.speed_mps) < 0.05 && s.speed_mps > 8.0);
  CHECK(fabs(s.velocity_mps[1]) < 0.2 && fabs(s.velocity_mps[2]) < 0.2);
  /* about 9 to 10 m along the heading */
  const double along = (s.position_m[0] + 2000.0) * cos(1.0) + (s.position_m[1] - 10.0) * sin(1.0);
  const double across = -(s.position_m[0] + 2000.0) * sin(1.0) + (s.position_m[1] - 10.0) * cos(1.0);
  CHECK(along > 8.0 && along < 10.5 && fabs(across) < 0.3);
  CHECK(cabsim_vehicle_set_initial_angles(v, 0.0, 0.0, 0.0) == CABSIM_OK);

  /* An explicit start height: dropped with the CG 0.7 m above its 0.9 m ride height, it lands and settles. */
  CHECK(cabsim_vehicle_set_initial_position(v, -1000.0, 0.0, -1.0) == CABSIM_OK);
  CHECK(cabsim_vehicle_init(v) == CABSIM_ERR_INVALID_ARGUMENT); /* below the ground */
  CHECK(strstr(error_text(), "ground") != NULL);
  CHECK(cabsim_vehicle_set_initial_position(v, 5000.0, 0.0, 2.0) == CABSIM_OK);
  CHECK(cabsim_vehicle_init(v) == CABSIM_ERR_INVALID_ARGUMENT); /* off the 5 km plane */
  CHECK(cabsim_vehicle_set_initial_speed(v, 0.0) == CABSIM_OK);
  CHECK(cabsim_vehicle_set_initial_position(v, -1000.0, 0.0, 1.6) == CABSIM_OK);
  CHECK(cabsim_vehicle_init(v) == CABSIM_OK);
  CHECK(cabsim_vehicle_step(v) == CABSIM_OK);
  CHECK(cabsim_vehicle_get_state(v, &s) == CABSIM_OK);
  CHECK(fabs(s.position_m[2] - 1.6) < 0.01);
  CHECK(s.specific_force_mps2[2] < 2.0); /* falling freely */
  run_seconds(v, 3.0, sample_s);
  CHECK(cabsim_vehicle_get_state(v, &s) == CABSIM_OK);
  CHECK(s.position_m[2] < 1.1);
  CHECK(fabs(s.specific_force_mps2[2] - 9.81) < 0.5);
  CHECK(s.physics_ok == 1);

  CHECK(cabsim_vehicle_release(v) == CABSIM_OK);
}

static void test_on_the_training_ground(void) {
  cabsim_vehicle* v = NULL;
  int rc = cabsim_vehicle_create_terrain(CONTENT("content/vehicles/light_utility_4x4.toml"),
                                         CONTENT("content/terrains/training_ground.toml"), CONTENT("content/surfaces.toml"),
                                         &v);
  CHECK(rc == CABSIM_OK);
  if (rc != CABSIM_OK) {
    fprintf(stderr, "create on the terrain failed: %s\n", error_text());
    return;
  }
  /* On the south straight of the road loop, heading east; off the 512 m map is refused. */
  CHECK(cabsim_vehicle_set_initial_position_on_ground(v, 400.0, 0.0) == CABSIM_OK);
  CHECK(cabsim_vehicle_init(v) == CABSIM_ERR_INVALID_ARGUMENT);
  CHECK(strstr(error_text(), "off the ground") != NULL);
  CHECK(cabsim_vehicle_set_initial_position_on_ground(v, 0.0, -80.0) == CABSIM_OK);
  CHECK(cabsim_vehicle_init(v) == CABSIM_OK);
  cabsim_driver_input in;
  cabsim_driver_input_default(&in);
  in.throttle = 0.5;
  CHECK(cabsim_vehicle_set_input(v, &in) == CABSIM_OK);
  run_seconds(v, 3.0, 0.01);
  cabsim_vehicle_state s;
  CHECK(cabsim_vehicle_get_state(v, &s) == CABSIM_OK);
  printf("training ground: 3 s at half throttle: x %.2f m, speed %.2f m/s\n", s.position_m[0], s.speed_mps);
  CHECK(s.position_m[0] > 1.0 && s.speed_mps > 1.0);
  CHECK(s.physics_ok == 1);
  double fz = 0.0;
  CHECK(cabsim_vehicle_get_signal(v, "wheel/0/fz", &fz) == CABSIM_OK && fz > 1000.0);
  CHECK(cabsim_vehicle_release(v) == CABSIM_OK);
}

int main(void) {
  test_refusals_before_a_vehicle();
  test_drive_on_flat_asphalt();
  test_on_the_training_ground();
  if (failures) {
    fprintf(stderr, "%d check(s) failed\n", failures);
    return 1;
  }
  printf("all C API checks passed\n");
  return 0;
}
