#!/usr/bin/env bash
# Regenerates python/requirements.lock, the exact versions and sha256 hashes of
# every Python package scripts/setup.sh installs (transitive ones included),
# from the package names in python/requirements.in.
#
#   scripts/lock_python.sh                          # add/remove what requirements.in changed, keep every other pin
#   scripts/lock_python.sh --upgrade-package numpy  # move one package (and what it needs) to its newest version
#   scripts/lock_python.sh --upgrade                # move every package to its newest version
#
# Environment markers are evaluated for the interpreter that runs this, so run
# it where CI runs (Debian 12, CPython 3.11, x86_64). The hashes are those of
# every file PyPI has for each pinned version, the wheels pip picks here among
# them. After a change: rm .venv/.kilonova-setup-done or just run make test
# (setup.sh reinstalls when the lock is newer than its stamp), run the tests,
# and commit python/requirements.in and python/requirements.lock together.
set -euo pipefail
cd "$(dirname "$0")/.."

tools=${KILONOVA_LOCK_TOOLS:-/tmp/kilonova-lock-tools}
if [[ ! -x $tools/bin/pip-compile ]]; then
  python3 -m venv "$tools"
  "$tools/bin/python" -m pip install --quiet pip-tools==7.6.2
fi
CUSTOM_COMPILE_COMMAND=scripts/lock_python.sh "$tools/bin/pip-compile" --quiet \
  --generate-hashes --allow-unsafe --strip-extras --no-emit-index-url --no-emit-find-links \
  --output-file python/requirements.lock python/requirements.in "$@"
