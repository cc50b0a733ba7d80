#pragma once
// The motion room's figure in `cabsim bench` (CONTRACT): CPU time of one washout and inverse
// kinematics step of the shipped platform and tuning, in microseconds.
namespace cabsim::motion {
double washout_step_us();
}
