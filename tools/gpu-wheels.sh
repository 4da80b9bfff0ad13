#!/usr/bin/env bash
# Prepares, on a machine with network access, what tools/gpu-bench.sh installs on a GPU machine that has
# none: the Python wheels the package needs beyond a CUDA image's own (into .whl/) and the Vulkan and
# EGL loaders (Debian packages, into .gl/). Both folders are ignored by git; carry them with the
# checkout. Versions are those of this checkout's virtual environment; the wheels are for CPython 3.12
# on x86-64 Linux (override with PYVER=3.11 ...).
set -euo pipefail
cd "$(dirname "$0")/.."
py=${PYTHON:-.venv/bin/python}
pyver=${PYVER:-3.12}
mkdir -p .whl .gl
for name in wgpu cffi pycparser trimesh platformdirs colour-science; do
  ver=$("$py" -c "import importlib.metadata as m; print(m.version('$name'))")
  "$py" -m pip download -q --no-deps --only-binary=:all: --python-version "$pyver" --implementation cp \
    --platform manylinux_2_28_x86_64 --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 \
    --platform any -d .whl "$name==$ver"
done
if command -v apt-get >/dev/null; then
  lists=$(mktemp -d)
  o="-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=$lists"
  mkdir -p "$lists/partial"
  apt-get $o update -qq
  (cd .gl && apt-get $o download -qq libvulkan1 libegl1 libglvnd0 libopengl0 libgl1 libglx0 libgles2)
fi
ls .whl .gl
