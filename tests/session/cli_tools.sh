#!/bin/bash
# The engineers' subcommands answer as CONTRACT says, through the one `cabsim` program.
set -u
cabsim="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
fail() { echo "FAIL: $*"; exit 1; }
has() { grep -q "\"$2\"" "$1" || fail "$1 lacks \"$2\": $(head -c 300 "$1")"; }

"$cabsim" stewart ik --pose 0,0,0.05,0,0,0 >ik.json || fail "stewart ik"
has ik.json lengths; has ik.json within_limits
"$cabsim" stewart fk --lengths 1.3,1.3,1.3,1.3,1.3,1.3 >fk.json || fail "stewart fk"
has fk.json pose; has fk.json residual
"$cabsim" screens >screens.json || fail "screens"
for k in eye screens lower_left shear_x shear_y heading_deg projection view near far; do has screens.json $k; done
"$cabsim" screens --table >screens.txt || fail "screens --table"
head -1 screens.txt | grep -q '^screen *heading_deg *h_fov_deg *v_fov_deg' || fail "screens --table header: $(head -1 screens.txt)"
[ "$(wc -l <screens.txt)" = 5 ] || fail "screens --table: a line per screen of the cab: $(cat screens.txt)"
"$cabsim" washout --profile step --duration 5 --out w.csv --plot w.svg >w.json || fail "washout"
head -1 w.csv | grep -q '^t,x,y,z,roll,pitch,yaw,l1,l2,l3,l4,l5,l6,sf_x,sf_y,sf_z,w_x,w_y,w_z,state' || fail "washout columns: $(head -1 w.csv)"
grep -q "<svg" w.svg || fail "washout plot"
"$cabsim" terrain mesh --target-tris 5000 --out m.obj >mesh.json || fail "terrain mesh"
has mesh.json triangles; has mesh.json max_error_m; has mesh.json update_ms
grep -q '^f ' m.obj || fail "mesh has no faces"
"$cabsim" stewart ik --pose 0,0,nan,0,0,0 >/dev/null 2>err; [ $? -eq 2 ] || fail "stewart with NaN must exit 2"
echo "cli tools: all passed"
