// The two cursors, A and B, shared by every panel: a click on a chart sets A at its time, a
// shift-click B. Each panel draws both as vertical lines and its readout gives the time of
// each, the delta time B - A and each trace's delta value B - A at the samples nearest them.

import { formatValue } from "./format.js";

const NAMES = ["A", "B"];
const STYLE = { A: { stroke: "#6a3d9a", dash: [] }, B: { stroke: "#6a3d9a", dash: [4, 3] } };

export class Cursors {
  constructor() {
    this.t = { A: null, B: null };
    this.listeners = [];
  }

  // Set cursor ``name`` ("A" or "B") at source time ``t_s`` (null removes it).
  set(name, t_s) {
    if (!NAMES.includes(name)) throw new Error(`a cursor is A or B, not ${name}`);
    this.t[name] = t_s;
    for (const listener of this.listeners) listener();
  }

  clear() {
    this.t = { A: null, B: null };
    for (const listener of this.listeners) listener();
  }

  onChange(listener) {
    this.listeners.push(listener);
  }

  deltaS() {
    return this.t.A === null || this.t.B === null ? null : this.t.B - this.t.A;
  }

  // A chart's click: A, or B with shift, at the time under the pointer.
  attach(u) {
    u.over.addEventListener("click", (event) => {
      // from the chart's own left edge: ``offsetX`` is the target's, a child drawn over it
      const x = event.clientX - u.over.getBoundingClientRect().left;
      this.set(event.shiftKey ? "B" : "A", u.posToVal(x, "x"));
    });
  }

  // Both cursors as vertical lines over the chart ``u`` (its draw hook).
  draw(u) {
    const { ctx, bbox } = u;
    const ratio = u.pxRatio ?? 1;
    const [x0, x1] = [u.scales.x.min, u.scales.x.max];
    ctx.save();
    for (const name of NAMES) {
      const t = this.t[name];
      if (t === null || t < x0 || t > x1) continue;
      const x = Math.round(u.valToPos(t, "x", true));
      ctx.strokeStyle = STYLE[name].stroke;
      ctx.setLineDash(STYLE[name].dash.map((d) => d * ratio));
      ctx.lineWidth = ratio;
      ctx.beginPath();
      ctx.moveTo(x, bbox.top);
      ctx.lineTo(x, bbox.top + bbox.height);
      ctx.stroke();
      ctx.fillStyle = STYLE[name].stroke;
      ctx.font = `bold ${11 * ratio}px sans-serif`;
      ctx.fillText(name, x + 3 * ratio, bbox.top + 12 * ratio);
    }
    ctx.restore();
  }

  // The readout of channel ``name`` of ``store``: each cursor's time, the delta time and each
  // trace's delta value (flight, then the sources predicting it); "" with no cursor set.
  readout(store, name, sources) {
    const { A, B } = this.t;
    if (A === null && B === null) return "";
    const channel = store.channel(name);
    const k = store.channelIndex(name);
    const at = (t) => (t === null ? -1 : store.nearestIndex(t));
    const [i, j] = [at(A), at(B)];
    const parts = [];
    if (A !== null) parts.push(`A ${A.toFixed(2)} s`);
    if (B !== null) parts.push(`B ${B.toFixed(2)} s`);
    const delta = this.deltaS();
    if (delta !== null) parts.push(`<span class="delta-t">Δt ${delta.toFixed(3)} s</span>`);
    // The values' deltas where both cursors are on samples kept.
    if (delta === null || i < 0 || j < 0 || !channel) return parts.join("  ");
    const traces = [["flight", store.flight[k]]];
    for (const source of sources) {
      if (store.session.initialized && channel.predicted.includes(source)) traces.push([source, store.pred[source][k]]);
    }
    for (const [label, column] of traces) {
      const [a, b] = [column[i], column[j]];
      const text = a === null || b === null ? "—" : formatValue(b - a, channel.unit);
      parts.push(`<span class="${label}">Δ${label} ${text}</span>`);
    }
    return parts.join("  ");
  }
}
