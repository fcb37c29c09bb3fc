#!/usr/bin/env bash
# Build the user's manual (docs/, mkdocs.yml) into site/ (or DIR) in strict mode: any warning fails.
#   bash scripts/docs.sh [DIR]
# Needs the docs extra: pip install -e ".[docs]" (scripts/install.sh installs it).
set -euo pipefail
out=${1:-}
case "$out" in ""|/*) ;; *) out="$PWD/$out" ;; esac
cd "$(dirname "$0")/.."
out=${out:-$PWD/site}
MKDOCS=${MKDOCS:-.venv/bin/mkdocs}
[ -x "$MKDOCS" ] || MKDOCS=mkdocs
NO_MKDOCS_2_WARNING=1 "$MKDOCS" build --strict --clean -d "$out"
