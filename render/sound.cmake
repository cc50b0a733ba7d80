# The session's sound (OpenAL Soft), a library apart from the image generator: it needs no GL.
# Included from render/CMakeLists.txt.
find_package(OpenAL REQUIRED)

add_library(cabsim_sound
  ${CMAKE_CURRENT_LIST_DIR}/sound_wav.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sound_settings.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sound_component.cpp)
target_include_directories(cabsim_sound SYSTEM PRIVATE ${OPENAL_INCLUDE_DIR})
target_link_libraries(cabsim_sound PUBLIC cabsim_core PRIVATE ${OPENAL_LIBRARY})
target_compile_definitions(cabsim_sound PUBLIC
  CABSIM_SOUNDS_DIR="${PROJECT_SOURCE_DIR}/content/sounds"
  CABSIM_SOUND_SETTINGS="${PROJECT_SOURCE_DIR}/calibration/sound.toml")

# The generator of content/sounds/*.wav (run by hand; its output is shipped).
add_executable(generate_sounds ${PROJECT_SOURCE_DIR}/content/sounds/generate_sounds.cpp)
target_link_libraries(generate_sounds PRIVATE cabsim_sound)
