#!/bin/bash
# `cabsim road`: a straight surveyed axis becomes an Adams RDF 3D road and a terrain patch;
# a malformed axis file is refused with exit 2 and one line naming file:line.
set -u
cabsim="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$cabsim" road --help | grep -q -- "--axis" || fail "road --help does not list --axis"
printf '# straight, climbing 2 %%\ns_m,z_m,cross_slope_pct,width_m,mu\n0,10,2.5,7,0.9\n50,11,2.5,7,0.9\n100,12,-2.5,7,0.9\n' >"$dir/axis.csv"
"$cabsim" road --axis "$dir/axis.csv" --rdf "$dir/road.rdf" --patch "$dir/patch" --cell 0.5 >"$dir/out.json" 2>"$dir/err" \
  || fail "road exited $? ($(cat "$dir/err"))"
grep -q '"elements": 8' "$dir/out.json" || fail "expected 8 elements: $(cat "$dir/out.json")"
grep -q "^METHOD = '3D'" "$dir/road.rdf" || fail "RDF has no METHOD '3D'"
grep -q "^NUMBER_OF_NODES = 9" "$dir/road.rdf" || fail "RDF node count"
grep -q "^NUMBER_OF_ELEMENTS = 8" "$dir/road.rdf" || fail "RDF element count"
grep -q " 0.9000$" "$dir/road.rdf" || fail "RDF elements do not carry mu 0.9"
for f in patch.toml patch_height.png patch_mask.png; do [ -s "$dir/$f" ] || fail "$f not written"; done
head -c 8 "$dir/patch_height.png" | od -An -tx1 | grep -q "89 50 4e 47" || fail "height map is not a PNG"
grep -q '^heightmap = "patch_height.png"' "$dir/patch.toml" || fail "patch TOML does not name its height map"

printf 's_m,z_m,cross_slope_pct,width_m\n0,10,2.5,7\n50,x,2.5,7\n' >"$dir/bad.csv"
"$cabsim" road --axis "$dir/bad.csv" --rdf "$dir/bad.rdf" >"$dir/out" 2>"$dir/err"
rc=$?
[ $rc -eq 2 ] || fail "bad axis exited $rc, expected 2"
[ "$(wc -l <"$dir/err")" -eq 1 ] || fail "more than one error line: $(cat "$dir/err")"
grep -q "bad.csv:3:4: z_m .x. is not a finite number" "$dir/err" || fail "error lacks file:line: $(cat "$dir/err")"
echo "road cli: all passed"
