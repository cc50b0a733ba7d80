#pragma once
// Physical constants, each once.
namespace cabsim {

// Gravity in the vehicle model, m/s²: the physics world's, the static loads', the specific force
// the vehicle publishes (9.81 up at rest). 9.81 rather than the standard 9.80665: the vehicle was
// tuned with it and every shipped session's log was made with it (the standard value changes
// them all).
inline constexpr double gravity_mps2 = 9.81;

// Standard gravity (CGPM), m/s²: the washout's one g (the specific force at rest it removes, the
// tilt coordination's atan(f / g)). Not gravity_mps2: the washout was tuned and the motion
// platform's shipped logs were made with the standard value (tests/data/golden/motion-default
// departs at its first row with 9.81).
inline constexpr double standard_gravity_mps2 = 9.80665;

// Air density at sea level, 15 °C (ISA), kg/m³: aerodynamic drag.
inline constexpr double air_density_kg_per_m3 = 1.225;

}  // namespace cabsim
