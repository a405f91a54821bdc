#!/usr/bin/env bash
# Installs what kilonova needs on Debian 12 and is quick when all is there:
# Debian packages (compiler, CMake, HDF5, yaml-cpp, fmt, GoogleTest) and a
# Python virtual environment in .venv with the analysis package installed.
set -euo pipefail
cd "$(dirname "$0")/.."

debian_packages=(build-essential cmake pkg-config libhdf5-dev libhdf5-openmpi-dev libyaml-cpp-dev
                 libfmt-dev libgtest-dev libopenmpi-dev openmpi-bin python3 python3-venv python3-pip)

missing=()
for pkg in "${debian_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if ((${#missing[@]})); then
  echo "setup: installing Debian packages: ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq "${missing[@]}"
fi

python_packages=(numpy scipy h5py matplotlib pytest pyyaml yt)
stamp=.venv/.kilonova-setup-done
if [[ ! -x .venv/bin/python ]]; then
  echo "setup: creating Python virtual environment in .venv"
  python3 -m venv .venv
fi
if [[ ! -f $stamp || python/pyproject.toml -nt $stamp ]]; then
  echo "setup: installing Python packages: ${python_packages[*]}"
  log=.venv/setup.log
  if ! { .venv/bin/python -m pip install --upgrade pip &&
         .venv/bin/python -m pip install "${python_packages[@]}" &&
         .venv/bin/python -m pip install -e python; } >"$log" 2>&1; then
    tail -n 20 "$log"
    echo "setup: installing Python packages failed; full log in $log" >&2
    exit 1
  fi
  touch "$stamp"
fi
