"""The one wgpu device of this process.

Adapter choice is explicit (lavapipe is always listed): a real GPU (discrete, then integrated) when
present, else a CPU adapter (Mesa lavapipe, adapter_type 'CPU'). The device is created with explicit
``required_limits`` (wgpu-py's defaults are the adapter's): the storage binding size is the adapter's,
capped at 128 MiB (lavapipe's) so that a GPU and lavapipe run the same code path; every storage binding
this package makes is at most ``max_binding_size()`` bytes. A device that is lost (destroyed, driver
reset) makes the renderer raise GPUFault (one line); replace_device() gives a working one in its place.
"""

from __future__ import annotations

import os

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")  # silences a harmless EGL probe warning

import wgpu  # noqa: E402

_MiB = 1 << 20
_PREFERENCE = {"DiscreteGPU": 0, "IntegratedGPU": 1, "VirtualGPU": 2, "CPU": 3, "Unknown": 4}
_BACKENDS = {"Vulkan": 0, "Metal": 0, "D3D12": 0, "OpenGL": 2}

_device = None
_adapter = None


class NoAdapterError(RuntimeError):
    """No WebGPU adapter at all on this machine."""


class GPUFault(wgpu.GPUError):
    """The GPU device was lost or failed during a frame; the message is one line meant for the user
    (a wgpu.GPUError, so that whoever handles wgpu's errors handles this one)."""


def gpu_fault(exc: BaseException) -> GPUFault:
    """A GPUFault with one line saying what happened to the device, from a wgpu error (whose message
    is a multi-line validation report: 'Validation Error / Caused by: / ... device is lost')."""
    text = " ".join(str(exc).split())
    low = text.lower()
    if "lost" in low or "destroyed" in low:
        return GPUFault("the GPU device was lost (device destroyed, driver reset or GPU removed)")
    if isinstance(exc, wgpu.GPUOutOfMemoryError) or "out of memory" in low:
        return GPUFault("out of GPU memory (lower the resolution, memory_budget_mib or the scene size)")
    last = str(exc).strip().splitlines()[-1].strip() if str(exc).strip() else type(exc).__name__
    return GPUFault(f"the GPU device failed: {last}")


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
        _device = new_device(_adapter)
    return _device


def new_device(adapter=None):
    """A device with this package's limits on `adapter` (default: choose_adapter(), enumerated afresh)."""
    adapter = adapter or choose_adapter()
    lim = adapter.limits
    required = {
        "max-storage-buffer-binding-size": min(int(lim["max-storage-buffer-binding-size"]), 128 * _MiB),
        "max-buffer-size": min(int(lim["max-buffer-size"]), 1024 * _MiB),
        "max-storage-buffers-per-shader-stage": min(int(lim["max-storage-buffers-per-shader-stage"]), 10),
        "max-texture-dimension-3d": int(lim["max-texture-dimension-3d"]),
        "max-compute-workgroups-per-dimension": int(lim["max-compute-workgroups-per-dimension"]),
    }
    # GPU time per stage (render/timing.py) where the adapter can take timestamps
    features = [f for f in ("timestamp-query",) if f in adapter.features]
    return adapter.request_device_sync(required_features=features, required_limits=required, label="bhraster")


def replace_device(lost):
    """A working device in place of the lost device `lost`: when it is the process-wide one, that is
    recreated (get_device() gives the new one from then on); otherwise a fresh device is made."""
    global _device, _adapter
    if lost is None or lost is _device:
        _device = _adapter = None
        return get_device()
    return new_device()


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
