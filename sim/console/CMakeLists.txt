# The instructor console: an HTTP + WebSocket server (Boost.Beast, one port) on its own
# io_context thread, and the component that hands it the signal table each external step.
add_library(cabsim_console console_server.cpp console_component.cpp console_map.cpp console_protocol.cpp)
target_link_libraries(cabsim_console
  PUBLIC cabsim_core cabsim_terrain nlohmann_json::nlohmann_json Boost::system Threads::Threads)
