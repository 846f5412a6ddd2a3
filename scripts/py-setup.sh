#!/usr/bin/env bash
# The Python environment of the dsm package (python/, docs/README-python.md):
# a virtual environment at $1 (default build/py-venv) with the pinned build and
# test packages of python/requirements-dev.txt from PyPI. Quick when they are
# already there (a stamp file records the requirements it was made from).
set -euo pipefail
venv=${1:-build/py-venv}
req=python/requirements-dev.txt
stamp=$venv/.requirements
if [ -x "$venv/bin/python" ] && [ -f "$stamp" ] && cmp -s "$req" "$stamp"; then
  exit 0
fi
command -v python3 >/dev/null 2>&1 || { echo "py-setup: python3 (>= 3.9) is required" >&2; exit 1; }
python3 -c 'import sys; sys.exit(sys.version_info < (3, 9))' \
  || { echo "py-setup: python3 is $(python3 --version 2>&1); the package needs >= 3.9" >&2; exit 1; }
echo "py-setup: installing $(grep -v '^#' "$req" | tr '\n' ' ')into $venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$req"
cp "$req" "$stamp"
