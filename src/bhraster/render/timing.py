"""GPU time per stage of a frame, from timestamp queries (the adapter's `timestamp-query` feature).

Each stage — the projection pass, the subdivision pass (every level of a recorded frame), the raster
(index passes and render pass) — writes a timestamp at its start and end; the resolved values travel
back with the frame's subdivision report (subdivision.FrameReport). Timestamps are taken as
nanoseconds, WebGPU's unit. Without the feature no stage is timed and the frame statistics say so.
"""

from __future__ import annotations

import numpy as np
import wgpu

#: The timed stages, in frame order.
STAGES = ("projection", "subdivision", "raster")
#: resolve_query_set writes at multiples of 256 bytes: one such slot per stage (two u64 timestamps)
_SLOT = 256


class GpuTimer:
    """Timestamp queries of one renderer's frames. supported: the device has `timestamp-query`."""

    def __init__(self, device):
        self.supported = "timestamp-query" in device.features
        self.nbytes = 16 * len(STAGES) if self.supported else 0  # bytes copied into a frame's report
        self._written: set[int] = set()
        if self.supported:
            self.queries = device.create_query_set(type=wgpu.QueryType.timestamp, count=2 * len(STAGES))
            self.resolved = device.create_buffer(size=_SLOT * len(STAGES),
                                                 usage=wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC)

    def begin_frame(self) -> None:
        self._written = set()

    def writes(self, stage: str) -> dict:
        """Keyword arguments of begin_compute_pass / begin_render_pass timing `stage` ({} unsupported)."""
        if not self.supported:
            return {}
        i = STAGES.index(stage)
        self._written.add(i)
        return {"timestamp_writes": {"query_set": self.queries, "beginning_of_pass_write_index": 2 * i,
                                     "end_of_pass_write_index": 2 * i + 1}}

    def copy(self, enc, buf, offset: int) -> tuple[int, ...]:
        """Resolve this frame's timestamps and copy them into `buf` at `offset` (16 bytes per stage);
        returns the indices of the stages timed."""
        if not self.supported:
            return ()
        for i in sorted(self._written):
            enc.resolve_query_set(self.queries, 2 * i, 2, self.resolved, _SLOT * i)
        for i in range(len(STAGES)):
            if i in self._written:
                enc.copy_buffer_to_buffer(self.resolved, _SLOT * i, buf, offset + 16 * i, 16)
        return tuple(sorted(self._written))

    @staticmethod
    def milliseconds(raw: bytes, stages: tuple[int, ...]) -> dict:
        """GPU milliseconds per stage timed (`stages`, from copy) of the frame whose timestamps are `raw`."""
        if not stages:
            return {}
        t = np.frombuffer(raw[: 16 * len(STAGES)], "<u8").reshape(-1, 2).astype(np.int64)
        return {STAGES[i]: max(int(t[i, 1] - t[i, 0]), 0) * 1e-6 for i in stages}
