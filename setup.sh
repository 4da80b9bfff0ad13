#!/usr/bin/env bash
# One command for a fresh Debian machine: system packages, Python environment, then the main job
# (render the default scene to bhraster-default.png).  Re-running it is cheap.
set -euo pipefail
cd "$(dirname "$0")"
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
need_apt=()
python3 -c 'import venv, ensurepip' 2>/dev/null || need_apt+=(python3-venv)
# Mesa's lavapipe (a Vulkan driver on the CPU) is the fallback when the machine has no GPU driver.
[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 \
  || need_apt+=(mesa-vulkan-drivers)
ldconfig -p 2>/dev/null | grep 'libvulkan.so.1' >/dev/null || need_apt+=(libvulkan1)  # (not grep -q: with pipefail its early exit fails the pipe)
# Only for the tests, the headless viewer and the web page (BHRASTER_SETUP_EXTRAS=1, set by test.sh):
# an X server in memory and X input events (`bhraster view` under Xvfb), Debian's Chromium (WebGPU on
# SwiftShader) and Node.js >= 20.19 + npm (`bhraster serve`, web/).
if [ "${BHRASTER_SETUP_EXTRAS:-0}" = "1" ]; then
  command -v Xvfb >/dev/null 2>&1 || need_apt+=(xvfb)
  command -v xdotool >/dev/null 2>&1 || need_apt+=(xdotool)
  command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || need_apt+=(chromium)
  command -v node >/dev/null 2>&1 || need_apt+=(nodejs)
  command -v npm >/dev/null 2>&1 || need_apt+=(npm)
fi
if [ ${#need_apt[@]} -gt 0 ]; then
  echo "setup: installing system packages: ${need_apt[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_apt[@]}" >/dev/null
fi
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  python3 -m venv .venv
fi
stamp=.venv/.bhraster-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  echo "setup: installing bhraster and its dependencies into .venv"
  .venv/bin/python -m pip install -q --upgrade pip >/dev/null
  .venv/bin/python -m pip install -q -e '.[test]'
  touch "$stamp"
fi
if [ "${BHRASTER_SETUP_ONLY:-0}" != "1" ]; then
  .venv/bin/bhraster render default -o bhraster-default.png
  # the reference ray tracer's numba kernels, compiled once and cached beside the sources
  .venv/bin/bhraster compare default --width 32 --height 18 >/dev/null
fi
