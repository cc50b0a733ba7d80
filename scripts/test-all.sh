#!/bin/bash
# Sets up, builds and runs every test (unit, integration, command line and browser).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
