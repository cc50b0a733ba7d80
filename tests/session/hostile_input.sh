#!/bin/bash
# Regressions of issue 22 through the command line: inputs that hung or answered outside the
# error format. Each must end at once with exit 2 and one line "cabsim: error: FILE...: what".
set -u
cabsim="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
source "$(dirname "$0")/../common/expect_error.sh"  # fail, expect_error

# Not regular files: read for ever before.
expect_error "cabsim: error: /dev/zero: cannot read file: not a regular file" run --fast --duration 1 --scenario /dev/zero
expect_error "cabsim: error: /dev/zero: cannot read recording: not a regular file" replay /dev/zero
mkfifo "$dir/fifo.toml"
expect_error "fifo.toml: cannot read file: not a regular file" run --fast --duration 1 --scenario "$dir/fifo.toml"

# washout --in over a span of 1e7 s stepped through every dt of it.
# (A build without the motion room has no washout; `washout --help` there prints the main help.)
if "$cabsim" --help | grep -qE "^ +washout "; then
  printf 't,fx,fy,fz,p,q,r\n0,0,0,9.81,0,0,0\n10000000,0,0,9.81,0,0,0\n' >"$dir/span.csv"
  expect_error "span.csv:3:1: time 10000000 is more than the limit of 36000 s after the first row's" washout --in "$dir/span.csv"
fi

# A recording whose header has a wrong JSON type (its CRC made right again) answered with
# "[json.exception.type_error.302] ...".
(cd "$dir" && "$cabsim" run --fast --headless --duration 0.2 --record r.cbrec >/dev/null 2>&1) || fail "could not record a session"
python3 - "$dir/r.cbrec" "$dir/bad.cbrec" <<'PY' || fail "could not rewrite the recording"
import json, struct, sys, zlib
data = open(sys.argv[1], 'rb').read()
kind, length = struct.unpack_from('<II', data, 8)
assert kind == 1, kind
header = json.loads(data[16:16 + length])
header['log_columns'] = 'not a list'
header['input_sampling'] = 7
body = json.dumps(header).encode()
chunk = struct.pack('<II', 1, len(body)) + body
out = data[:8] + chunk + struct.pack('<I', zlib.crc32(chunk)) + data[16 + length + 4:]
open(sys.argv[2], 'wb').write(out)
PY
expect_error "bad.cbrec: malformed recording: " replay "$dir/bad.cbrec"
echo "hostile input: all passed"
