#!/usr/bin/env bash
# Table 3 (bhraster bench scenes) at 1280×720 and 1920×1080 on a GPU machine without network access,
# JSON into OUT_DIR: table3-1280x720.json, table3-1920x1080.json, and the adapter in adapter.txt.
# Installs nothing from the network: the wheels and loaders prepared by tools/gpu-wheels.sh (.whl/, .gl/)
# are taken from the checkout when present. The ray tables are built there first (about 20 s).
#   tools/gpu-bench.sh OUT_DIR [FRAMES]
set -euo pipefail
out=${1:?usage: tools/gpu-bench.sh OUT_DIR [FRAMES]}
frames=${2:-20}
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
if compgen -G "$root/.gl/*.deb" >/dev/null; then
  for f in "$root"/.gl/*.deb; do dpkg -x "$f" /; done
  ldconfig
fi
site=
if compgen -G "$root/.whl/*.whl" >/dev/null; then
  python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade --target /tmp/site "$root"/.whl/*.whl
  site=/tmp/site:
fi
export PYTHONPATH="$site$root/src" BHRASTER_CACHE_DIR=${BHRASTER_CACHE_DIR:-/tmp/bhraster-cache} PYTHONUNBUFFERED=1
if [ -z "${VK_DRIVER_FILES:-}" ] && [ -f /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json ]; then
  export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
fi
python3 -c "from bhraster.render.gpu import adapter_description as a; print(a())" | tee "$out/adapter.txt"
python3 -m bhraster tables build >/dev/null
for size in ${SIZES:-1280x720 1920x1080}; do
  python3 -m bhraster bench scenes --json --frames "$frames" --width "${size%x*}" --height "${size#*x}" \
    > "$out/table3-$size.json.part"
  mv "$out/table3-$size.json.part" "$out/table3-$size.json"
done
ls -l "$out"
