cmake_minimum_required(VERSION 3.25)
project(cabsim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Physics must give the same bits run after run and in replay: no -ffast-math, no FMA
# contraction that could differ between translation units.
add_compile_options(-Wall -Wextra -ffp-contract=off)
# Source file names compiled into the program (the signal table's declaring places, from
# __builtin_FILE) are relative to the source tree: an installed cabsim holds no path of the
# machine it was built on (scripts/check-install.sh checks), and its messages read the same
# wherever it was built.
add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=)
# GCC 12 warns falsely about memcpy overlap inside libstdc++ string concatenation (GCC bug
# 105329); the warning is off for that compiler only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Bullet REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS system)
find_package(PNG REQUIRED)

# The fuzzing configuration (issue 22): clang's libFuzzer targets for every parser, built with
# AddressSanitizer and UBSan from the parser sources alone (not the whole project a second
# time); scripts/fuzz.sh configures, builds and runs it.
option(CABSIM_FUZZ "Build only the libFuzzer targets and the parser sources they read (clang)" OFF)
if(CABSIM_FUZZ)
  set(CABSIM_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  add_subdirectory(tests/fuzz)
  return()
endif()

# The build tree's programs find content/, shaders/ and calibration/ in the source tree this file
# names (sim/core/paths.hpp); an installed cabsim finds them at ../share/cabsim instead.
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/cabsim-data-root.txt CONTENT "${PROJECT_SOURCE_DIR}\n")

# The rooms that a developer may leave out of a build while they are being worked on
# (-DCABSIM_SKIP_ROOMS="render;motion"); the shipped build has them all. This is the one CMake
# list of them: each is a folder (sim/console for the console) with a library cabsim_<room>, and
# where it adds to a session a cabsim_<room>_part (sim/app/rooms.cpp lists the parts in run
# order); the app links what the build has, tests/<room> goes with its room, and so do its
# options on `cabsim run` and `replay`.
set(CABSIM_OPTIONAL_ROOMS motion cab_io calibration render sound console classroom dis)
set(CABSIM_ROOM_DIR_console sim/console)
set(CABSIM_SKIP_ROOMS "" CACHE STRING "Rooms to leave out of this build (of: ${CABSIM_OPTIONAL_ROOMS})")
foreach(room IN LISTS CABSIM_SKIP_ROOMS)
  if(NOT room IN_LIST CABSIM_OPTIONAL_ROOMS)
    message(FATAL_ERROR "CABSIM_SKIP_ROOMS: no room '${room}' may be left out (rooms: ${CABSIM_OPTIONAL_ROOMS})")
  endif()
endforeach()
if("calibration" IN_LIST CABSIM_SKIP_ROOMS AND NOT "render" IN_LIST CABSIM_SKIP_ROOMS)
  message(FATAL_ERROR "CABSIM_SKIP_ROOMS: render draws through calibration's screen geometry; leave out both")
endif()

add_subdirectory(sim)
foreach(room IN LISTS CABSIM_OPTIONAL_ROOMS)
  if(NOT room IN_LIST CABSIM_SKIP_ROOMS)
    if(DEFINED CABSIM_ROOM_DIR_${room})
      add_subdirectory(${CABSIM_ROOM_DIR_${room}})
    else()
      add_subdirectory(${room})
    endif()
  endif()
endforeach()
# The image generator (ig/) links the classroom and the render room; built when both are.
if(TARGET cabsim_classroom AND TARGET cabsim_render_part)
  add_subdirectory(ig)
endif()
add_subdirectory(content)
add_subdirectory(sim/app)

# cmake --install and cpack -G DEB (P/bin/cabsim beside P/share/cabsim).
include(cmake/package.cmake)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
