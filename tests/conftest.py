"""Shared fixtures: the one wgpu device of the test session, the small ray tables and renderers."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp")
# Hermetic table cache: every test session builds its small tables afresh in a temporary folder.
if "BHRASTER_CACHE_DIR" not in os.environ:
    import tempfile

    os.environ["BHRASTER_CACHE_DIR"] = tempfile.mkdtemp(prefix="bhraster-test-cache-")


@pytest.fixture(scope="session")
def gpu_device():
    """The process-wide wgpu device (lavapipe on a CPU-only machine); skips when no adapter exists."""
    from bhraster.render import gpu

    if not gpu.has_adapter():
        pytest.skip("no WebGPU adapter on this machine (install mesa-vulkan-drivers for lavapipe)")
    return gpu.get_device()


@pytest.fixture(scope="session")
def flat_renderer(gpu_device):
    from bhraster.render import Renderer

    return Renderer(flat=True, device=gpu_device)


@pytest.fixture(scope="session")
def test_tables():
    """The small quick ray tables (orders 0 and 1), built once per test session."""
    from bhraster.tables import get_tables

    return get_tables(orders=(0, 1), size="test")


@pytest.fixture(scope="session")
def bh_renderer(gpu_device, test_tables):
    from bhraster.render import Renderer

    return Renderer(flat=False, tables=test_tables, device=gpu_device)
