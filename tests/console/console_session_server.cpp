// A real session (the default scenario, its virtual driver, paced in real time) with the
// instructor console on an ephemeral 127.0.0.1 port: the server of the browser test, wired the
// way the application wires it. Prints "CONSOLE_URL <url>" once listening; ends when stdin
// closes or after --duration seconds.
#include <iostream>
#include <string>
#include <thread>

#include "sim/console/console_component.hpp"
#include "sim/console/console_map.hpp"
#include "sim/console/console_server.hpp"
#include "sim/core/error.hpp"
#include "sim/session/session.hpp"

int main(int argc, char** argv) {
  using namespace cabsim;
  try {
    session::SessionOptions o;
    o.duration_s = argc > 1 ? std::stod(argv[1]) : 300.0;
    o.quiet = true;
    session::Session s(o);

    console::ConsoleOptions co;
    co.map_json = console::terrain_map_json(s.terrain()).dump();
    console::CommandSink sink;
    sink.set = [&s](const std::string& name, double v) { s.request_set(name, v); };
    sink.stop = [&s] { s.request_stop(); };
    console::ConsoleServer server(co, sink);
    server.start();
    s.manager().add_component<console::ConsoleComponent>(s.signals(), server);
    std::cout << "CONSOLE_URL " << server.url() << std::endl;

    std::thread([&s] {
      std::string line;
      while (std::getline(std::cin, line)) {
      }
      s.request_stop();
    }).detach();
    s.run();
    server.stop();
    return 0;
  } catch (const InputError& e) {
    std::cerr << "console_session_server: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "console_session_server: " << e.what() << "\n";
    return 1;
  }
}
