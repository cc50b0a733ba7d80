# sound/: the session's sound (OpenAL Soft), a room of its own: it needs no GL. It reads the
# vehicle's definition (the engine's rpm range, the wheels) and the signal table.
find_package(OpenAL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)  # WAV files (Debian libsndfile1-dev)

add_library(cabsim_sound sound_wav.cpp sound_settings.cpp sound_component.cpp)
target_include_directories(cabsim_sound SYSTEM PRIVATE ${OPENAL_INCLUDE_DIR})
target_link_libraries(cabsim_sound PUBLIC cabsim_core cabsim_vehicle PRIVATE ${OPENAL_LIBRARY} PkgConfig::SNDFILE)

# The generator of content/sounds/*.wav (run by hand; its output is shipped).
add_executable(generate_sounds ${PROJECT_SOURCE_DIR}/content/sounds/generate_sounds.cpp)
target_link_libraries(generate_sounds PRIVATE cabsim_sound)

# What the sound adds to a session (sim/app/session_parts.cpp lists it).
add_library(cabsim_sound_part session_part.cpp)
target_link_libraries(cabsim_sound_part PUBLIC cabsim_session PRIVATE cabsim_sound CLI11::CLI11)
