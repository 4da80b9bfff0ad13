// Orbit controls (mouse, touch, wheel, pinch) around the scene camera's look_at, with the camera's up as
// the pole; the viewer stays within the valid radii 1.01 <= |V| <= 500 (BRIEF).
import { add, cross, dot, norm, normalize, R_MAX, R_MIN, scale, sub, type CameraDesc, type Vec3 } from "./frame";

export class Orbit {
  private e1: Vec3; private e2: Vec3; private pole: Vec3;
  az = 0; el = 0; dist = 1;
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

  /** The camera to draw: the scene's own until the user moves, then the orbit's. */
  camera(fovDeg: number, width: number, height: number): CameraDesc {
    const position = this.moved ? this.position() : this.cam.position;
    return { ...this.cam, position, fov_deg: fovDeg, width, height };
  }
}
