#!/usr/bin/env bash
# Set up everything on a fresh Debian machine: system libraries, a virtualenv in .venv with the
# pinned packages of environment.txt (the full closure, installed --no-deps so nothing floats),
# the actvh package itself in editable mode, and the robot models (robosuite's asset files, fetched
# from its wheel into .venv/share/actvh by python -m actvh.data.assets). Then pip check. Safe to rerun.
set -euo pipefail
cd "$(dirname "$0")"

apt_packages="libusb-1.0-0 libegl1 libgl1 libgl1-mesa-dri libegl-mesa0"
missing=""
for p in $apt_packages; do
  dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq $missing
fi

[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q --no-deps -r environment.txt
.venv/bin/python -m pip install -q --no-deps -e .
.venv/bin/python -m actvh.data.assets
.venv/bin/python -m pip check
.venv/bin/python -c "import actvh, torch, open3d, mujoco, trimesh, snakemake; from actvh.data.assets import robosuite_root; robosuite_root(); print('actvh environment ready: torch', torch.__version__, 'mujoco', mujoco.__version__)"
