# motion: washout, Stewart kinematics, safety envelope, platform links, and their subcommands.
# The engineers' plots are a library of their own: the PNG brings librsvg and cairo (with GLib),
# which nothing else in motion/ may depend on (motion/ depends only on sim/core).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLOT_RENDERING REQUIRED IMPORTED_TARGET GLOBAL librsvg-2.0 cairo)
add_library(cabsim_motion_plot svg_plot.cpp png_plot.cpp)
target_link_libraries(cabsim_motion_plot PUBLIC cabsim_core PRIVATE PkgConfig::PLOT_RENDERING)

add_library(cabsim_motion
  settings.cpp stewart.cpp filters.cpp washout.cpp envelope.cpp cueing.cpp
  link_protocol.cpp link.cpp moog.cpp motion_component.cpp outsim_component.cpp offline.cpp vestibular.cpp perceived.cpp qp.cpp mpc.cpp cli.cpp bench_figures.cpp)
target_link_libraries(cabsim_motion PUBLIC cabsim_core Eigen3::Eigen Boost::headers Boost::system
  nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads PRIVATE cabsim_motion_plot)

# What the motion room adds to a session (sim/app/session_parts.cpp lists it): the glue to the
# session, in a library of its own so that cabsim_motion depends on sim/core only.
add_library(cabsim_motion_part session_part.cpp)
target_link_libraries(cabsim_motion_part PUBLIC cabsim_session PRIVATE cabsim_motion CLI11::CLI11)
