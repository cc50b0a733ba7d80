#pragma once
// The signal table: one place where every named value of the simulation lives (JSBSim's
// property tree, without its string lookups at run time).
//
// The rules (docs/ARCHITECTURE.md, "Signals"):
// - A signal has one owner, which declares it once, at load time, and keeps the returned handle;
//   writing it is a store to a double. A second declaration of a name is an error naming both
//   places (std::logic_error: a programming error, found when the session is built).
// - An owner that is rebuilt in the same session releases its signals first (release()); its
//   new declaration then binds to the same slot, so every reader keeps working.
// - A reader asks for what it reads: resolve() for a signal it needs (an unknown name is an
//   InputError naming it and the nearest declared names), find() only where the reader does
//   without the signal and says what it does then. Readers never declare what they read, so a
//   name nobody owns cannot silently read zero.
// - Outside writes (console, scripts, recorded events) go through try_set(), which checks the
//   owner's access and range.
//
// Values are stored as double whatever their kind: integers up to 2^53 and booleans are exact in
// a double, and one storage type keeps the hot path free of type switches (the kind is kept only
// for formatting and validation). Storage is a std::deque so that handles stay valid as signals
// are added.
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
  std::string declared_at;  // the owner's declaration, "path/file.cpp:line"
  bool released = false;    // the owner gave it up (it is being rebuilt)
  bool logged = true;       // in the log's standard columns (else only when --log-signals asks)
};

using SignalId = std::uint32_t;

// The owner's handle: a pointer into the table's storage.
class Signal {
public:
  Signal() = default;
  Signal(double* slot, SignalId id) : slot_(slot), id_(id) {}
  void set(double v) const { *slot_ = v; }
  double get() const { return *slot_; }
  bool bound() const { return slot_ != nullptr; }
  SignalId id() const { return id_; }

private:
  double* slot_ = nullptr;
  SignalId id_ = 0;
};

struct SignalSpec {
  std::string_view unit = "";
  SignalKind kind = SignalKind::real;
  SignalAccess access = SignalAccess::read_only;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  double initial = 0.0;
  std::string_view description = "";
  // In the log's standard columns. False for signals that come in numbers and are logged only
  // when asked (--log-signals): a classroom's peer/ID/* for every remote cab, traffic.
  bool logged = true;
};

// Where a signal is declared, filled in at the caller. std::source_location would do, but clang 14
// (the fuzz build's compiler, scripts/fuzz.sh) cannot build libstdc++ 12's <source_location>;
// the builtins below are GCC's and clang's both, and as default arguments they name the caller.
struct SourcePlace {
  const char* file = "";
  unsigned line = 0;
  static constexpr SourcePlace current(const char* file = __builtin_FILE(), unsigned line = __builtin_LINE()) {
    return {file, line};
  }
  const char* file_name() const { return file; }
  unsigned line_number() const { return line; }
};

class SignalTable {
public:
  // Declares a signal; the caller is its owner. Throws std::invalid_argument for a malformed name,
  // std::logic_error for a name already declared (naming both places) or a released one
  // re-declared with another kind.
  Signal add(std::string_view name, const SignalSpec& spec = {},
             SourcePlace where = SourcePlace::current());
  Signal add_real(std::string_view name, std::string_view unit, std::string_view description = "",
                  SourcePlace where = SourcePlace::current()) {
    return add(name, SignalSpec{.unit = unit, .description = description}, where);
  }
  // The owner gives a signal up before it is rebuilt: the slot keeps its value for the readers
  // until the next declaration of the name binds to it again (with that declaration's spec).
  void release(const Signal& signal);

  // A signal the reader can do without (it says what it does then); nullopt when undeclared.
  std::optional<SignalId> find(std::string_view name) const;
  // A signal the reader needs: an unknown name throws InputError naming it and the nearest
  // declared names.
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
