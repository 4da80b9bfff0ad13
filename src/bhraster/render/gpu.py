"""The one wgpu device of this process.

Adapter choice is explicit (lavapipe is always listed, see notes pitfall 7): a real GPU (discrete, then
integrated) when present, else a CPU adapter (Mesa lavapipe, adapter_type 'CPU'). The device is created
with explicit ``required_limits`` (pitfall 3): the storage binding size is the adapter's, capped at 128 MiB
so that a GPU and lavapipe run the same code path (pitfall 2); every storage binding this package makes is
at most ``max_binding_size()`` bytes.
"""

from __future__ import annotations

import os

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")  # silences a harmless EGL probe warning (pitfall 8)

import wgpu  # noqa: E402

_MiB = 1 << 20
_PREFERENCE = {"DiscreteGPU": 0, "IntegratedGPU": 1, "VirtualGPU": 2, "CPU": 3, "Unknown": 4}
_BACKENDS = {"Vulkan": 0, "Metal": 0, "D3D12": 0, "OpenGL": 2}

_device = None
_adapter = None


class NoAdapterError(RuntimeError):
    """No WebGPU adapter at all on this machine."""


def _adapter_rank(adapter) -> tuple[int, int]:
    info = adapter.info
    return (_PREFERENCE.get(info.get("adapter_type", "Unknown"), 4), _BACKENDS.get(info.get("backend_type"), 1))


def choose_adapter():
    """The best adapter: a real GPU when present, else lavapipe; Vulkan/Metal/D3D12 before OpenGL."""
    adapters = wgpu.gpu.enumerate_adapters_sync()
    if not adapters:
        raise NoAdapterError("no WebGPU adapter found (install mesa-vulkan-drivers for lavapipe)")
    return sorted(adapters, key=_adapter_rank)[0]


def get_device():
    """The process-wide device (created on first use, ~0.5 s on lavapipe)."""
    global _device, _adapter
    if _device is None:
        _adapter = choose_adapter()
        lim = _adapter.limits
        required = {
            "max-storage-buffer-binding-size": min(int(lim["max-storage-buffer-binding-size"]), 128 * _MiB),
            "max-buffer-size": min(int(lim["max-buffer-size"]), 1024 * _MiB),
            "max-storage-buffers-per-shader-stage": min(int(lim["max-storage-buffers-per-shader-stage"]), 10),
            "max-texture-dimension-3d": int(lim["max-texture-dimension-3d"]),
            "max-compute-workgroups-per-dimension": int(lim["max-compute-workgroups-per-dimension"]),
        }
        _device = _adapter.request_device_sync(required_limits=required, label="bhraster")
    return _device


def adapter_description() -> str:
    """'device (backend, type)' of the chosen adapter."""
    get_device()
    info = _adapter.info
    return f"{info.get('device', '?')} ({info.get('backend_type', '?')}, {info.get('adapter_type', '?')})"


def max_binding_size() -> int:
    """Largest storage binding in bytes (<= 128 MiB)."""
    return int(get_device().limits["max-storage-buffer-binding-size"])


def has_adapter() -> bool:
    """True when some WebGPU adapter exists (tests skip otherwise)."""
    try:
        return bool(wgpu.gpu.enumerate_adapters_sync())
    except Exception:  # pragma: no cover - depends on the machine
        return False
