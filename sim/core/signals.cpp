#include "sim/core/signals.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sim/core/error.hpp"

namespace cabsim {

bool SignalTable::valid_name(std::string_view name) {
  if (name.empty() || name.front() == '/' || name.back() == '/') return false;
  char previous = '/';
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '/';
    if (!ok) return false;
    if (c == '/' && previous == '/') return false;
    previous = c;
  }
  return true;
}

Signal SignalTable::add(std::string_view name, const SignalSpec& spec) {
  if (!valid_name(name))
    throw std::invalid_argument("signal name '" + std::string(name) + "' is not lower snake case joined by '/'");
  if (auto existing = find(name)) {
    SignalInfo& info = infos_[*existing];
    if (info.kind != spec.kind)
      throw std::invalid_argument("signal '" + std::string(name) + "' re-declared with another kind");
    info.access = spec.access;
    info.min = spec.min;
    info.max = spec.max;
    return Signal(&values_[*existing]);
  }
  const auto id = static_cast<SignalId>(values_.size());
  values_.push_back(spec.initial);
  infos_.push_back(SignalInfo{std::string(name), std::string(spec.unit), spec.kind, spec.access, spec.min,
                              spec.max, std::string(spec.description)});
  index_.emplace(std::string(name), id);
  return Signal(&values_.back());
}

std::optional<SignalId> SignalTable::find(std::string_view name) const {
  auto it = index_.find(std::string(name));
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

SignalId SignalTable::resolve(std::string_view name) const {
  if (auto id = find(name)) return *id;
  std::vector<std::string> all = names();
  const std::string near = nearest_name(std::string(name), all);
  throw InputError("unknown signal '" + std::string(name) + "'" +
                   (near.empty() ? "" : " (did you mean '" + near + "'?)"));
}

std::string SignalTable::try_set(SignalId id, double value) {
  if (id >= infos_.size()) return "no such signal";
  const SignalInfo& info = infos_[id];
  if (info.access != SignalAccess::writable) return "signal '" + info.name + "' is read-only";
  if (!std::isfinite(value)) return "value for '" + info.name + "' must be finite";
  if (value < info.min || value > info.max) {
    std::ostringstream s;
    s << "value " << value << " for '" << info.name << "' is out of range; allowed range [" << info.min << ", "
      << info.max << "]";
    return s.str();
  }
  if (info.kind != SignalKind::real && value != std::floor(value))
    return "signal '" + info.name + "' takes whole numbers";
  values_[id] = value;
  return {};
}

std::vector<std::string> SignalTable::names() const {
  std::vector<std::string> out;
  out.reserve(infos_.size());
  for (const auto& i : infos_) out.push_back(i.name);
  return out;
}

}  // namespace cabsim
