// Orbit controls (mouse, touch, wheel, pinch) around the scene camera's look_at, with the camera's up as
// the pole; the viewer stays within the valid radii 1.01 <= |V| <= 500 (docs/conventions.md).
import { add, cross, dot, norm, normalize, R_MAX, R_MIN, scale, sub, type CameraDesc, type Vec3 } from "./frame";

export class Orbit {
  private e1: Vec3; private e2: Vec3; private pole: Vec3;
  az = 0; el = 0; dist = 1;
  private az0 = 0; private el0 = 0; // the exported camera's position
  private pointers = new Map<number, { x: number; y: number }>();
  private pinch = 0;
  moved = false; // the user changed the view (the camera is then taken from the orbit)

  constructor(private cam: CameraDesc, el: HTMLElement, private onChange: () => void) {
    this.pole = normalize(cam.up);
    const d = sub(cam.position, cam.look_at);
    let ref: Vec3 = Math.abs(this.pole[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    this.e1 = normalize(sub(ref, scale(this.pole, dot(ref, this.pole))));
    this.e2 = cross(this.pole, this.e1);
    this.dist = norm(d);
    this.el = Math.asin(Math.max(-1, Math.min(1, dot(d, this.pole) / this.dist)));
    this.az = Math.atan2(dot(d, this.e2), dot(d, this.e1));
    this.az0 = this.az; this.el0 = this.el;
    el.addEventListener("pointerdown", (e) => { el.setPointerCapture(e.pointerId); this.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY }); this.pinch = 0; });
    const end = (e: PointerEvent) => { this.pointers.delete(e.pointerId); this.pinch = 0; };
    el.addEventListener("pointerup", end);
    el.addEventListener("pointercancel", end);
    el.addEventListener("pointermove", (e) => {
      const p = this.pointers.get(e.pointerId);
      if (!p) return;
      if (this.pointers.size === 1) {
        this.rotate(-(e.clientX - p.x) * 0.005, (e.clientY - p.y) * 0.005);
      } else if (this.pointers.size === 2) {
        const [a, b] = [...this.pointers.values()];
        const before = Math.hypot(a.x - b.x, a.y - b.y);
        p.x = e.clientX; p.y = e.clientY;
        const after = Math.hypot(a.x - b.x, a.y - b.y);
        if (this.pinch > 0 && after > 0) this.zoom(before / after);
        this.pinch = after;
        return;
      }
      p.x = e.clientX; p.y = e.clientY;
    });
    el.addEventListener("wheel", (e) => { e.preventDefault(); this.zoom(Math.exp(e.deltaY * 0.001)); }, { passive: false });
  }

  rotate(dAz: number, dEl: number) {
    this.az += dAz;
    this.el = Math.max(-1.55, Math.min(1.55, this.el + dEl));
    this.moved = true;
    this.onChange();
  }

  zoom(f: number) {
    const old = this.dist;
    this.dist *= f;
    const r = norm(this.position());
    if (r < R_MIN * 1.02 || r > R_MAX * 0.99) this.dist = old; // keep the viewer in the valid range
    this.moved = true;
    this.onChange();
  }

  position(): Vec3 {
    const h = Math.cos(this.el) * this.dist;
    const d = add(add(scale(this.e1, h * Math.cos(this.az)), scale(this.e2, h * Math.sin(this.az))), scale(this.pole, Math.sin(this.el) * this.dist));
    return add(this.cam.look_at, d);
  }

  /** Unit vectors (out, along increasing azimuth, along increasing elevation) at the orbit position
   * (az, el), relative to look_at and the pole. */
  private basis(az: number, el: number): [Vec3, Vec3, Vec3] {
    const [ca, sa, ce, se] = [Math.cos(az), Math.sin(az), Math.cos(el), Math.sin(el)];
    const out = add(add(scale(this.e1, ce * ca), scale(this.e2, ce * sa)), scale(this.pole, se));
    const east = add(scale(this.e1, -sa), scale(this.e2, ca));
    const north = add(add(scale(this.e1, -se * ca), scale(this.e2, -se * sa)), scale(this.pole, ce));
    return [out, east, north];
  }

  /** A moving viewer's velocity β (world axes, units of c) at the orbit position: the exported β's
   * components along (out, east, north) of the exported position, kept along those of the new one, so
   * the velocity turns with the viewer (round a look_at at the hole this is the rotation that moves the
   * viewer, a symmetry of the Schwarzschild space-time: a radial fall stays radial). */
  velocity(): Vec3 | undefined {
    const b = this.cam.velocity;
    if (!b || !this.moved) return b;
    const [o0, e0, n0] = this.basis(this.az0, this.el0);
    const [o, e, n] = this.basis(this.az, this.el);
    return add(add(scale(o, dot(b, o0)), scale(e, dot(b, e0))), scale(n, dot(b, n0)));
  }

  /** The camera to draw: the scene's own until the user moves, then the orbit's (velocity turned with it). */
  camera(fovDeg: number, width: number, height: number, time?: number): CameraDesc {
    const position = this.moved ? this.position() : this.cam.position;
    const c: CameraDesc = { ...this.cam, position, fov_deg: fovDeg, width, height };
    if (this.cam.velocity) c.velocity = this.velocity();
    if (time !== undefined) c.time = time;
    return c;
  }
}
