#pragma once
// `cabsim tyre eval FILE.tir --cases IN.csv --out OUT.csv` (CONTRACT "Tyre evaluation"): the
// steady-state forces and moments of a Magic Formula file for each row of a table of operating
// points, for engineers who look at a tyre on its own.
#include <filesystem>
#include <string>

namespace cabsim::vehicle {

// Reads the cases (columns fz, kappa, alpha, gamma, phit, vx and optionally pressure: N, -, rad,
// rad, 1/m, m/s, Pa; ISO-W axes) and returns the output table as CSV text: the input columns but
// fz, then fx, fy, fz, mx, my, mz (N, N m). Every bad cell is an InputError at FILE:LINE:COL.
std::string evaluate_tyre_cases(const std::filesystem::path& tir_file, const std::filesystem::path& cases);

}  // namespace cabsim::vehicle
