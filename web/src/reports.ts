// What a frame's GPU work tells the host afterwards (bhraster/render/timing.py GpuTimer and
// subdivision.py FrameReport / FrameReports): the GPU time of each stage from timestamp queries, and
// every subdivision job's Counters and Report (subdivide_args.wgsl), copied at the end of the frame's
// commands into one MAP_READ buffer of a small ring. The buffer is mapped without waiting; a later
// frame reads it once the browser says it is mapped (GPUBuffer.mapState), so that a steady frame waits
// for nothing.
import { COUNTERS, type Job, readU32, REPORT, REPORT_STRIDE } from "./jobs";

/** The timed stages, in frame order (timing.py STAGES). */
export const STAGES = ["projection", "subdivision", "raster"] as const;
export type Stage = (typeof STAGES)[number];
/** resolveQuerySet writes at multiples of 256 bytes: one such slot per stage (two u64 timestamps). */
const SLOT = 256;

/** Timestamp queries of one renderer's frames (timing.py GpuTimer). supported: the device has
 * `timestamp-query` (main.ts asks for it where the adapter offers it). */
export class GpuTimer {
  readonly supported: boolean;
  /** Bytes copied into a frame's report (16 per stage). */
  readonly nbytes: number;
  private querySet: GPUQuerySet | null = null;
  private resolved: GPUBuffer | null = null;
  private written = new Set<number>();

  constructor(device: GPUDevice) {
    this.supported = device.features.has("timestamp-query");
    this.nbytes = this.supported ? 16 * STAGES.length : 0;
    if (this.supported) {
      this.querySet = device.createQuerySet({ type: "timestamp", count: 2 * STAGES.length });
      this.resolved = device.createBuffer({ size: SLOT * STAGES.length, usage: GPUBufferUsage.QUERY_RESOLVE | GPUBufferUsage.COPY_SRC });
    }
  }

  beginFrame() { this.written.clear(); }

  /** timestampWrites of the compute or render pass of `stage` (undefined where unsupported). */
  writes(stage: Stage): GPUComputePassTimestampWrites | undefined {
    if (!this.supported) return undefined;
    const i = STAGES.indexOf(stage);
    this.written.add(i);
    return { querySet: this.querySet!, beginningOfPassWriteIndex: 2 * i, endOfPassWriteIndex: 2 * i + 1 };
  }

  /** Resolve this frame's timestamps and copy them into `buf` at `offset` (16 bytes per stage); returns
   * the indices of the stages timed. */
  copy(enc: GPUCommandEncoder, buf: GPUBuffer, offset: number): number[] {
    if (!this.supported) return [];
    const timed = [...this.written].sort((a, b) => a - b);
    for (const i of timed) {
      enc.resolveQuerySet(this.querySet!, 2 * i, 2, this.resolved!, SLOT * i);
      enc.copyBufferToBuffer(this.resolved!, SLOT * i, buf, offset + 16 * i, 16);
    }
    return timed;
  }

  /** GPU milliseconds per stage timed (`stages`, from copy), from the frame's timestamps at `raw`. */
  static milliseconds(raw: ArrayBuffer, at: number, stages: number[]): Partial<Record<Stage, number>> {
    const v = new DataView(raw, at);
    const out: Partial<Record<Stage, number>> = {};
    for (const i of stages) {
      const dt = v.getBigUint64(16 * i + 8, true) - v.getBigUint64(16 * i, true);
      out[STAGES[i]] = dt > 0n ? Number(dt) * 1e-6 : 0; // nanoseconds, WebGPU's unit
    }
    return out;
  }
}

/** One row of a frame's report: a job, its final Counters and its Report (name -> value). */
export type ReportRow = [Job, Record<string, number>, Record<string, number>];

/** One frame's subdivision results on their way back to the host (subdivision.py FrameReport). */
export class FrameReport {
  /** The mapping failed (device lost, buffer destroyed): nothing to read. */
  failed = false;
  private mapping: Promise<void> | null = null;

  constructor(readonly buf: GPUBuffer, readonly jobs: Job[], readonly stages: number[], readonly paced: boolean) {}

  /** Start mapping (after the frame's submit; returns at once). */
  map() {
    this.mapping = this.buf.mapAsync(GPUMapMode.READ).catch(() => { this.failed = true; });
  }

  /** The mapping has completed (or failed): read() does not wait. */
  ready(): boolean { return this.failed || this.buf.mapState === "mapped"; }

  /** Wait for the mapping (only where the host runs too far ahead of the GPU, Renderer.IN_FLIGHT). */
  async done(): Promise<void> { await this.mapping; }

  /** The rows and the GPU milliseconds per stage (after ready(); null if the mapping failed). */
  read(): { rows: ReportRow[]; gpuMs: Partial<Record<Stage, number>> } | null {
    if (this.failed || this.buf.mapState !== "mapped") return null;
    const raw = this.buf.getMappedRange().slice(0);
    this.buf.unmap();
    const words = new Uint32Array(raw);
    const rows = this.jobs.map((j, i): ReportRow => [j, readU32(COUNTERS, words, i * REPORT_STRIDE),
                                                      readU32(REPORT, words, i * REPORT_STRIDE + COUNTERS.size)]);
    return { rows, gpuMs: GpuTimer.milliseconds(raw, this.jobs.length * REPORT_STRIDE, this.stages) };
  }
}

/** The MAP_READ buffers of the frames' reports, reused (subdivision.py FrameReports): one in use per
 * frame in flight. */
export class FrameReports {
  private free: GPUBuffer[] = [];
  /** Bytes of the buffers made. */
  held = 0;

  constructor(private device: GPUDevice) {}

  /** Copy the jobs' Counters and Reports and the frame's timestamps into a free buffer (in `enc`). */
  encode(enc: GPUCommandEncoder, jobs: Job[], timer: GpuTimer, paced: boolean): FrameReport {
    const size = Math.max(jobs.length * REPORT_STRIDE + timer.nbytes, 16);
    const k = this.free.findIndex((b) => b.size >= size);
    let buf: GPUBuffer;
    if (k < 0) {
      buf = this.device.createBuffer({ label: "frame report", size: Math.max(size, 256), usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
      this.held += buf.size;
    } else [buf] = this.free.splice(k, 1);
    jobs.forEach((j, i) => {
      enc.copyBufferToBuffer(j.counters!, 0, buf, i * REPORT_STRIDE, COUNTERS.size);
      enc.copyBufferToBuffer(j.report!, 0, buf, i * REPORT_STRIDE + COUNTERS.size, REPORT.size);
    });
    return new FrameReport(buf, jobs, timer.copy(enc, buf, jobs.length * REPORT_STRIDE), paced);
  }

  /** A read (unmapped) report's buffer back to the ring; one whose mapping failed is dropped. */
  giveBack(r: FrameReport) {
    if (r.failed || r.buf.mapState !== "unmapped") { this.held -= r.buf.size; r.buf.destroy(); }
    else this.free.push(r.buf);
  }

  release() {
    for (const b of this.free) b.destroy();
    this.free = [];
    this.held = 0;
  }
}
