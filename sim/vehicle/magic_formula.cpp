#include "sim/vehicle/magic_formula.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <utility>
#include <vector>

#include "sim/core/error_text.hpp"

namespace cabsim::vehicle {

namespace {

constexpr double kEps = 1e-6;       // the MF's epsilon against a zero denominator
constexpr double kMinRelax = 0.01;  // m, the relaxation lengths never go below this

double sgn(double v) { return v < 0.0 ? -1.0 : 1.0; }  // 0 counts as positive, as in MFeval

// The Magic Formula itself, y = D sin(C atan(B x - E (B x - atan(B x)))).
double magic(double x, double b, double c, double d, double e) {
  const double bx = b * x;
  return d * std::sin(c * std::atan(bx - e * (bx - std::atan(bx))));
}

// A weighting function G = cos(C atan(B x - E (B x - atan(B x)))) over its value at the shift.
double weighting(double x, double shift, double b, double c, double e) {
  const auto g = [&](double u) {
    const double bu = b * u;
    return std::cos(c * std::atan(bu - e * (bu - std::atan(bu))));
  };
  const double g0 = g(shift);
  if (std::fabs(g0) < 1e-9) return 1.0;
  return std::max(0.0, g(x) / g0);  // Pacejka: G > 0; a C > 1 could otherwise flip the force
}

struct Key {
  const char* name;
  double MfCoefficients::*member;
};

#define K(name) Key{#name, &MfCoefficients::name}
const std::vector<Key> kScaling = {K(LFZO), K(LCX), K(LMUX), K(LEX), K(LKX), K(LHX), K(LVX), K(LGAX),
                                   K(LCY), K(LMUY), K(LEY), K(LKY), K(LHY), K(LVY), K(LGAY), K(LKYC),
                                   K(LTR), K(LRES), K(LGAZ), K(LKZC), K(LXAL), K(LYKA), K(LVYKA), K(LS),
                                   K(LSGKP), K(LSGAL), K(LCZ), K(LMX), K(LVMX), K(LMY)};
const std::vector<Key> kLongitudinal = {
    K(PCX1), K(PDX1), K(PDX2), K(PDX3), K(PEX1), K(PEX2), K(PEX3), K(PEX4), K(PKX1), K(PKX2), K(PKX3),
    K(PHX1), K(PHX2), K(PVX1), K(PVX2), K(PPX1), K(PPX2), K(PPX3), K(PPX4), K(RBX1), K(RBX2), K(RBX3),
    K(RCX1), K(REX1), K(REX2), K(RHX1), K(PTX1), K(PTX2), K(PTX3)};
const std::vector<Key> kLateral = {
    K(PCY1), K(PDY1), K(PDY2), K(PDY3), K(PEY1), K(PEY2), K(PEY3), K(PEY4), K(PEY5), K(PKY1), K(PKY2),
    K(PKY3), K(PKY4), K(PKY5), K(PKY6), K(PKY7), K(PHY1), K(PHY2), K(PHY3), K(PVY1), K(PVY2), K(PVY3),
    K(PVY4), K(PPY1), K(PPY2), K(PPY3), K(PPY4), K(PPY5), K(RBY1), K(RBY2), K(RBY3), K(RBY4), K(RCY1),
    K(REY1), K(REY2), K(RHY1), K(RHY2), K(RVY1), K(RVY2), K(RVY3), K(RVY4), K(RVY5), K(RVY6), K(PTY1),
    K(PTY2)};
const std::vector<Key> kAligning = {
    K(QBZ1), K(QBZ2), K(QBZ3), K(QBZ4), K(QBZ5), K(QBZ9), K(QBZ10), K(QCZ1), K(QDZ1), K(QDZ2),
    K(QDZ3), K(QDZ4), K(QDZ6), K(QDZ7), K(QDZ8), K(QDZ9), K(QDZ10), K(QDZ11), K(QEZ1), K(QEZ2),
    K(QEZ3), K(QEZ4), K(QEZ5), K(QHZ1), K(QHZ2), K(QHZ3), K(QHZ4), K(PPZ1), K(PPZ2), K(SSZ1),
    K(SSZ2), K(SSZ3), K(SSZ4)};
const std::vector<Key> kOverturning = {K(QSX1), K(QSX2), K(QSX3), K(QSX4), K(QSX5), K(QSX6), K(QSX7), K(QSX8),
                                       K(QSX9), K(QSX10), K(QSX11), K(QSX12), K(QSX13), K(QSX14), K(PPMX1)};
const std::vector<Key> kRolling = {K(QSY1), K(QSY2), K(QSY3), K(QSY4), K(QSY5), K(QSY6), K(QSY7), K(QSY8)};
#undef K

// Keys of the four coefficient sections that MF 5.2 ... 6.2 files carry but this model does not
// use (turn slip, speed effects, gyroscopic torque, MF-Tyre's QPX1): known, so not refused as typos.
const std::set<std::string> kKnownUnused = {
    "LFZ0", "LMP", "QPX1", "LKG", "LGYR", "LIP", "LMUV", "LKXC", "PTX4", "PTY3",
    "QBZ6", "QBZ7", "QBZ8", "QDZ5", "QPZ1", "QPZ2", "QTZ1", "MBELT"};

std::set<std::string> known_names(const std::vector<Key>& keys) {
  std::set<std::string> out(kKnownUnused);
  for (const auto& k : keys) out.insert(k.name);
  return out;
}

// The plausible size of a coefficient. Published MF 5.2 ... 6.2 fits (Pacejka, "Tire and
// Vehicle Dynamics", 3rd ed., tables 4.2 and 4.3; the MFeval and Chrono parameter sets) have
// dimensionless coefficients of order 1 to 1000 (RBY4 1747 the largest seen), and the shifts,
// fractions of the load or of a radian, well under 1. A value far outside is a typo or a
// damaged file, and would make the forces diverge in the first step (PVY1 = 1e30).
Range plausible(const std::string& key) {
  static const std::set<std::string> shifts = {"PHX1", "PHX2", "PVX1", "PVX2", "PHY1", "PHY2", "PHY3",
                                               "PVY1", "PVY2", "PVY3", "PVY4", "RHX1", "RHY1", "RHY2",
                                               "RVY1", "RVY2", "RVY3", "QHZ1", "QHZ2", "QHZ3", "QHZ4"};
  const double bound = shifts.count(key) ? 10.0 : 1e4;
  return Range::between(-bound, bound);
}

bool unit_is(const std::string& value, const std::vector<const char*>& accepted) {
  std::string v;
  for (char ch : value)
    if (ch != ' ') v += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (const char* a : accepted)
    if (v == a) return true;
  return false;
}

}  // namespace

MagicFormulaTyre MagicFormulaTyre::from_file(const std::filesystem::path& path) {
  return MagicFormulaTyre(TirFile::read(path));
}

MagicFormulaTyre::MagicFormulaTyre(const TirFile& tir) : file_(tir.file()) {
  const Range any{};
  const double inf = std::numeric_limits<double>::infinity();

  // The model's version.
  const auto fittyp = tir.integer_if("MODEL", "FITTYP", -1000000, 1000000);
  const auto format = tir.string_if("MODEL", "PROPERTY_FILE_FORMAT");
  if (fittyp) {
    fittyp_ = static_cast<int>(*fittyp);
    switch (fittyp_) {
      case 5:
      case 6:
      case 21: equations_ = MfEquations::mf52; break;
      case 61: equations_ = MfEquations::mf61; break;
      case 62: equations_ = MfEquations::mf62; break;
      default:
        tir.fail("MODEL", "FITTYP",
                 "Magic Formula version " + std::to_string(fittyp_) +
                     " is not supported; allowed 5 (MF-Tyre 5.x), 6 or 21 (MF 5.2), 61 (MF 6.1), 62 (MF 6.2)");
    }
  } else if (format && (unit_is(*format, {"pac2002", "mf_05", "mf_5", "mf05"}))) {
    equations_ = MfEquations::mf52;
  } else if (format) {
    tir.fail("MODEL", "PROPERTY_FILE_FORMAT",
             "'" + printable(*format) + "' without FITTYP is not supported; allowed 'PAC2002', 'MF_05', or a FITTYP key");
  } else {
    tir.fail("MODEL", "FITTYP",
             "missing: the file names neither FITTYP nor PROPERTY_FILE_FORMAT (not a Magic Formula file, "
             "or truncated?)");
  }
  if (auto fe = tir.string_if("MODEL", "FE_METHOD")) {
    if (unit_is(*fe, {"yes"})) friction_ellipse_ = true;
    else if (!unit_is(*fe, {"no"})) tir.fail("MODEL", "FE_METHOD", "'" + printable(*fe) + "' must be 'YES' or 'NO'");
  }

  // SI only: the coefficients of a file in other units would need conversion.
  const std::pair<const char*, std::vector<const char*>> units[] = {
      {"LENGTH", {"meter", "metre", "m"}}, {"FORCE", {"newton", "n"}},    {"ANGLE", {"radian", "radians", "rad"}},
      {"MASS", {"kg", "kilogram"}},        {"TIME", {"second", "s", "sec"}}, {"PRESSURE", {"pascal", "pa"}}};
  for (const auto& [key, accepted] : units) {
    if (auto u = tir.string_if("UNITS", key); u && !unit_is(*u, accepted))
      tir.fail("UNITS", key, "'" + printable(*u) + "' is not supported; cabsim reads SI tyre files only (meter, newton, "
                             "radian(s), kg, second, pascal)");
  }

  c_.VXLOW = tir.number("MODEL", "VXLOW", Range{0.0, 100.0, true}, 1.0);
  c_.LONGVL = tir.number("MODEL", "LONGVL", Range{0.0, 1000.0, true}, 16.7);
  c_.UNLOADED_RADIUS = tir.number("DIMENSION", "UNLOADED_RADIUS", Range{0.0, 5.0, true});
  c_.WIDTH = tir.number("DIMENSION", "WIDTH", Range::between(0.05, 3.0), 0.3);
  c_.RIM_RADIUS = tir.number("DIMENSION", "RIM_RADIUS", Range::between(0.0, c_.UNLOADED_RADIUS), 0.0);
  c_.FNOMIN = tir.number("VERTICAL", "FNOMIN", Range{0.0, 1e7, true});
  c_.VERTICAL_STIFFNESS = tir.number("VERTICAL", "VERTICAL_STIFFNESS", Range{0.0, 1e10, true});
  c_.FZMAX = tir.number("VERTICAL_FORCE_RANGE", "FZMAX", Range{0.0, 1e8, true}, 0.0);
  if (equations_ != MfEquations::mf52) {
    c_.NOMPRES = tir.number("OPERATING_CONDITIONS", "NOMPRES", Range{0.0, 1e8, true}, 0.0);
    c_.INFLPRES = tir.number("OPERATING_CONDITIONS", "INFLPRES", Range{0.0, 1e8, true}, c_.NOMPRES);
    if (c_.INFLPRES > 0.0 && c_.NOMPRES == 0.0)
      tir.fail("OPERATING_CONDITIONS", "NOMPRES", "missing; needed with INFLPRES (allowed range > 0)");
  }
  c_.LONGITUDINAL_STIFFNESS = tir.number("STRUCTURAL", "LONGITUDINAL_STIFFNESS", Range{0.0, 1e10, false}, 0.0);
  c_.LATERAL_STIFFNESS = tir.number("STRUCTURAL", "LATERAL_STIFFNESS", Range{0.0, 1e10, false}, 0.0);
  c_.PCFX1 = tir.number("STRUCTURAL", "PCFX1", any, 0.0);
  c_.PCFX2 = tir.number("STRUCTURAL", "PCFX2", any, 0.0);
  c_.PCFX3 = tir.number("STRUCTURAL", "PCFX3", any, 0.0);
  c_.PCFY1 = tir.number("STRUCTURAL", "PCFY1", any, 0.0);
  c_.PCFY2 = tir.number("STRUCTURAL", "PCFY2", any, 0.0);
  c_.PCFY3 = tir.number("STRUCTURAL", "PCFY3", any, 0.0);

  // The four coefficient sections: every key known, every value a finite number.
  const struct {
    const char* section;
    const std::vector<Key>* keys;
    bool required;
  } groups[] = {{"SCALING_COEFFICIENTS", &kScaling, false},
                {"LONGITUDINAL_COEFFICIENTS", &kLongitudinal, true},
                {"LATERAL_COEFFICIENTS", &kLateral, true},
                {"ALIGNING_COEFFICIENTS", &kAligning, true},
                {"OVERTURNING_COEFFICIENTS", &kOverturning, false},  // without them Mx and My are 0
                {"ROLLING_COEFFICIENTS", &kRolling, false}};
  for (const auto& g : groups) {
    if (g.required && tir.section(g.section) == nullptr)
      tir.fail(g.section, "", "missing section (file truncated?)");
    tir.check_known_keys(g.section, known_names(*g.keys));
    for (const auto& k : *g.keys) c_.*k.member = tir.number(g.section, k.name, g.keys == &kScaling ? any : plausible(k.name), c_.*k.member);
  }
  // Scaling factors: non-negative; the nominal-load scale strictly positive. An old spelling
  // LFZ0 (zero) stands for LFZO.
  for (const auto& k : kScaling) tir.number_if("SCALING_COEFFICIENTS", k.name, Range{0.0, 100.0, false});
  if (!tir.has("SCALING_COEFFICIENTS", "LFZO"))
    c_.LFZO = tir.number("SCALING_COEFFICIENTS", "LFZ0", Range{0.0, 100.0, true}, 1.0);
  tir.number_if("SCALING_COEFFICIENTS", "LFZO", Range{0.0, 100.0, true});

  // The coefficients without which there is no force, and the ones the formulas divide by.
  tir.number("LONGITUDINAL_COEFFICIENTS", "PCX1", Range{0.0, 3.0, true});
  tir.number("LATERAL_COEFFICIENTS", "PCY1", Range{0.0, 3.0, true});
  const auto nonzero = [&](const char* section, const char* key, double max_abs, const char* range_text) {
    const double v = tir.number(section, key, Range::between(-max_abs, max_abs));
    if (v == 0.0) tir.fail(section, key, std::string("must not be 0; allowed: non-zero in ") + range_text);
  };
  nonzero("LONGITUDINAL_COEFFICIENTS", "PDX1", 5.0, "[-5, 5]");
  nonzero("LONGITUDINAL_COEFFICIENTS", "PKX1", 1000.0, "[-1000, 1000]");
  nonzero("LATERAL_COEFFICIENTS", "PDY1", 5.0, "[-5, 5]");
  nonzero("LATERAL_COEFFICIENTS", "PKY1", 1000.0, "[-1000, 1000]");
  tir.number("LATERAL_COEFFICIENTS", "PKY2", Range{0.0, inf, true});
  tir.number_if("ALIGNING_COEFFICIENTS", "QCZ1", Range{0.0, 3.0, false});
  if (c_.PTY1 != 0.0) tir.number("LATERAL_COEFFICIENTS", "PTY2", Range{0.0, inf, true});

  relax_x_ = c_.PTX1 != 0.0 ? Relaxation::pac2002
             : c_.LONGITUDINAL_STIFFNESS > 0.0 ? Relaxation::carcass
                                               : Relaxation::fallback;
  relax_y_ = c_.PTY1 != 0.0 ? Relaxation::pac2002
             : c_.LATERAL_STIFFNESS > 0.0 ? Relaxation::carcass
                                          : Relaxation::fallback;
}

double MagicFormulaTyre::pressure_increment(double pressure_pa) const {
  return (equations_ != MfEquations::mf52 && c_.NOMPRES > 0.0) ? (pressure_or_file(pressure_pa) - c_.NOMPRES) / c_.NOMPRES : 0.0;
}

// Mx, the MF 6.2 equation manual's form (the QSX12..QSX14 set is the motorcycle alternative,
// zero in car and truck files; both sets add). The Fz terms' trigonometry is in radians.
double MagicFormulaTyre::overturning_moment(double fz, double fy, double gamma, double dpi) const {
  const MfCoefficients& c = c_;
  const double fz0 = c.FNOMIN, r0 = c.UNLOADED_RADIUS;
  const double fzn = fz / fz0, fyn = fy / fz0;
  const double general = c.QSX1 * c.LVMX - c.QSX2 * gamma * (1.0 + c.PPMX1 * dpi) + c.QSX3 * fyn +
                         c.QSX4 * std::cos(c.QSX5 * std::atan((c.QSX6 * fzn) * (c.QSX6 * fzn))) *
                             std::sin(c.QSX7 * gamma + c.QSX8 * std::atan(c.QSX9 * fyn)) +
                         c.QSX10 * std::atan(c.QSX11 * fzn) * gamma;
  return r0 * fz * c.LMX * general + r0 * c.LMX * (fy * (c.QSX13 + c.QSX14 * std::fabs(gamma)) - fz * c.QSX12 * gamma * std::fabs(gamma));
}

// My, Besselink et al. 2010 (A48), as TNO's solver: -R0 Fz0 LMY (QSY1 + QSY2 Fx/Fz0 + QSY3 |vx/V0|
// + QSY4 (vx/V0)^4 + (QSY5 + QSY6 Fz/Fz0) gamma^2) (Fz/Fz0)^QSY7 (p/p0)^QSY8, against the rolling
// direction (sgn vx) and faded below VXLOW like the shifts (no rolling, no rolling resistance).
// MF 5.2 (PAC2002) has neither QSY5..QSY8 nor pressure: its My is R0 Fz LMY (QSY1 + ... + QSY4 ...).
double MagicFormulaTyre::rolling_moment(double fz, double fx, double gamma, double vx, double pressure, double low) const {
  const MfCoefficients& c = c_;
  const double fz0 = c.FNOMIN, v0 = c.LONGVL;
  const double vn = vx / v0;
  const double shape = c.QSY1 + c.QSY2 * (fx / fz0) + c.QSY3 * std::fabs(vn) + c.QSY4 * vn * vn * vn * vn +
                       (c.QSY5 + c.QSY6 * (fz / fz0)) * gamma * gamma;
  if (equations_ == MfEquations::mf52) return -c.UNLOADED_RADIUS * fz * c.LMY * shape * sgn(vx) * low;
  const double inflation = (c.NOMPRES > 0.0 && pressure > 0.0) ? std::pow(pressure / c.NOMPRES, c.QSY8) : 1.0;
  return -c.UNLOADED_RADIUS * fz0 * c.LMY * shape * std::pow(fz / fz0, c.QSY7) * inflation * sgn(vx) * low;
}

double MagicFormulaTyre::clamp_load(double fz_n) const {
  return c_.FZMAX > 0.0 ? std::min(fz_n, c_.FZMAX) : fz_n;
}

MagicFormulaTyre::Lateral MagicFormulaTyre::pure_lateral(double fz, double dfz, double dpi, double alpha_s,
                                                         double gamma, double lmuy_s, double lmuy_p,
                                                         double low, bool with_force) const {
  const MfCoefficients& c = c_;
  const double fz0p = c.FNOMIN * c.LFZO;
  Lateral r{};
  double ey = 0.0;
  double ey_cam = 0.0;  // (PEY3 + PEY4 g) and the MF 6.1 PEY5 term, combined below with sgn(alpha_y)
  double ey_base = 0.0;
  if (equations_ == MfEquations::mf52) {
    const double gy = gamma * c.LGAY;
    r.shy = ((c.PHY1 + c.PHY2 * dfz) * c.LHY + c.PHY3 * gy) * low;
    r.svy = fz * ((c.PVY1 + c.PVY2 * dfz) * c.LVY + (c.PVY3 + c.PVY4 * dfz) * gy) * lmuy_s * low;
    r.kya = c.PKY1 * fz0p * std::sin(2.0 * std::atan(fz / (c.PKY2 * fz0p))) * (1.0 - c.PKY3 * std::fabs(gy)) * c.LKY;
    r.muy = (c.PDY1 + c.PDY2 * dfz) * (1.0 - c.PDY3 * gy * gy) * lmuy_s;
    ey_base = 1.0;
    ey_cam = c.PEY3 + c.PEY4 * gy;
  } else {
    const double gs = std::sin(gamma);
    r.kya = c.PKY1 * fz0p * (1.0 + c.PPY1 * dpi) * (1.0 - c.PKY3 * std::fabs(gs)) *
            std::sin(c.PKY4 * std::atan((fz / fz0p) / ((c.PKY2 + c.PKY5 * gs * gs) * (1.0 + c.PPY2 * dpi)))) * c.LKY;
    const double svyg = fz * (c.PVY3 + c.PVY4 * dfz) * gs * c.LKYC * lmuy_p;
    const double kyg0 = fz * (c.PKY6 + c.PKY7 * dfz) * (1.0 + c.PPY5 * dpi) * c.LKYC;
    r.shy = ((c.PHY1 + c.PHY2 * dfz) * c.LHY + (kyg0 * gs - svyg) / (r.kya + kEps * sgn(r.kya))) * low;
    r.svy = (fz * (c.PVY1 + c.PVY2 * dfz) * c.LVY * lmuy_p + svyg) * low;
    r.muy = (c.PDY1 + c.PDY2 * dfz) * (1.0 + c.PPY3 * dpi + c.PPY4 * dpi * dpi) * (1.0 - c.PDY3 * gs * gs) * lmuy_s;
    ey_base = 1.0 + c.PEY5 * gs * gs;
    ey_cam = c.PEY3 + c.PEY4 * gs;
  }
  if (!with_force) return r;
  const double alpha_y = alpha_s + r.shy;
  r.cy = c.PCY1 * c.LCY;
  r.dy = r.muy * fz;
  ey = std::min(1.0, (c.PEY1 + c.PEY2 * dfz) * (ey_base - ey_cam * sgn(alpha_y)) * c.LEY);
  r.by = r.kya / (r.cy * r.dy + kEps * sgn(r.dy));
  r.fy0 = magic(alpha_y, r.by, r.cy, r.dy, ey) + r.svy;
  return r;
}

MagicFormulaTyre::LoadTerms MagicFormulaTyre::load_terms(const TyreInput& in) const {
  const MfCoefficients& c = c_;
  const bool mf6 = equations_ != MfEquations::mf52;
  LoadTerms t{};
  t.fz = clamp_load(in.fz_n);
  t.load_scale = in.fz_n / t.fz;
  t.fz0p = c.FNOMIN * c.LFZO;
  t.dfz = (t.fz - t.fz0p) / t.fz0p;
  t.dpi = pressure_increment(in.pressure_pa);
  const double speed = std::fabs(in.vx_mps);
  t.low = speed >= c.VXLOW ? 1.0 : 0.5 * (1.0 - std::cos(std::numbers::pi * speed / c.VXLOW));
  const double gamma = in.camber_rad;
  const double mu = std::max(0.0, in.mu_scale);
  t.lmux_s = c.LMUX * mu;
  t.lmuy_s = c.LMUY * mu;
  constexpr double kA = 10.0;  // MF 6.1 A_mu of the degressive friction scaling LMU'
  t.lmux_p = mf6 ? kA * t.lmux_s / (1.0 + (kA - 1.0) * t.lmux_s) : t.lmux_s;
  t.lmuy_p = mf6 ? kA * t.lmuy_s / (1.0 + (kA - 1.0) * t.lmuy_s) : t.lmuy_s;
  t.gx = mf6 ? gamma : gamma * c.LGAX;
  t.gs = mf6 ? std::sin(gamma) : 0.0;  // gamma* of MF 6.1
  t.g_y = mf6 ? t.gs : gamma * c.LGAY;  // the camber the lateral combined terms use
  t.g_z = mf6 ? gamma : gamma * c.LGAZ;
  // Longitudinal peak and slip stiffness: load, friction and camber only.
  t.mux = (c.PDX1 + c.PDX2 * t.dfz) * (1.0 - c.PDX3 * t.gx * t.gx) * t.lmux_s;
  if (mf6) t.mux *= 1.0 + c.PPX3 * t.dpi + c.PPX4 * t.dpi * t.dpi;
  t.dx = t.mux * t.fz;
  t.kxk = t.fz * (c.PKX1 + c.PKX2 * t.dfz) * std::exp(c.PKX3 * t.dfz) * c.LKX;
  if (mf6) t.kxk *= 1.0 + c.PPX1 * t.dpi + c.PPX2 * t.dpi * t.dpi;
  return t;
}

MagicFormulaTyre::ZeroSlip MagicFormulaTyre::zero_slip(double fz_n) const {
  ZeroSlip z;
  TyreInput in;
  in.fz_n = fz_n;
  in.vx_mps = c_.LONGVL;
  if (!(in.fz_n > 0.0) || !std::isfinite(in.fz_n)) return z;  // as evaluate(): no force
  const LoadTerms t = load_terms(in);
  const Lateral lat = pure_lateral(t.fz, t.dfz, t.dpi, 0.0, in.camber_rad, t.lmuy_s, t.lmuy_p, t.low, false);
  z.mux = t.mux;
  z.muy = lat.muy;
  z.kxk = t.kxk * t.load_scale;
  z.kya = lat.kya * t.load_scale;
  return z;
}

MfDetail MagicFormulaTyre::evaluate(const TyreInput& in) const {
  MfDetail d;
  if (!(in.fz_n > 0.0) || !std::isfinite(in.fz_n)) return d;  // airborne (or nonsense): no force
  const MfCoefficients& c = c_;
  const bool mf6 = equations_ != MfEquations::mf52;

  const LoadTerms t = load_terms(in);
  const double fz = t.fz, load_scale = t.load_scale, fz0p = t.fz0p, dfz = t.dfz, dpi = t.dpi, low = t.low;
  const double dir = sgn(in.vx_mps);
  const double kappa = in.slip_ratio;
  const double alpha = std::clamp(in.slip_angle_rad, -1.5707, 1.5707);  // tan stays finite
  const double alpha_s = std::tan(alpha);
  const double cos_a = std::cos(alpha);
  const double gamma = in.camber_rad;
  const double lmuy_s = t.lmuy_s, lmuy_p = t.lmuy_p;
  const double gs = t.gs, g_y = t.g_y, g_z = t.g_z;

  // Pure longitudinal slip.
  const double shx = (c.PHX1 + c.PHX2 * dfz) * c.LHX * low;
  const double kx = kappa + shx;
  const double cx = c.PCX1 * c.LCX;
  const double mux = t.mux, dx = t.dx, kxk = t.kxk;
  const double ex = std::min(1.0, (c.PEX1 + c.PEX2 * dfz + c.PEX3 * dfz * dfz) * (1.0 - c.PEX4 * sgn(kx)) * c.LEX);
  const double bx = kxk / (cx * dx + kEps * sgn(dx));
  const double svx = fz * (c.PVX1 + c.PVX2 * dfz) * c.LVX * t.lmux_p * low;
  const double fx0 = magic(kx, bx, cx, dx, ex) + svx;

  // Pure lateral slip.
  const Lateral lat = pure_lateral(fz, dfz, dpi, alpha_s, gamma, lmuy_s, lmuy_p, low);
  const double fy0 = lat.fy0;

  // Combined slip.
  double fx = 0.0, fy = 0.0, fy_prime = 0.0;
  double gxa = 1.0, gyk = 1.0, svyk = 0.0;
  if (friction_ellipse_) {
    // Friction ellipse: the force points along the force of the linear tyre at the shifted slips
    // (Kxk (kappa + SHx) + SVx, Kya (alpha* + SHy) + SVy); each pure force is scaled so that, fully
    // saturated, (Fx/Dx)^2 + (Fy/Dy)^2 = 1. With the shifts in, the direction turns smoothly
    // through zero slip: taken from the bare slips (Kxk kappa, Kya alpha*) it jumped there, and so
    // did the forces (the truck file's Fy at zero slip angle: -661 N at kappa = 0, 0 at 1e-9).
    const double sx = std::fabs(kxk * kx + svx), sy = std::fabs(lat.kya * (alpha_s + lat.shy) + lat.svy);
    const double s = std::hypot(sx, sy);
    if (s > 0.0) {
      const double cb = sx / s, sb = sy / s;
      const double mux_act = std::fabs(fx0) / fz, muy_act = std::fabs(fy0) / fz;
      const double mux_max = std::fabs(dx) / fz, muy_max = std::fabs(lat.dy) / fz;
      gxa = cb * muy_max / (std::hypot(cb * muy_max, sb * mux_act) + 1e-12);
      gyk = sb * mux_max / (std::hypot(cb * muy_act, sb * mux_max) + 1e-12);
    }
    fx = gxa * fx0;
    fy = gyk * fy0;
    fy_prime = fy;
  } else {
    const double bxa = (c.RBX1 + (mf6 ? c.RBX3 * gs * gs : 0.0)) * std::cos(std::atan(c.RBX2 * kappa)) * c.LXAL;
    const double exa = std::min(1.0, c.REX1 + c.REX2 * dfz);
    gxa = weighting(alpha_s + c.RHX1, c.RHX1, bxa, c.RCX1, exa);
    fx = gxa * fx0;

    const double dvyk = lat.muy * fz * (c.RVY1 + c.RVY2 * dfz + c.RVY3 * g_y) * std::cos(std::atan(c.RVY4 * alpha_s));
    svyk = dvyk * std::sin(c.RVY5 * std::atan(c.RVY6 * kappa)) * c.LVYKA * low;
    const double shyk = c.RHY1 + c.RHY2 * dfz;
    const double byk = (c.RBY1 + (mf6 ? c.RBY4 * gs * gs : 0.0)) * std::cos(std::atan(c.RBY2 * (alpha_s - c.RBY3))) * c.LYKA;
    const double eyk = std::min(1.0, c.REY1 + c.REY2 * dfz);
    gyk = weighting(kappa + shyk, shyk, byk, c.RCY1, eyk);
    fy = gyk * fy0 + svyk;
    if (mf6) {
      // F'y = Gyk * Fy0 at zero camber (Pacejka 2012 eq. 4.E74).
      const double fy0_g0 = gamma == 0.0 ? fy0 : pure_lateral(fz, dfz, dpi, alpha_s, 0.0, lmuy_s, lmuy_p, low).fy0;
      fy_prime = gyk * fy0_g0;
    } else {
      fy_prime = fy - svyk;  // MF 5.2
    }
  }

  // Aligning torque.
  const double kya_p = lat.kya + kEps * sgn(lat.kya);
  const double sht = c.QHZ1 + c.QHZ2 * dfz + (c.QHZ3 + c.QHZ4 * dfz) * (mf6 ? gs : g_z);
  const double alpha_t = alpha_s + sht;
  const double shf = lat.shy + lat.svy / kya_p;
  const double alpha_r = alpha_s + shf;
  const double lmuy_safe = std::max(lmuy_s, 1e-6);
  const double bt = (c.QBZ1 + c.QBZ2 * dfz + c.QBZ3 * dfz * dfz) * (1.0 + c.QBZ4 * g_z + c.QBZ5 * std::fabs(g_z)) *
                    c.LKY / lmuy_safe;
  const double ct = c.QCZ1;
  double dt = fz * (c.UNLOADED_RADIUS / fz0p) * (c.QDZ1 + c.QDZ2 * dfz) * (1.0 + c.QDZ3 * g_z + c.QDZ4 * g_z * g_z) *
              c.LTR * dir;
  if (mf6) dt *= 1.0 - c.PPZ1 * dpi;
  const double et = std::min(1.0, (c.QEZ1 + c.QEZ2 * dfz + c.QEZ3 * dfz * dfz) *
                                      (1.0 + (c.QEZ4 + c.QEZ5 * (mf6 ? gs : g_z)) * (2.0 / std::numbers::pi) *
                                                 std::atan(bt * ct * alpha_t)));
  const double br = c.QBZ9 * c.LKY / lmuy_safe + c.QBZ10 * lat.by * lat.cy;
  double dr_camber = 0.0;
  if (mf6)
    dr_camber = ((c.QDZ8 + c.QDZ9 * dfz) * (1.0 + c.PPZ2 * dpi) + (c.QDZ10 + c.QDZ11 * dfz) * std::fabs(gs)) * gs * c.LKZC;
  else
    dr_camber = (c.QDZ8 + c.QDZ9 * dfz) * g_z;
  const double dr = fz * c.UNLOADED_RADIUS * ((c.QDZ6 + c.QDZ7 * dfz) * c.LRES + dr_camber) * lmuy_s * dir * cos_a * low;

  // Equivalent slip angles of combined slip (Besselink et al. 2010, eqs. A54/A55, as MFeval).
  const double r2 = (kxk / kya_p) * (kxk / kya_p) * kappa * kappa;
  const double ta = std::tan(std::clamp(alpha_t, -1.5707, 1.5707));
  const double tr = std::tan(std::clamp(alpha_r, -1.5707, 1.5707));
  const double alpha_t_eq = std::atan(std::sqrt(ta * ta + r2)) * sgn(alpha_t);
  const double alpha_r_eq = std::atan(std::sqrt(tr * tr + r2)) * sgn(alpha_r);
  const double bta = bt * alpha_t_eq;
  const double trail = dt * std::cos(ct * std::atan(bta - et * (bta - std::atan(bta)))) * cos_a;
  const double mzr = dr * std::cos(std::atan(br * alpha_r_eq));
  const double s_arm = c.UNLOADED_RADIUS * (c.SSZ1 + c.SSZ2 * (fy / c.FNOMIN) + (c.SSZ3 + c.SSZ4 * dfz) * g_z) * c.LS;
  const double mz = -trail * fy_prime + mzr + s_arm * fx;

  d.out.fx_n = fx * load_scale;
  d.out.fy_n = fy * load_scale;
  d.out.mz_nm = mz * load_scale;
  d.out.mx_nm = overturning_moment(fz, fy, gamma, dpi) * load_scale;
  d.out.my_nm = rolling_moment(fz, fx, gamma, in.vx_mps, pressure_or_file(in.pressure_pa), low) * load_scale;
  d.fx0 = fx0 * load_scale;
  d.fy0 = fy0 * load_scale;
  d.mux = mux;
  d.muy = lat.muy;
  d.kxk = kxk * load_scale;
  d.kya = lat.kya * load_scale;
  d.gxa = gxa;
  d.gyk = gyk;
  d.svyk = svyk * load_scale;
  d.trail_m = trail;
  d.mzr_nm = mzr * load_scale;
  return d;
}

TyreOutput MagicFormulaTyre::forces(const TyreInput& in) const { return evaluate(in).out; }

double MagicFormulaTyre::peak_mu_x(double fz_n) const { return std::fabs(zero_slip(std::max(fz_n, 1e-3)).mux); }

double MagicFormulaTyre::peak_mu_y(double fz_n) const { return std::fabs(zero_slip(std::max(fz_n, 1e-3)).muy); }

double MagicFormulaTyre::cornering_stiffness(double fz_n) const {
  if (!(fz_n > 0.0)) return 0.0;
  return std::fabs(zero_slip(fz_n).kya);
}

double MagicFormulaTyre::longitudinal_slip_stiffness(double fz_n) const {
  if (!(fz_n > 0.0)) return 0.0;
  return std::fabs(zero_slip(fz_n).kxk);
}

TyreLoadResponse MagicFormulaTyre::load_response(double fz_n) const {
  // At or above 1 mN the four queries all evaluate at fz_n itself; below it (or NaN) they clamp
  // differently, so they are asked one by one.
  if (!(fz_n >= 1e-3)) return TyreModel::load_response(fz_n);
  const ZeroSlip z = zero_slip(fz_n);
  return {std::fabs(z.mux), std::fabs(z.muy), std::fabs(z.kya), std::fabs(z.kxk)};
}

double MagicFormulaTyre::longitudinal_relaxation_m(double fz_n) const { return longitudinal_relaxation(fz_n, nullptr); }

double MagicFormulaTyre::lateral_relaxation_m(double fz_n) const { return lateral_relaxation(fz_n, nullptr); }

TyreRelaxation MagicFormulaTyre::relaxation_lengths(double fz_n) const {
  if (relax_x_ != Relaxation::carcass || relax_y_ != Relaxation::carcass)
    return {longitudinal_relaxation(fz_n, nullptr), lateral_relaxation(fz_n, nullptr)};
  const ZeroSlip at_load = zero_slip(clamp_load(std::max(fz_n, 0.0)));
  return {longitudinal_relaxation(fz_n, &at_load), lateral_relaxation(fz_n, &at_load)};
}

double MagicFormulaTyre::longitudinal_relaxation(double fz_n, const ZeroSlip* at_load) const {
  const double fz = clamp_load(std::max(fz_n, 0.0));
  const double fz0p = c_.FNOMIN * c_.LFZO;
  const double dfz = (fz - fz0p) / fz0p;
  double sigma = 0.5 * c_.UNLOADED_RADIUS;
  switch (relax_x_) {
    case Relaxation::pac2002:
      sigma = fz * (c_.PTX1 + c_.PTX2 * dfz) * std::exp(-c_.PTX3 * dfz) * (c_.UNLOADED_RADIUS / fz0p) * c_.LSGKP;
      break;
    case Relaxation::carcass: {
      const double cx = c_.LONGITUDINAL_STIFFNESS * (1.0 + c_.PCFX1 * dfz + c_.PCFX2 * dfz * dfz) *
                        (1.0 + c_.PCFX3 * pressure_increment());
      // |kxk| of zero_slip() is longitudinal_slip_stiffness(fz), 0 included (no load, NaN).
      const double kxk = at_load ? std::fabs(at_load->kxk) : longitudinal_slip_stiffness(fz);
      sigma = cx > 0.0 ? kxk / cx : sigma;
      break;
    }
    case Relaxation::fallback: break;
  }
  return std::max(kMinRelax, std::fabs(sigma));
}

double MagicFormulaTyre::lateral_relaxation(double fz_n, const ZeroSlip* at_load) const {
  const double fz = clamp_load(std::max(fz_n, 0.0));
  const double fz0p = c_.FNOMIN * c_.LFZO;
  const double dfz = (fz - fz0p) / fz0p;
  double sigma = c_.UNLOADED_RADIUS;
  switch (relax_y_) {
    case Relaxation::pac2002:
      sigma = c_.PTY1 * std::sin(2.0 * std::atan(fz / (c_.PTY2 * fz0p))) * c_.UNLOADED_RADIUS * c_.LFZO * c_.LSGAL;
      break;
    case Relaxation::carcass: {
      const double cy = c_.LATERAL_STIFFNESS * (1.0 + c_.PCFY1 * dfz + c_.PCFY2 * dfz * dfz) *
                        (1.0 + c_.PCFY3 * pressure_increment());
      const double kya = at_load ? std::fabs(at_load->kya) : cornering_stiffness(fz);
      sigma = cy > 0.0 ? kya / cy : sigma;
      break;
    }
    case Relaxation::fallback: break;
  }
  return std::max(kMinRelax, std::fabs(sigma));
}

}  // namespace cabsim::vehicle
