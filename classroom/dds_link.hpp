#pragma once
// The classroom on Cyclone DDS: one domain participant per process, the classroom's name as the
// DDS partition, four topics (classroom.idl):
//   cabsim_EntityState    each cab's motion every external step    best effort, keep last 1
//   cabsim_SessionRecord  each cab's session (trainee, state ...)  reliable, transient local
//   cabsim_ScoringEvent   each scoring event as it happens         reliable, keep last 64
//   cabsim_Command        the station's pause/resume/estop         reliable, keep last 16
// A process does not read its own samples (ignore-local). Nothing here blocks: take_*() return
// what has arrived since the last call. Cyclone reads CYCLONEDDS_URI for its configuration (the
// network interface; the tests name the loopback `lo`).
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "classroom/samples.hpp"

namespace cabsim::classroom {

// Cyclone refused to start (no usable network interface, a bad CYCLONEDDS_URI, a domain id out
// of range): the message is Cyclone's, with what was being made.
class LinkError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

struct LinkOptions {
  std::string classroom;    // the DDS partition
  std::uint32_t domain = 0; // the DDS domain id (0 .. 232)
  // Entity states kept per cab until taken: a cab needs only the latest (1); an image generator
  // that draws every Nth sample keeps more, so none is overwritten while it draws a frame.
  std::int32_t state_history = 1;
};

// A cab's session record that is gone: its writer left (the cab's process ended or was killed
// and its lease ran out) or disposed of it.
struct Departure {
  std::string cab_id;
  std::uint64_t writer = 0;
};

class ClassroomLink {
public:
  explicit ClassroomLink(const LinkOptions& options);
  ~ClassroomLink();
  ClassroomLink(const ClassroomLink&) = delete;
  ClassroomLink& operator=(const ClassroomLink&) = delete;

  void publish(const EntityState& s);
  void publish(const SessionRecord& r);
  void publish(const ScoringEvent& e);
  void publish(const Command& c);

  std::vector<Received<EntityState>> take_entity_states();
  std::vector<Received<SessionRecord>> take_session_records();
  std::vector<Received<ScoringEvent>> take_scoring_events();
  std::vector<Received<Command>> take_commands();
  // Session records whose cab has gone since the last call (from take_session_records' reader).
  std::vector<Departure> take_departures();

  // Samples this process's writers could not send (Cyclone's error for each, counted).
  std::uint64_t write_errors() const { return write_errors_; }

  const LinkOptions& options() const { return options_; }

private:
  struct Entities;
  LinkOptions options_;
  std::unique_ptr<Entities> dds_;
  std::vector<Departure> departures_;
  std::uint64_t write_errors_ = 0;
};

// The wall clock, ns since the Unix epoch, as the samples carry it.
std::int64_t unix_now_ns();

}  // namespace cabsim::classroom
