add_subdirectory(core)
add_subdirectory(terrain)
add_subdirectory(vehicle)
add_subdirectory(session)
# sim/console is an optional room: the top-level CMakeLists.txt adds it with the others.
