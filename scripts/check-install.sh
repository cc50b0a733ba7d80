#!/bin/bash
# Checks that cabsim is installable and self-contained (used by CI after the tests):
# 1. `cmake --install` into a temporary prefix, copied to a second folder and the first removed,
#    so nothing can be found through the build tree; from a third folder, with the source tree
#    hidden under an empty mount where the machine allows a mount namespace, the default
#    session (`run --fast --duration 5`, its log byte-identical to the build tree's) and `list`.
# 2. `cpack -G DEB`: the package's control data (name, declared library dependencies) and contents;
#    with CABSIM_CHECK_DEB_INSTALL=1 (root or sudo) it is also installed with apt-get, runs the default
#    session from another folder as /usr/bin/cabsim, and is removed again.
# Usage: bash scripts/check-install.sh [BUILD_DIR]   (default build/, configured and built)
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
build=$(realpath "${1:-build}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "check-install: FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$work/stage" >"$work/install.out"
cp -a "$work/stage" "$work/moved"
rm -rf "$work/stage"
cabsim="$work/moved/bin/cabsim"
for d in content/scenarios content/console shaders calibration; do
  [ -d "$work/moved/share/cabsim/$d" ] || fail "share/cabsim/$d not installed"
done
! grep -qF "$src" "$cabsim" || fail "the installed cabsim still holds the source path $src"
mkdir "$work/elsewhere"
# The source tree (and the build folder in it) out of the way while the installed cabsim runs: an
# empty file system mounted over it in a mount namespace of its own, where the machine allows one
# (root, or unprivileged user namespaces); elsewhere only the moved prefix proves it.
hide=()
if unshare -m --map-root-user true 2>/dev/null || unshare -m true 2>/dev/null; then
  [ "$(id -u)" = 0 ] && hide=(unshare -m) || hide=(unshare -m --map-root-user)
  hide+=(bash -c 'mount -t tmpfs tmpfs "$0" && exec "$@"' "$src")
  "${hide[@]}" test ! -e "$src/CMakeLists.txt" || fail "could not hide the source tree $src"
else
  echo "check-install: note: no mount namespace here, the source tree stays visible"
fi
(cd "$work/elsewhere" && "${hide[@]}" "$cabsim" run --fast --duration 5 --log installed.csv --summary s.json >out 2>err) ||
  fail "installed run: $(cat "$work/elsewhere/err")"
(cd "$work" && "$build/cabsim" run --fast --duration 5 --log built.csv --summary b.json >/dev/null 2>&1) ||
  fail "build-tree run failed"
cmp "$work/elsewhere/installed.csv" "$work/built.csv" || fail "the installed session's log differs from the build tree's"
(cd "$work/elsewhere" && "${hide[@]}" "$cabsim" list vehicles >vehicles.json) || fail "installed list vehicles"
grep -q '"light_utility_4x4"' "$work/elsewhere/vehicles.json" || fail "list vehicles: $(cat "$work/elsewhere/vehicles.json")"
echo "check-install: prefix moved to $work/moved${hide:+, the source tree hidden}: default session (log as the build tree's) and list vehicles passed"

(cd "$build" && cpack -G DEB -B "$work/deb" >"$work/cpack.out") || fail "cpack: $(cat "$work/cpack.out")"
deb=$(ls "$work"/deb/cabsim_*.deb)
dpkg-deb --info "$deb" >"$work/info"
grep -q '^ Package: cabsim$' "$work/info" || fail "package name: $(cat "$work/info")"
depends=$(sed -n 's/^ Depends: //p' "$work/info")
for lib in libbullet libopenal libc6 libstdc++6 libpng librsvg2 libcairo2; do
  grep -q "$lib" <<<"$depends" || fail "Depends lacks $lib: $depends"
done
dpkg-deb --contents "$deb" >"$work/contents"
for f in ./usr/bin/cabsim ./usr/share/cabsim/content/scenarios/default.toml ./usr/share/cabsim/shaders/lit.frag \
         ./usr/share/cabsim/calibration/washout.toml ./usr/share/cabsim/content/console/index.html; do
  grep -q " $f\$" "$work/contents" || fail "the package lacks $f"
done
echo "check-install: $(basename "$deb"), $(wc -l <"$work/contents") entries, Depends: $depends"

if [ "${CABSIM_CHECK_DEB_INSTALL:-0}" = 1 ]; then
  sudo=""
  [ "$(id -u)" = 0 ] || sudo=sudo
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q "$deb" >"$work/apt.out" || fail "apt-get install: $(tail -5 "$work/apt.out")"
  (cd "$work/elsewhere" && "${hide[@]}" /usr/bin/cabsim run --fast --duration 5 --log packaged.csv >/dev/null 2>"$work/deb.err") ||
    fail "packaged run: $(cat "$work/deb.err")"
  cmp "$work/elsewhere/packaged.csv" "$work/built.csv" || fail "the packaged session's log differs from the build tree's"
  $sudo apt-get remove -y -q cabsim >/dev/null
  echo "check-install: the package installed with apt-get, ran the default session, and was removed"
fi
