#pragma once
// The signal table: one place where every named value of the simulation lives (JSBSim's
// property tree, without its string lookups at run time).
//
// An owner declares a signal once, at load time, and keeps the returned handle; writing it is a
// store to a double. Readers (logger, recorder, console, scenario scripts) resolve a name to a
// SignalId once and read by index afterwards. Values are stored as double whatever their kind:
// integers up to 2^53 and booleans are exact in a double, and one storage type keeps the hot path
// free of type switches (the kind is kept only for formatting and validation).
//
// Storage is a std::deque so that handles stay valid as signals are added. Declaring a name that
// already exists with the same kind returns the existing slot: a subsystem rebuilt on reload
// re-binds to the same signals and every reader keeps working.
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace cabsim {

enum class SignalKind : std::uint8_t { real, integer, boolean };

// Who may write a signal besides its owner. Read-only signals are computed state; writable ones
// are inputs or settings that the console, scenario scripts and tests may set within the range.
enum class SignalAccess : std::uint8_t { read_only, writable };

struct SignalInfo {
  std::string name;
  std::string unit;  // SI unit, "" for a pure number, "index", "bool"
  SignalKind kind = SignalKind::real;
  SignalAccess access = SignalAccess::read_only;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::string description;
};

using SignalId = std::uint32_t;

// The owner's handle: a pointer into the table's storage.
class Signal {
public:
  Signal() = default;
  explicit Signal(double* slot) : slot_(slot) {}
  void set(double v) const { *slot_ = v; }
  double get() const { return *slot_; }
  bool bound() const { return slot_ != nullptr; }

private:
  double* slot_ = nullptr;
};

struct SignalSpec {
  std::string_view unit = "";
  SignalKind kind = SignalKind::real;
  SignalAccess access = SignalAccess::read_only;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  double initial = 0.0;
  std::string_view description = "";
};

class SignalTable {
public:
  // Declares (or re-binds) a signal. Throws std::invalid_argument for a malformed name or a kind
  // that differs from an existing declaration: those are programming errors, found at load time.
  Signal add(std::string_view name, const SignalSpec& spec = {});
  Signal add_real(std::string_view name, std::string_view unit, std::string_view description = "") {
    return add(name, SignalSpec{.unit = unit, .description = description});
  }

  std::optional<SignalId> find(std::string_view name) const;
  // Like find, but an unknown name throws InputError naming the nearest known signal.
  SignalId resolve(std::string_view name) const;

  double value(SignalId id) const { return values_[id]; }
  const double* slot(SignalId id) const { return &values_[id]; }
  const SignalInfo& info(SignalId id) const { return infos_[id]; }
  std::size_t size() const { return infos_.size(); }

  // A write from outside the owner (console, script, test). Refuses read-only signals, values out
  // of range and non-finite values with a message naming the range; never writes a bad value.
  // Returns an empty string on success, else the reason.
  std::string try_set(SignalId id, double value);

  // Names of all signals, in declaration order (the logger's column order).
  std::vector<std::string> names() const;

  static bool valid_name(std::string_view name);

private:
  std::deque<double> values_;
  std::deque<SignalInfo> infos_;
  std::unordered_map<std::string, SignalId> index_;
};

}  // namespace cabsim
