#!/usr/bin/env bash
# The Python client's tests against the real binaries: creates target/venv (if missing),
# installs clients/python with its test extras (iceoryx2==0.10.0 from PyPI) and runs pytest.
# The binaries come from EDM_BIN_DIR (default target/debug): build them first with
#   cargo build --bins
# Extra arguments go to pytest (e.g. -k closed_loop).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo/target/venv"
python="${PYTHON:-python3}"
if [[ ! -x "$venv/bin/python" ]]; then
    "$python" -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade "$repo/clients/python[test]"
export EDM_BIN_DIR="${EDM_BIN_DIR:-$repo/target/debug}"
cd "$repo/clients/python"
exec "$venv/bin/python" -m pytest -q "$@"
