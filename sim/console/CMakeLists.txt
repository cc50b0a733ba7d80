# The instructor console: an HTTP + WebSocket server (Boost.Beast, one port) on its own
# io_context thread, the component that hands it the signal table each external step, and the
# review of recordings (a replay of the session on a worker thread).
# HTTPS/WSS when given a certificate (Boost.Beast over OpenSSL); the token compared by digest.
find_package(OpenSSL REQUIRED)
add_library(cabsim_console console_server.cpp console_component.cpp console_map.cpp console_protocol.cpp
                           console_review.cpp console_files.cpp session_console.cpp session_part.cpp)
target_link_libraries(cabsim_console
  PUBLIC cabsim_core cabsim_terrain cabsim_vehicle cabsim_session nlohmann_json::nlohmann_json Boost::system
         Threads::Threads PRIVATE CLI11::CLI11 OpenSSL::SSL OpenSSL::Crypto)
