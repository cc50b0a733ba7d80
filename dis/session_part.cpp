#include "dis/session_part.hpp"

#include <array>
#include <iostream>
#include <optional>
#include <string>

#include <boost/asio.hpp>
#include <CLI/CLI.hpp>

#include "dis/entities.hpp"
#include "dis/entity_bodies.hpp"
#include "dis/entity_types.hpp"
#include "dis/sender.hpp"
#include "sim/core/error.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"
#include "sim/vehicle/vehicle.hpp"

namespace cabsim::dis {

namespace {
namespace asio = boost::asio;
using asio::ip::udp;

// Datagrams taken from the socket in one step at most; more wait in the kernel's buffer for the
// next step (none is lost to a burst).
constexpr int kMaxDatagramsPerStep = 256;
// Larger than any entity state PDU with its articulation records (255 x 16 + 144 bytes).
constexpr std::size_t kDatagramBytes = 8192;
// The acceleration sent at most (about 50 g; the decoder takes up to 1000 m/s^2).
constexpr double kMaxSentAccelerationMps2 = 500.0;

struct DisOptions {
  std::string target;  // udp:ADDR:PORT
  int exercise = 1, site = 1, application = 1, entity = 1;
  SendThresholds thresholds;
};

// "udp:ADDR:PORT" -> the endpoint; an InputError naming the option otherwise.
udp::endpoint parse_target(const std::string& s) {
  const std::string usage = "--dis: '" + s.substr(0, 80) + "' is not udp:ADDR:PORT (ADDR an IPv4 address, PORT 1..65535)";
  if (s.rfind("udp:", 0) != 0) throw InputError(usage);
  const std::string rest = s.substr(4);
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= rest.size()) throw InputError(usage);
  const std::string port_text = rest.substr(colon + 1);
  if (port_text.size() > 5 || port_text.find_first_not_of("0123456789") != std::string::npos) throw InputError(usage);
  const int port = std::stoi(port_text);
  if (port < 1 || port > 65535) throw InputError(usage);
  boost::system::error_code ec;
  const asio::ip::address address = asio::ip::make_address(rest.substr(0, colon), ec);
  if (ec || !address.is_v4()) throw InputError(usage);
  return {address, static_cast<unsigned short>(port)};
}

std::string hex_of(const std::uint8_t* p, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    out += digits[p[k] >> 4];
    out += digits[p[k] & 15];
  }
  return out;
}

