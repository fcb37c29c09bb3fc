#!/usr/bin/env bash
# Make sure Dr.Jit finds libLLVM >= 16 (Mitsuba's `path` aborts with 15). Usage: llvm.sh PYTHON
set -euo pipefail
PY=${1:-python3}
version() {  # the LLVM major version Dr.Jit loads, or 0
  "$PY" - <<'PY' 2>/dev/null || echo 0
import drjit as dr
print(dr.detail.llvm_version()[0] if dr.has_backend(dr.JitBackend.LLVM) else 0)
PY
}
v=$(version | tail -1)
if [ "${v:-0}" -ge 16 ]; then
  exit 0
fi
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "install: Dr.Jit found libLLVM ${v} (< 16): installing libllvm19 with apt-get" >&2
  apt-get install -y -q libllvm19 >/dev/null 2>&1 || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q libllvm19 >/dev/null; }
  v=$(version | tail -1)
fi
if [ "${v:-0}" -lt 16 ]; then
  echo "install: Mitsuba's path integrator needs libLLVM >= 16 (found: ${v}). Install it, e.g." >&2
  echo "  apt-get install libllvm19   (Debian/Ubuntu, as root)   or   brew install llvm   (macOS)" >&2
  echo "and, if it is not on the loader's path, set DRJIT_LIBLLVM_PATH=/path/to/libLLVM.so" >&2
  exit 1
fi
