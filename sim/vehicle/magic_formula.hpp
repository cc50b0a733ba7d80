#pragma once
// Pacejka Magic Formula tyre, built from a TeimOrbit .tir file.
//
// Two equation sets (Pacejka, "Tire and Vehicle Dynamics", 3rd ed. 2012, ch. 4; MF-Tyre/MF-Swift
// equation manual; checked against MFeval's published solver):
//   mf52  FITTYP 5 (MF-Tyre 5.x), 6 or 21 (MF 5.2), or no FITTYP with PROPERTY_FILE_FORMAT
//         'PAC2002' / 'MF_05': the PAC2002 equations, camber scaled by LGAX/LGAY/LGAZ.
//   mf61  FITTYP 61, mf62 FITTYP 62: the MF 6.1 equations (gamma* = sin(gamma), inflation pressure
//         terms PPX/PPY/PPZ, camber stiffness PKY6/PKY7, LKYC/LKZC). MF 6.2 changes the vertical
//         and rolling-radius model, not the force and Mz equations used here, so 61 and 62 share
//         them.
// Evaluated: pure Fx0/Fy0 with load sensitivity (dfz), camber and the scaling factors; combined
// slip by the weighting functions Gxa, Gyk and the kappa-induced side force SVyk, or by a friction
// ellipse when the file says FE_METHOD = 'YES' (its combined coefficients are then unused, as in
// MF-Tyre 5.x); Mz = -t*Fy' + Mzr + s*Fx with the equivalent slip angles of combined slip.
// The overturning moment Mx (QSX1..QSX14, PPMX1) and the rolling-resistance moment My (QSY1..QSY8)
// by the MF 6.2 equation manual's forms (the ones TNO's solver and MFeval match; MF 5.2 files use
// the same with their absent terms 0); My changes sign with vx and fades below VXLOW like the
// shifts. The inflation pressure is an input (TyreInput::pressure_pa, the file's INFLPRES when 0)
// for the MF 6.x pressure terms and My's (p/p0)^QSY8. Not evaluated: turn slip, the file's USE_MODE
// switch (always combined, steady state), the KPUMIN/ALPMIN validity ranges (slips are not
// clamped). Loads above FZMAX are evaluated at FZMAX and scaled linearly, so the load polynomials
// are never extrapolated. Mx and My are the tyre's: the wheel does not apply them to the chassis.
//
// Sign conventions are those of tyre.hpp (ISO, as the MF's own): kappa > 0 drives (Fx > 0),
// alpha > 0 gives Fy < 0 and, below the peak, Mz > 0. The wheel passes alpha = atan(vy/|vx|) and
// kappa over |vx|, so reversing needs no sign flip of the forces; the trail and residual torque
// change sign with vx as the MF's sgn(Vcx) factors say.
//
// Friction: mu_scale multiplies LMUX and LMUY (the MF's LMUX*, LMUY*), so the peaks scale with
// it while the slip stiffnesses stay those of the file.
//
// Low speed: below VXLOW (from the file, default 1 m/s) the shifts that make a force at zero slip
// (SHx, SVx, SHy, SVy with the camber thrust, SVyk, the residual torque Dr) fade out with
// 0.5*(1 - cos(pi*|vx|/VXLOW)), as MFeval's smooth low-speed reduction does. At standstill with
// zero slip every output but Mx (whose QSX1 offset stands at rest) is exactly zero; slip still
// gives force (the wheel's relaxed slip holds the vehicle on a slope). No division depends on vx; B factors divide by C*D + eps.
#include <filesystem>
#include <string>

#include "sim/vehicle/tir_file.hpp"
#include "sim/vehicle/tyre.hpp"

