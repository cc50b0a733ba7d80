#include "sim/core/signals.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sim/core/error.hpp"

namespace cabsim {

namespace {
// A declaration's place relative to the source tree: the compiler gives the path it was handed
// (absolute, or relative to the build folder under ccache's base_dir), so the part up to the
// tree's top and any leading "../" are dropped.
std::string place(const SourcePlace& where) {
  std::string_view file = where.file_name();
  const std::string_view self = SourcePlace::current().file_name();
  const std::string_view own = "sim/core/signals.cpp";
  if (self.ends_with(own)) {
    const std::string_view root = self.substr(0, self.size() - own.size());
    if (!root.empty() && file.starts_with(root)) file.remove_prefix(root.size());
  }
  while (file.starts_with("../") || file.starts_with("./")) file.remove_prefix(file.find('/') + 1);
  return std::string(file) + ":" + std::to_string(where.line_number());
}
}  // namespace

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

Signal SignalTable::add(std::string_view name, const SignalSpec& spec, SourcePlace where) {
  if (!valid_name(name))
    throw std::invalid_argument("signal name '" + std::string(name) + "' is not lower snake case joined by '/'");
  SignalInfo declared{std::string(name), std::string(spec.unit), spec.kind, spec.access, spec.min, spec.max,
                      std::string(spec.description), place(where), false, spec.logged};
  if (auto existing = find(name)) {
    SignalInfo& info = infos_[*existing];
    if (!info.released)
      throw std::logic_error("signal '" + info.name + "' declared twice: at " + declared.declared_at +
                             ", already at " + info.declared_at + " (a signal has one owner; readers resolve it)");
    if (info.kind != spec.kind)
      throw std::logic_error("signal '" + info.name + "' re-declared at " + declared.declared_at +
                             " with another kind than at " + info.declared_at);
    info = std::move(declared);
    values_[*existing] = spec.initial;
    return Signal(&values_[*existing], *existing);
  }
  const auto id = static_cast<SignalId>(values_.size());
  values_.push_back(spec.initial);
  infos_.push_back(std::move(declared));
  index_.emplace(std::string(name), id);
  return Signal(&values_.back(), id);
}

void SignalTable::release(const Signal& signal) {
  if (signal.bound()) infos_.at(signal.id()).released = true;
}

std::optional<SignalId> SignalTable::find(std::string_view name) const {
  auto it = index_.find(std::string(name));
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

SignalId SignalTable::resolve(std::string_view name) const {
  if (auto id = find(name)) return *id;
  throw InputError("unknown signal '" + std::string(name) + "': no component declares it" +
                   did_you_mean(std::string(name), names(), 3));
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