// A recorded datagram back to bytes; nullopt for what no recording of cabsim's holds.
std::optional<std::vector<std::uint8_t>> bytes_of(const std::string& hex) {
  if (hex.size() % 2 != 0 || hex.size() > 2 * kDatagramBytes) return std::nullopt;
  std::vector<std::uint8_t> out;
  out.reserve(hex.size() / 2);
  const auto nibble = [](char c) { return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1; };
  for (std::size_t k = 0; k < hex.size(); k += 2) {
    const int hi = nibble(hex[k]), lo = nibble(hex[k + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out.push_back(static_cast<std::uint8_t>(hi << 4 | lo));
  }
  return out;
}

// The UDP socket: bound to PORT on every interface (reusable, so several simulators on one host
// can share an exercise's port), sending to ADDR:PORT (broadcast allowed; a multicast ADDR is
// joined). Only the simulation thread uses it: non-blocking reads once a step, sends.
class DisSocket {
public:
  explicit DisSocket(const udp::endpoint& target) : target_(target), socket_(io_) {
    boost::system::error_code ec;
    socket_.open(udp::v4(), ec);
    if (!ec) socket_.set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) socket_.set_option(asio::socket_base::broadcast(true), ec);
    if (!ec) socket_.bind(udp::endpoint(asio::ip::address_v4::any(), target.port()), ec);
    if (!ec && target.address().is_multicast()) socket_.set_option(asio::ip::multicast::join_group(target.address()), ec);
    if (!ec) socket_.non_blocking(true, ec);
    if (ec)
      throw RuntimeFailure("--dis: cannot open UDP port " + std::to_string(target.port()) + " for " +
                           target.address().to_string() + ": " + ec.message());
  }

  // The datagrams waiting now, as hex.
  nlohmann::json take() {
    nlohmann::json out = nlohmann::json::array();
    std::array<std::uint8_t, kDatagramBytes> buffer{};
    for (int k = 0; k < kMaxDatagramsPerStep; ++k) {
      udp::endpoint from;
      boost::system::error_code ec;
      const std::size_t n = socket_.receive_from(asio::buffer(buffer), from, 0, ec);
      if (ec == asio::error::would_block || ec == asio::error::try_again) break;
      if (ec) {
        note("cabsim: dis: receive: " + ec.message());
        break;
      }
      out.push_back(hex_of(buffer.data(), n));
    }
    return out;
  }

  bool send(const std::vector<std::uint8_t>& pdu) {
    boost::system::error_code ec;
    socket_.send_to(asio::buffer(pdu), target_, 0, ec);
    if (ec) note("cabsim: dis: send to " + target_.address().to_string() + ":" + std::to_string(target_.port()) + ": " + ec.message() +
                 " (counted in the summary's dis.send_errors)");
    return !ec;
  }

private:
  void note(const std::string& line) {
    if (!noted_) std::cerr << line << "\n";
    noted_ = true;
  }
  asio::io_context io_;
  udp::endpoint target_;
  udp::socket socket_;
  bool noted_ = false;
};

// The own cab's entity state, each external step: sent when the policy says so.
class DisSender final : public Component {
public:
  DisSender(session::Session& s, DisSocket& socket, const DisOptions& o, const LocalFrame& frame)
      : session_(s), socket_(socket), frame_(frame), policy_(o.thresholds), heartbeat_s_(o.thresholds.heartbeat_s) {
    pdu_.exercise = static_cast<std::uint8_t>(o.exercise);
    pdu_.id = {static_cast<std::uint16_t>(o.site), static_cast<std::uint16_t>(o.application), static_cast<std::uint16_t>(o.entity)};
    pdu_.force = static_cast<std::uint8_t>(Force::friendly);
    pdu_.type = entity_type_of(s.vehicle_kind());
    pdu_.marking = "CABSIM";
    const SignalTable& t = s.signals();
    for (const char* n : {"vehicle/x", "vehicle/y", "vehicle/z", "vehicle/vx", "vehicle/vy", "vehicle/vz", "vehicle/p", "vehicle/q",
                          "vehicle/r", "vehicle/roll", "vehicle/pitch", "vehicle/yaw", "input/brake", "engine/running"})
      ids_.push_back(t.resolve(n));
  }

  void on_external_step(const StepContext& ctx) override {
    OwnVehicle v;
    v.position_m = {value(X), value(Y), value(Z)};
    v.velocity_mps = {value(VX), value(VY), value(VZ)};
    // The world acceleration from the velocity's change over the step (the vehicle publishes
    // specific force in its own frame).
    if (last_t_ && ctx.time_s > *last_t_) v.acceleration_mps2 = (v.velocity_mps - last_v_) / (ctx.time_s - *last_t_);
    last_v_ = v.velocity_mps;
    last_t_ = ctx.time_s;
    v.rates_rad_s = {value(P), value(Q), value(R)};
    v.roll_rad = value(ROLL);
    v.pitch_rad = value(PITCH);
    v.yaw_rad = value(YAW);
    if (!v.position_m.allFinite() || !v.velocity_mps.allFinite() || !v.acceleration_mps2.allFinite()) return;  // diverged
    // A hit gives a step's velocity change as an acceleration no receiver should extrapolate.
    if (v.acceleration_mps2.norm() > kMaxSentAccelerationMps2) v.acceleration_mps2 *= kMaxSentAccelerationMps2 / v.acceleration_mps2.norm();
    const KinematicState truth = to_dis(frame_, v);
    if (!policy_.due(truth, ctx.time_s)) return;
    fill_kinematics(truth, pdu_);
    pdu_.timestamp = dis_timestamp(ctx.time_s);
    // SISO-REF-010 land platform appearance: bit 14 brake lights, bit 22 power plant on.
    pdu_.appearance = (value(BRAKE) > 0.05 ? 1u << 14 : 0u) | (value(ENGINE) != 0.0 ? 1u << 22 : 0u);
    bytes_ = encode(pdu_);
    // What the receivers dead-reckon from is what the PDU carries (floats), not the doubles.
    const Decoded own = decode(bytes_.data(), bytes_.size());
    if (!own.pdu) return;  // never sends what a receiver would drop (off the Earth: a bad georeference)
    policy_.sent(kinematics_of(*own.pdu), ctx.time_s);
    paused_s_ = 0.0;
    send();
  }

  // Simulation time stands still, the others still want the heartbeat: the last PDU again.
  void on_paused(const StepContext& ctx) override {
    paused_s_ += ctx.dt_s;
    if (bytes_.empty() || paused_s_ < heartbeat_s_) return;
    paused_s_ = 0.0;
    send();
  }

  void send() {
    if (socket_.send(bytes_))
      ++sent_;
    else
      ++send_errors_;
  }
  std::uint64_t sent() const { return sent_; }
  std::uint64_t send_errors() const { return send_errors_; }

private:
  enum { X, Y, Z, VX, VY, VZ, P, Q, R, ROLL, PITCH, YAW, BRAKE, ENGINE };
  double value(int k) const { return session_.signals().value(ids_[static_cast<std::size_t>(k)]); }
  session::Session& session_;
  DisSocket& socket_;
  LocalFrame frame_;
  SendPolicy policy_;
  EntityStatePdu pdu_;
  std::vector<SignalId> ids_;
  Eigen::Vector3d last_v_ = Eigen::Vector3d::Zero();
  std::optional<double> last_t_;
  std::vector<std::uint8_t> bytes_;  // the last PDU sent
  double heartbeat_s_, paused_s_ = 0.0;
  std::uint64_t sent_ = 0, send_errors_ = 0;
};

nlohmann::json drops_json(const DropCounts& d) {
  return {{"truncated", d.truncated},
          {"length_mismatch", d.length_mismatch},
          {"wrong_version", d.wrong_version},
          {"not_entity_state", d.not_entity_state},
          {"implausible", d.implausible}};
}

// The marking as text a JSON file can hold: printable ASCII, anything else as '?'.
std::string printable_marking(const std::string& m) {
  std::string out;
  for (char c : m) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return out;
}

nlohmann::json entities_json(const std::vector<EntityReport>& entities) {
  nlohmann::json out = nlohmann::json::array();
  for (const EntityReport& e : entities)
    out.push_back({{"id", {e.id.site, e.id.application, e.id.entity}},
                   {"vehicle", e.vehicle_kind},
                   {"marking", printable_marking(e.marking)},
                   {"pdus", e.pdus},
                   {"in_world", e.in_world},
                   {"x", e.pose[0]},
                   {"y", e.pose[1]},
                   {"z", e.pose[2]},
                   {"yaw", e.pose[5]}});
  return out;
}

class DisPart final : public session::SessionPart {
public:
  void add_options(CLI::App& run, CLI::App&) override {
    run.add_option("--dis", o_.target, "Take part in a DIS exercise: Entity State PDUs (IEEE 1278.1-2012) to and from udp:ADDR:PORT");
    run.add_option("--dis-exercise", o_.exercise, "The DIS exercise id (1..255)")->check(CLI::Range(1, 255));
    run.add_option("--dis-site", o_.site, "This cab's DIS site id (1..65534)")->check(CLI::Range(1, 65534));
    run.add_option("--dis-app", o_.application, "This cab's DIS application id (1..65534)")->check(CLI::Range(1, 65534));
    run.add_option("--dis-position-threshold", o_.thresholds.position_m,
                   "Send when the dead-reckoned position is off by more than this (m, 0..1000; default 1)")
        ->check(CLI::Range(0.0, 1000.0));
    run.add_option("--dis-orientation-threshold", o_.thresholds.orientation_deg,
                   "Send when the dead-reckoned orientation is off by more than this (deg, 0..180; default 3)")
        ->check(CLI::Range(0.0, 180.0));
    run.add_option("--dis-heartbeat", o_.thresholds.heartbeat_s, "Send at least this often (s, 0.01..60; default 5)")
        ->check(CLI::Range(0.01, 60.0));
  }

  void attach(session::Session& s, const session::SessionRequest& request, session::SessionOffers&) override {
    table_ = nullptr;
    sender_ = nullptr;
    const terrain::GeoReference& g = s.terrain().def().georeference;
    const LocalFrame frame({g.lat_deg, g.lon_deg, g.alt_m});
    if (request.replay()) {
      const nlohmann::json& h = request.replaying->header;
      if (h.contains("dis")) attach_replay(s, h["dis"], frame);
      return;
    }
    if (o_.target.empty()) return;
    const udp::endpoint target = parse_target(o_.target);
    if (!socket_) socket_ = std::make_unique<DisSocket>(target);  // one for the command: a console's reset keeps it
    add_table(s, frame);
    sender_ = &s.manager().add_component<DisSender>(s, *socket_, o_, frame);
    s.annotate_recording("dis", {{"target", o_.target},
                                 {"exercise", o_.exercise},
                                 {"site", o_.site},
                                 {"app", o_.application},
                                 {"entity", o_.entity}});
    s.add_arrivals("dis", [this] { return poll(); }, apply_fn(s));
    add_summary(s, o_.target);
    if (!s.options().quiet)
      std::cerr << "cabsim: DIS exercise " << o_.exercise << " on " << o_.target << " as entity " << o_.site << ":"
                << o_.application << ":" << o_.entity << "\n";
  }

private:
  void attach_replay(session::Session& s, const nlohmann::json& d, const LocalFrame& frame) {
    try {
      o_.exercise = d.at("exercise").get<int>();
      o_.site = d.at("site").get<int>();
      o_.application = d.at("app").get<int>();
      o_.entity = d.at("entity").get<int>();
      add_table(s, frame);
      s.add_arrivals("dis", {}, apply_fn(s));
      add_summary(s, d.at("target").get<std::string>());
    } catch (const nlohmann::json::exception& e) {
      throw InputError(std::string("recording header: dis is malformed: ") + e.what());
    }
  }

  void add_table(session::Session& s, const LocalFrame& frame) {
    EntityTableDef def;
    def.own = {static_cast<std::uint16_t>(o_.site), static_cast<std::uint16_t>(o_.application), static_cast<std::uint16_t>(o_.entity)};
    def.exercise = static_cast<std::uint8_t>(o_.exercise);
    table_ = &s.manager().add_game_actor<EntityTable>(def, frame, s.signals(), s.manager().remote_vehicles());
    s.manager().add_game_actor<EntityBodies>(*table_, s.physics(), s.vehicle().chassis());
  }

  nlohmann::json poll() {
    nlohmann::json datagrams = socket_->take();
    if (datagrams.empty()) return nullptr;
    return {{"datagrams", std::move(datagrams)}};
  }

  std::function<void(const nlohmann::json&)> apply_fn(session::Session& s) {
    return [this, &s](const nlohmann::json& body) {
      try {
        for (const auto& d : body.at("datagrams")) {
          const auto bytes = bytes_of(d.get<std::string>());
          if (!bytes) throw std::invalid_argument("a datagram is not hex");
          table_->apply_datagram(bytes->data(), bytes->size(), s.manager().clock().time_s());
        }
      } catch (const std::exception& e) {
        std::cerr << "cabsim: error: dis: a recorded arrival is malformed (" << e.what() << "); skipped\n";
      }
    };
  }

  void add_summary(session::Session& s, const std::string& target) {
    s.add_summary("dis", [this, target] {
      nlohmann::json j = {{"target", target},
                          {"exercise", o_.exercise},
                          {"entity_id", {o_.site, o_.application, o_.entity}},
                          {"entities_seen", table_->entities_seen()},
                          {"pdus_received", table_->pdus_applied()},
                          {"pdus_ignored", table_->ignored_own_or_other_exercise()},
                          {"pdus_dropped", table_->dropped().total()},
                          {"dropped", drops_json(table_->dropped())},
                          {"entities", entities_json(table_->report())}};
      if (sender_) {  // a replay sends nothing
        j["pdus_sent"] = sender_->sent();
        j["send_errors"] = sender_->send_errors();
      }
      return j;
    });
  }

  DisOptions o_;
  std::unique_ptr<DisSocket> socket_;
  EntityTable* table_ = nullptr;
  DisSender* sender_ = nullptr;
};
}  // namespace

std::unique_ptr<session::SessionPart> make_session_part() { return std::make_unique<DisPart>(); }

}  // namespace cabsim::dis
