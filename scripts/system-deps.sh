#!/usr/bin/env bash
# Install the Debian packages floorsight needs at run time, when they are missing.
# Mesa's EGL lets MuJoCo render headless (MUJOCO_GL=egl). Runs apt-get only as root on a
# Debian-like system; elsewhere it says what is missing and carries on.
set -euo pipefail
pkgs=(libegl1 libgl1-mesa-dri libgles2)
missing=()
if command -v dpkg-query >/dev/null; then
  for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
fi
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  echo "installing Debian packages: ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
else
  echo "note: missing Debian packages (${missing[*]}); install them with apt-get for the simulator" >&2
fi
