#pragma once
// The byte pipe under a cab link: a serial port (8N1, settable baud) or a UDP socket, served by
// one Boost.Asio io_context thread. It only moves bytes; the line protocol sits above it.
//
// URIs (CONTRACT): `udp:HOST:PORT`, `serial:DEVICE`, `serial:DEVICE@BAUD` (default 115200).
// UDP has two ends: the simulator *listens* on HOST:PORT and answers whoever sent to it last;
// a cab (or `cabsim cab-sim`) *connects*, sending to HOST:PORT from a port of its own.
// A serial port that fails (a USB adapter pulled) is closed and re-opened every
// reopen_interval_s until the device is back, without the owner doing anything.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace boost::asio {
class io_context;
}

namespace cabsim::cab {

struct LinkUri {
  enum class Kind { udp, serial };
  Kind kind = Kind::udp;
  std::string host;              // udp
  std::uint16_t port = 0;        // udp; 0 lets a listener take any free port
  std::string device;            // serial
  unsigned baud = 115200;        // serial
  std::string text;              // as given, for messages
};

// Throws InputError naming the accepted forms.
LinkUri parse_link_uri(const std::string& uri);

enum class UdpRole { listen, connect };

struct TransportDef {
  UdpRole udp_role = UdpRole::listen;
  double reopen_interval_s = 0.5;
  std::size_t max_queued_writes = 16;  // older unsent lines are dropped first
};

class LinkTransport {
public:
  using OnBytes = std::function<void(const char* data, std::size_t size)>;
  using OnOpen = std::function<void(bool open)>;

  // Opens the port or socket now: a device that cannot be opened, a bad baud rate or an address
  // that does not resolve or bind throws InputError. Callbacks run on the I/O thread.
  LinkTransport(const LinkUri& uri, TransportDef def, OnBytes on_bytes, OnOpen on_open = {});
  ~LinkTransport();
  LinkTransport(const LinkTransport&) = delete;
  LinkTransport& operator=(const LinkTransport&) = delete;

  // For owners that add their own timers before start().
  boost::asio::io_context& context();
  void start();  // starts the I/O thread
  void stop();   // stops and joins it (also done by the destructor)

  // Queues bytes for sending; callable from any thread. Over UDP a listener sends nothing until
  // some peer has sent to it.
  void send(std::string bytes);

  std::uint16_t local_port() const;  // UDP: the bound port (0 for serial)
  const LinkUri& uri() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cabsim::cab
