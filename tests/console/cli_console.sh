#!/bin/bash
# The console's command-line options (sim/console/session_part.cpp) in a real `cabsim run`:
# the token from a file or from CABSIM_CONSOLE_TOKEN is never printed and never on the command
# line; --console-token still works, with a note that ps shows it; HTTPS with a certificate made
# here (openssl req), checked with openssl s_client; bad TLS options are one error line, exit 2.
# Usage: cli_console.sh CABSIM
set -u
cabsim=$(realpath "$1")
source "$(dirname "$0")/../common/expect_error.sh"  # fail, expect_error
dir=$(mktemp -d)
cd "$dir" || exit 1  # the sessions' default output folder goes here
pid=
trap '[ -n "$pid" ] && kill "$pid" 2>/dev/null; rm -rf "$dir"' EXIT

openssl req -x509 -newkey rsa:2048 -nodes -subj /CN=localhost -days 1 -keyout "$dir/key.pem" -out "$dir/cert.pem" \
  2>/dev/null || fail "openssl req could not make a certificate"
token=file-token-$RANDOM$RANDOM
echo "$token" >"$dir/token"
chmod 600 "$dir/token"

# A port of our own: the first that binds among a few random ones.
start() {  # start ARGS...: a real-time session with the console; sets pid and port
  for _ in 1 2 3 4 5; do
    port=$((20000 + RANDOM % 30000))
    # The last start's files go first: the new process truncates them only once it runs, and a
    # look before that found the last one's "console at" line (the test failed now and then).
    rm -f "$dir/out" "$dir/err"
    "$cabsim" run --duration 20 --console "$port" "$@" >"$dir/out" 2>"$dir/err" &
    pid=$!
    for _ in $(seq 100); do
      grep -q "console at" "$dir/out" 2>/dev/null && return 0
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    wait "$pid" 2>/dev/null
    pid=
    grep -q "cannot listen" "$dir/err" || fail "'run --console $port $*' did not start: $(cat "$dir/err")"
  done
  fail "no free port"
}
stop() { kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null; pid=; }
https_get() {  # https_get PATH [TOKEN]: the status line of GET PATH over TLS, the certificate verified
  printf 'GET %s HTTP/1.1\r\nHost: localhost\r\nAuthorization: Bearer %s\r\nConnection: close\r\n\r\n' "$1" "${2:-}" |
    timeout 10 openssl s_client -quiet -connect "127.0.0.1:$port" -servername localhost -verify_return_error \
      -CAfile "$dir/cert.pem" -verify_hostname localhost 2>/dev/null | head -1 | tr -d '\r'
}

# The token from a file, over HTTPS.
start --console-token-file "$dir/token" --console-tls-cert "$dir/cert.pem" --console-tls-key "$dir/key.pem"
grep -qx "cabsim: console at https://127.0.0.1:$port/ (token from $dir/token)" "$dir/out" ||
  fail "the console line: $(cat "$dir/out")"
grep -q "$token" "$dir/out" "$dir/err" && fail "the token was printed"
grep -q "can be read by other users" "$dir/err" && fail "a note on a chmod 600 token file"
tr '\0' ' ' <"/proc/$pid/cmdline" | grep -q "$token" && fail "the token is on the command line"
[ "$(https_get /api/signals "$token")" = "HTTP/1.1 200 OK" ] || fail "HTTPS with the file's token: '$(https_get /api/signals "$token")'"
[ "$(https_get /api/signals wrong-token-1)" = "HTTP/1.1 401 Unauthorized" ] || fail "HTTPS with a wrong token"
plain=$(printf 'GET /api/signals HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n' |
  timeout 10 bash -c "exec 3<>/dev/tcp/127.0.0.1/$port; cat >&3; cat <&3" | head -1 | tr -d '\r')
[ "$plain" = "HTTP/1.1 400 Bad Request" ] || fail "plain HTTP on the HTTPS port: '$plain'"
stop

# The token from the environment, plain HTTP (no certificate).
env_token=env-token-$RANDOM$RANDOM
CABSIM_CONSOLE_TOKEN=$env_token start
grep -qx "cabsim: console at http://127.0.0.1:$port/ (token from CABSIM_CONSOLE_TOKEN)" "$dir/out" ||
  fail "the console line: $(cat "$dir/out")"
grep -q "$env_token" "$dir/out" "$dir/err" && fail "the environment's token was printed"
grep -q "reachable from the network" "$dir/err" && fail "a network note for a console on 127.0.0.1"
status=$(printf 'GET /api/signals HTTP/1.1\r\nHost: localhost\r\nAuthorization: Bearer %s\r\nConnection: close\r\n\r\n' "$env_token" |
  timeout 10 bash -c "exec 3<>/dev/tcp/127.0.0.1/$port; cat >&3; cat <&3" | head -1 | tr -d '\r')
[ "$status" = "HTTP/1.1 200 OK" ] || fail "HTTP with the environment's token: '$status'"
stop

# A token file others can read is used, with a note.
chmod 644 "$dir/token"
start --console-token-file "$dir/token"
grep -q "cabsim: note: $dir/token can be read by other users of this machine: chmod 600 it" "$dir/err" ||
  fail "no note on a token file others can read: $(cat "$dir/err")"
stop

# --console-token still works, and says that ps shows it; a made token is printed once.
start --console-token cmdline-token-1
grep -q "note: --console-token can be read by every user" "$dir/err" || fail "no note about ps: $(cat "$dir/err")"
stop
start
grep -qE "^cabsim: console at http://127.0.0.1:$port/\?token=[0-9a-f]{32}$" "$dir/out" || fail "made token: $(cat "$dir/out")"
stop

# Another address than this machine's own without TLS: a note before it listens (192.0.2.1, a
# documentation address that is no interface here, so nothing listens beyond loopback).
"$cabsim" run --duration 1 --console 1 --console-bind 192.0.2.1 >"$dir/out" 2>"$dir/err"
grep -q "cabsim: note: the console on 192.0.2.1 is reachable from the network over plain HTTP" "$dir/err" ||
  fail "no note for a plain console on the network: $(cat "$dir/err")"
grep -q "cannot listen on 192.0.2.1" "$dir/err" || fail "192.0.2.1 was listened on: $(cat "$dir/err")"

expect_error "console-tls-key" run --duration 1 --console 1 --console-tls-cert "$dir/cert.pem"
expect_error "console-tls-cert" run --duration 1 --console 1 --console-tls-key "$dir/key.pem"
expect_error "cabsim: error: /no/cert.pem: cannot open console TLS certificate (missing or unreadable)" \
  run --duration 1 --console 1 --console-tls-cert /no/cert.pem --console-tls-key "$dir/key.pem"
expect_error "cabsim: error: $dir/cert.pem: cannot use as the console's TLS key" \
  run --duration 1 --console 1 --console-tls-cert "$dir/cert.pem" --console-tls-key "$dir/cert.pem"
expect_error "excludes" run --duration 1 --console 1 --console-token-file "$dir/token" --console-token abcdefgh1
echo short >"$dir/short"
expect_error "cabsim: error: $dir/short:1: a console token is 8 to 256 printable ASCII characters without spaces" \
  run --duration 1 --console 1 --console-token-file "$dir/short"
expect_error "cabsim: error: /dev/zero: cannot read console token file: not a regular file" \
  run --duration 1 --console 1 --console-token-file /dev/zero
CABSIM_CONSOLE_TOKEN="has space" expect_error "cabsim: error: CABSIM_CONSOLE_TOKEN: a console token is 8 to 256" \
  run --duration 1 --console 1
echo "PASS"
