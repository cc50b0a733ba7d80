#!/bin/bash
# Installs what cabsim needs on Debian 12 (as root, or with sudo), then configures and builds.
# Used by the README's two commands and by CI. Safe to run again: it installs only what is
# missing and rebuilds only what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ make pkg-config
  libbullet-dev libeigen3-dev libopenscenegraph-dev libopenal-dev libboost-dev libboost-system-dev
  libegl-dev libopengl-dev libgl1-mesa-dri libegl-mesa0 libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libpng-dev zlib1g-dev socat sox
  librsvg2-dev libcairo2-dev  # the PNG plots (motion/png_plot.cpp)
  coinor-libipopt-dev  # the reference solver the MPC cueing's QP solver is tested against (tests/motion/test_mpc.cpp)
  libsndfile1-dev libsdl2-dev libavcodec-dev libavformat-dev libavutil-dev libswscale-dev
  libx11-dev xvfb  # the live display's windows (X11); its tests run them on an Xvfb of their own
  clang libclang-rt-14-dev  # libFuzzer and the sanitizers' runtimes (scripts/fuzz.sh)
  libssl-dev openssl  # the console over HTTPS (Boost.Beast over OpenSSL); openssl makes the tests' certificates
  cyclonedds-dev cyclonedds-tools  # the classroom (classroom/): Cyclone DDS, idlc for its IDL types
  curl jq bc  # the station's command-line test reads its HTTP API and times it (tests/classroom/station_cli.sh)
  tshark  # the DIS test (tests/dis/dis_cli.sh): Wireshark's DIS dissector reads the PDUs cabsim sent
  dpkg-dev)  # cpack -G DEB finds the package's library dependencies with dpkg-shlibdeps
if [ "${CABSIM_WITH_BROWSER:-1}" = 1 ]; then
  packages+=(chromium)
  command -v npm >/dev/null || packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" = 0 ] || sudo=sudo
  echo "cabsim setup: installing ${missing[*]}"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The browser test's one npm package (playwright-core drives Debian's chromium).
if [ "${CABSIM_WITH_BROWSER:-1}" = 1 ] && [ ! -d tests/console/node_modules/playwright-core ]; then
  (cd tests/console && npm ci --no-audit --no-fund --loglevel=error)
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
