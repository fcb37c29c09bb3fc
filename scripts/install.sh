#!/usr/bin/env bash
# Install tmsnets and everything it needs into ./.venv (Python venv; the Rust core is built by maturin).
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo >/dev/null 2>&1; then
  echo "install: cargo (Rust) is needed to build the core: https://rustup.rs" >&2
  exit 1
fi
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[test,dask,render,docs]"
# Mitsuba's llvm_* variants JIT-compile through the system's libLLVM; its `path` integrator needs
# LLVM >= 16 (15 aborts). Install one where we can (root with apt), else say exactly what is needed.
bash scripts/llvm.sh .venv/bin/python
