#!/usr/bin/env bash
# Install, then run every test: the Rust core (cargo test), the manual (built in strict mode into site/)
# and the Python package (pytest, which also runs every example of the README and the manual).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh
cargo test --release
bash scripts/docs.sh
.venv/bin/python -m pytest -q