namespace cabsim::vehicle {

enum class MfEquations { mf52, mf61, mf62 };

// The coefficients the model uses, by their .tir names. Absent coefficients are 0, absent scaling
// factors 1, as in MFeval and Chrono.
struct MfCoefficients {
  // [MODEL] / [DIMENSION] / [VERTICAL] / ranges / pressure
  double VXLOW = 1.0, LONGVL = 16.7;
  double UNLOADED_RADIUS = 0, FNOMIN = 0, VERTICAL_STIFFNESS = 0;
  double WIDTH = 0.3, RIM_RADIUS = 0;  // optional in a .tir (RIM_RADIUS 0: not given)
  double FZMAX = 0;  // 0: none given
  double INFLPRES = 0, NOMPRES = 0;
  // [OVERTURNING_COEFFICIENTS], [ROLLING_COEFFICIENTS] (absent: 0)
  double QSX1 = 0, QSX2 = 0, QSX3 = 0, QSX4 = 0, QSX5 = 0, QSX6 = 0, QSX7 = 0, QSX8 = 0, QSX9 = 0, QSX10 = 0;
  double QSX11 = 0, QSX12 = 0, QSX13 = 0, QSX14 = 0, PPMX1 = 0;
  double QSY1 = 0, QSY2 = 0, QSY3 = 0, QSY4 = 0, QSY5 = 0, QSY6 = 0, QSY7 = 0, QSY8 = 0;
  double LONGITUDINAL_STIFFNESS = 0, LATERAL_STIFFNESS = 0;
  double PCFX1 = 0, PCFX2 = 0, PCFX3 = 0, PCFY1 = 0, PCFY2 = 0, PCFY3 = 0;
  // [SCALING_COEFFICIENTS]
  double LFZO = 1, LCX = 1, LMUX = 1, LEX = 1, LKX = 1, LHX = 1, LVX = 1, LGAX = 1;
  double LCY = 1, LMUY = 1, LEY = 1, LKY = 1, LHY = 1, LVY = 1, LGAY = 1, LKYC = 1;
  double LTR = 1, LRES = 1, LGAZ = 1, LKZC = 1, LXAL = 1, LYKA = 1, LVYKA = 1, LS = 1;
  double LSGKP = 1, LSGAL = 1, LCZ = 1, LMX = 1, LVMX = 1, LMY = 1;
  // [LONGITUDINAL_COEFFICIENTS]
  double PCX1 = 0, PDX1 = 0, PDX2 = 0, PDX3 = 0, PEX1 = 0, PEX2 = 0, PEX3 = 0, PEX4 = 0;
  double PKX1 = 0, PKX2 = 0, PKX3 = 0, PHX1 = 0, PHX2 = 0, PVX1 = 0, PVX2 = 0;
  double PPX1 = 0, PPX2 = 0, PPX3 = 0, PPX4 = 0;
  double RBX1 = 0, RBX2 = 0, RBX3 = 0, RCX1 = 0, REX1 = 0, REX2 = 0, RHX1 = 0;
  double PTX1 = 0, PTX2 = 0, PTX3 = 0;
  // [LATERAL_COEFFICIENTS]
  double PCY1 = 0, PDY1 = 0, PDY2 = 0, PDY3 = 0, PEY1 = 0, PEY2 = 0, PEY3 = 0, PEY4 = 0, PEY5 = 0;
  double PKY1 = 0, PKY2 = 0, PKY3 = 0, PKY4 = 2, PKY5 = 0, PKY6 = 0, PKY7 = 0;
  double PHY1 = 0, PHY2 = 0, PHY3 = 0, PVY1 = 0, PVY2 = 0, PVY3 = 0, PVY4 = 0;
  double PPY1 = 0, PPY2 = 0, PPY3 = 0, PPY4 = 0, PPY5 = 0;
  double RBY1 = 0, RBY2 = 0, RBY3 = 0, RBY4 = 0, RCY1 = 0, REY1 = 0, REY2 = 0, RHY1 = 0, RHY2 = 0;
  double RVY1 = 0, RVY2 = 0, RVY3 = 0, RVY4 = 0, RVY5 = 0, RVY6 = 0;
  double PTY1 = 0, PTY2 = 0;
  // [ALIGNING_COEFFICIENTS]
  double QBZ1 = 0, QBZ2 = 0, QBZ3 = 0, QBZ4 = 0, QBZ5 = 0, QBZ9 = 0, QBZ10 = 0, QCZ1 = 0;
  double QDZ1 = 0, QDZ2 = 0, QDZ3 = 0, QDZ4 = 0, QDZ6 = 0, QDZ7 = 0, QDZ8 = 0, QDZ9 = 0, QDZ10 = 0, QDZ11 = 0;
  double QEZ1 = 0, QEZ2 = 0, QEZ3 = 0, QEZ4 = 0, QEZ5 = 0, QHZ1 = 0, QHZ2 = 0, QHZ3 = 0, QHZ4 = 0;
  double PPZ1 = 0, PPZ2 = 0, SSZ1 = 0, SSZ2 = 0, SSZ3 = 0, SSZ4 = 0;
};

// Everything one evaluation computes, for tests, logging and the wheel's diagnostics.
struct MfDetail {
  TyreOutput out;
  double fx0 = 0, fy0 = 0;  // pure-slip forces at this kappa / alpha
  double mux = 0, muy = 0;  // peak friction coefficients D/Fz (with mu_scale)
  double kxk = 0, kya = 0;  // slip stiffness dFx/dkappa, cornering stiffness dFy/dalpha (signed)
  double gxa = 1, gyk = 1, svyk = 0;
  double trail_m = 0, mzr_nm = 0;
};

class MagicFormulaTyre final : public TyreModel {
public:
  // Reads and validates; every problem is an InputError with file:line.
  static MagicFormulaTyre from_file(const std::filesystem::path& path);
  explicit MagicFormulaTyre(const TirFile& tir);

  TyreOutput forces(const TyreInput& in) const override;
  MfDetail evaluate(const TyreInput& in) const;

