#!/bin/bash
# Sets up, builds and runs the default session (the road loop, paced in real time, headless when
# there is no display). Extra arguments go to `cabsim run`, e.g. --fast or --duration 30.
set -euo pipefail
cd "$(dirname "$0")/.."
CABSIM_WITH_BROWSER=0 bash scripts/setup.sh
exec build/cabsim run "$@"
