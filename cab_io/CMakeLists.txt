# cab_io: the cab's hardware link ($CABIN in, $CABOUT and OutGauge out), its calibration and the
# cab-sim / calibrate inputs tools; the desk's game controllers, wheels and keyboard through SDL2
# (calibrate controller). Depends only on sim/core (ARCHITECTURE).
find_package(SDL2 REQUIRED CONFIG)  # Debian's libsdl2-dev ships its CMake config
add_library(cabsim_cab_io
  cab_protocol.cpp input_calibration.cpp link_transport.cpp cab_link.cpp cab_input_source.cpp
  outgauge.cpp cab_output_component.cpp cab_tools.cpp
  controller_mapping.cpp controller_link.cpp controller_input_source.cpp controller_feedback.cpp controller_tools.cpp
  cli.cpp)
target_link_libraries(cabsim_cab_io PUBLIC cabsim_core CLI11::CLI11 PRIVATE Boost::system Threads::Threads SDL2::SDL2)

# What the cab room adds to a session (sim/app/session_parts.cpp lists it): the glue to the
# session, in a library of its own so that cabsim_cab_io depends on sim/core only.
add_library(cabsim_cab_io_part session_part.cpp)
target_link_libraries(cabsim_cab_io_part PUBLIC cabsim_session PRIVATE cabsim_cab_io CLI11::CLI11)
