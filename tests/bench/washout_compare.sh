#!/bin/bash
# Classical washout against model-predictive cueing, judged by what the driver perceives (issue 19).
# Each shipped exercise (the classroom's aside, they need other cabs) is driven by its scripted
# driver (`cabsim run --fast`), its log becomes the drive, and `cabsim washout --in LOG --perceived`
# cues it with each algorithm on the same platform and envelope. Prints a table per drive: perceived
# specific-force RMSE (the three axes together) classical → MPC, envelope breaches, false cues (all
# six axes), workspace used, and the MPC's fallbacks and solve-time distribution; then writes
# OUTDIR/compare.json and, per drive, both summaries and side-by-side plots (OUTDIR/DRIVE-ALG.png).
#
#   washout_compare.sh [build/cabsim] [OUTDIR] [washout.toml]
set -euo pipefail
cabsim="$(realpath "${1:-build/cabsim}")"
out="${2:-$(mktemp -d)}"
params="${3:-calibration/washout.toml}"
src="$(cd "$(dirname "$0")/../.." && pwd)"
mkdir -p "$out"
cd "$src"

drives=()
for f in content/exercises/*.toml; do
  grep -q 'classroom/' "$f" && continue
  name=$(basename "$f" .toml)
  "$cabsim" run --fast --no-sound --display none --exercise "$f" --log "$out/$name.csv" >/dev/null 2>"$out/$name.run.err"
  for alg in classical mpc; do
    "$cabsim" washout --in "$out/$name.csv" --params "$params" --algorithm "$alg" --perceived \
      --summary "$out/$name-$alg.json" --plot "$out/$name-$alg.png" >/dev/null
  done
  drives+=("$name")
done

python3 - "$out" "${drives[@]}" <<'PY'
import json, math, sys
out, drives = sys.argv[1], sys.argv[2:]
def load(d, alg): return json.load(open(f"{out}/{d}-{alg}.json"))
def sf(j): return math.sqrt(sum(j["perceived"][a]["rmse"] ** 2 for a in ("fx", "fy", "fz")))
def cues(j): return sum(j["perceived"][a]["false_cues"] for a in ("fx", "fy", "fz", "p", "q", "r"))
rows = []
print(f"{'drive':16} {'sf RMSE classical':>17} {'MPC':>7} {'change':>7} {'breaches':>9} {'false cues':>11} "
      f"{'workspace':>10} {'fallbacks':>10} {'solve ms p50/p99/max':>21}")
for d in drives:
    c, m = load(d, "classical"), load(d, "mpc")
    s = m["mpc"]["solve_ms"]
    row = {"drive": d, "sf_rmse_classical": sf(c), "sf_rmse_mpc": sf(m), "change": sf(m) / sf(c) - 1.0,
           "breaches_classical": c["envelope"]["breaches"], "breaches_mpc": m["envelope"]["breaches"],
           "false_cues_classical": cues(c), "false_cues_mpc": cues(m),
           "workspace_classical": c["workspace_used"], "workspace_mpc": m["workspace_used"],
           "fallbacks": m["mpc"]["fallbacks"], "solves": m["mpc"]["solves"], "solve_ms": s}
    rows.append(row)
    print(f"{d:16} {row['sf_rmse_classical']:17.3f} {row['sf_rmse_mpc']:7.3f} {100 * row['change']:+6.0f}% "
          f"{row['breaches_classical']:>4}/{row['breaches_mpc']:<4} {row['false_cues_classical']:>5}/{row['false_cues_mpc']:<5} "
          f"{row['workspace_classical']:4.2f}/{row['workspace_mpc']:4.2f} {row['fallbacks']:>5}/{row['solves']:<5} "
          f"{s['p50']:6.2f}/{s['p99']:5.2f}/{s['max']:6.2f}")
json.dump(rows, open(f"{out}/compare.json", "w"), indent=1)
print(f"(classical/MPC where two figures; RMSE in the otolith model's output, m/s^2 x gain) -> {out}")
PY