  double unloaded_radius_m() const override { return c_.UNLOADED_RADIUS; }
  double width_m() const override { return c_.WIDTH; }
  double rim_radius_m() const override { return c_.RIM_RADIUS; }
  // VERTICAL_STIFFNESS * LCZ.
  double vertical_stiffness_n_per_m() const override { return c_.VERTICAL_STIFFNESS * c_.LCZ; }
  // PAC2002: from PTX1..3 / PTY1..2. MF 6.x (or a file with [STRUCTURAL] stiffnesses): slip
  // stiffness over carcass stiffness, |Kxk|/Cx and |Kya|/Cy. Neither: 0.5*R0 and 1.0*R0 (Pacejka
  // 2012 §7: relaxation lengths are of the order of the radius). Never below 0.01 m.
  double longitudinal_relaxation_m(double fz_n) const override;
  double lateral_relaxation_m(double fz_n) const override;
  // From the carcass stiffnesses both need the slip stiffnesses at one load: one zero-slip
  // evaluation serves the two (the same numbers as the single queries).
  TyreRelaxation relaxation_lengths(double fz_n) const override;
  // |D|/Fz at zero camber, mu_scale 1 (for C > 1 the curve's peak is D).
  double peak_mu_x(double fz_n) const override;
  double peak_mu_y(double fz_n) const override;
  // |Kya| = |B*C*D| at zero camber (positive, N/rad; Fy itself falls with alpha).
  double cornering_stiffness(double fz_n) const override;
  // |Kxk| at zero camber (N per unit slip).
  double longitudinal_slip_stiffness(double fz_n) const override;
  // The four above from one zero-slip evaluation of the load terms only (no pure-slip curves,
  // no combined slip, no Mz): the same numbers, bit for bit, as the four single queries. (Each
  // of those was a full evaluation before: four to seven of them per wheel and tick besides the
  // force itself, 60 % of a 4x4's tick.)
  TyreLoadResponse load_response(double fz_n) const override;
  // FNOMIN * LFZO, the Fz0' the formulas are normalised by.
  double nominal_load_n() const override { return c_.FNOMIN * c_.LFZO; }

  MfEquations equations() const { return equations_; }
  int fittyp() const { return fittyp_; }  // 0 when the file gives none (PAC2002)
  bool friction_ellipse() const { return friction_ellipse_; }
  const MfCoefficients& coefficients() const { return c_; }
  const std::string& file() const { return file_; }

private:
  struct Lateral {  // pure lateral force and what Mz needs from it
    double fy0, muy, kya, by, cy, shy, svy, dy;
  };
  // with_force false: only shy, svy, kya and muy (what does not depend on the slip angle).
  Lateral pure_lateral(double fz, double dfz, double dpi, double alpha_s, double gamma, double lmuy_s,
                       double lmuy_p, double low, bool with_force = true) const;
  // What one evaluation derives from load, speed, friction scaling and camber alone: evaluate()
  // and the zero-slip queries share it, so the wheel's per-tick peak-mu and stiffness queries
  // give exactly what a full evaluation at zero slip gives without paying for the rest of it.
  struct LoadTerms {
    double fz, load_scale, fz0p, dfz, dpi, low, lmux_s, lmuy_s, lmux_p, lmuy_p, gx, gs, g_y, g_z;
    double mux, dx, kxk;
  };
  LoadTerms load_terms(const TyreInput& in) const;
  struct ZeroSlip {
    double mux = 0, muy = 0, kxk = 0, kya = 0;  // as MfDetail's (kxk, kya with the load scale)
  };
  ZeroSlip zero_slip(double fz_n) const;  // at vx = LONGVL, no camber, mu_scale 1
  // at_load: zero_slip() at the clamped load, where the caller has it (null: evaluated here).
  double longitudinal_relaxation(double fz_n, const ZeroSlip* at_load) const;
  double lateral_relaxation(double fz_n, const ZeroSlip* at_load) const;
  double clamp_load(double fz_n) const;
  // dpi = (p - NOMPRES) / NOMPRES for the pressure p (the file's INFLPRES when 0), MF 6.x only.
  double pressure_increment(double pressure_pa = 0.0) const;
  double pressure_or_file(double pressure_pa) const { return pressure_pa > 0.0 ? pressure_pa : c_.INFLPRES; }
  double overturning_moment(double fz, double fy, double gamma, double dpi) const;
  double rolling_moment(double fz, double fx, double gamma, double vx, double pressure, double low) const;

  MfCoefficients c_;
  MfEquations equations_ = MfEquations::mf52;
  int fittyp_ = 0;
  bool friction_ellipse_ = false;
  enum class Relaxation { pac2002, carcass, fallback } relax_x_ = Relaxation::fallback, relax_y_ = Relaxation::fallback;
  std::string file_;
};

}  // namespace cabsim::vehicle
