// The rolling data of the display: one column per channel for the measured values, one per
// source and channel for the predictions, one per channel for the tolerance band's
// half-width, all sharing one time column. A new session (another test point, an initialize)
// starts the columns again: their meaning changed.

const KEEP_S = 60;          // the longest window a layout may choose
const TRIM_EVERY = 400;     // drop the oldest samples in chunks, not one at a time
// A step longer than this many frame periods is a gap (telemetry/resample.py GAP_PERIODS: a
// bus down, a source paused): the traces break there rather than bridge it with a line.
const GAP_PERIODS = 3;

export class Store {
  constructor() {
    this.session = null;
    this.events = [];
    this.markers = [];  // the engineers' ({t_s, text}), kept across new epochs
    this.clear();
  }

  clear() {
    this.t = [];
    this.flight = [];
    this.pred = {};
    this.w = [];
    this.maneuver = [];
    this.periodS = null;  // breakBefore's
    const n = this.session ? this.session.channels.length : 0;
    for (let k = 0; k < n; k++) {
      this.flight.push([]);
      this.w.push([]);
    }
    for (const source of this.sources()) {
      this.pred[source] = this.session.channels.map(() => []);
    }
  }

  sources() {
    return this.session ? this.session.sources : [];
  }

  setSession(session) {
    this.session = session;
    this.clear();
  }

  channelIndex(name) {
    if (!this.session) return -1;
    return this.session.channels.findIndex((c) => c.name === name);
  }

  channel(name) {
    const k = this.channelIndex(name);
    return k < 0 ? null : this.session.channels[k];
  }

  add(frame) {
    const n = this.flight.length;
    if (!this.session || frame.flight.length !== n) return false;  // from another session
    const last = this.t.length ? this.t[this.t.length - 1] : -Infinity;
    if (frame.t <= last) return false;
    this.breakBefore(last, frame.t);
    this.t.push(frame.t);
    this.maneuver.push(frame.m);
    for (let k = 0; k < n; k++) {
      this.flight[k].push(frame.flight[k]);
      this.w[k].push(frame.w.length ? frame.w[k] : null);
    }
    for (const source of this.sources()) {
      const values = frame.pred[source];
      const columns = this.pred[source];
      for (let k = 0; k < n; k++) columns[k].push(values ? values[k] : null);
    }
    this.trim();
    return true;
  }

  // The period is the last step that was not a gap (the telemetry's rate, which may be
  // slower than the session's dt_s), and no shorter than dt_s.
  breakBefore(last, tS) {
    if (last === -Infinity) return;
    const step = tS - last;
    const period = Math.max(this.periodS ?? 0, this.session.dt_s);
    if (this.periodS !== null && period > 0 && step > GAP_PERIODS * period) {
      this.pushBreak((last + tS) / 2);
    } else {
      this.periodS = step;
    }
  }

  // One sample of nulls at tS: uPlot and the pen (ink.js) lift the line there.
  pushBreak(tS) {
    this.t.push(tS);
    this.maneuver.push(null);
    for (const column of [...this.flight, ...this.w]) column.push(null);
    for (const source of this.sources()) for (const column of this.pred[source]) column.push(null);
  }

  trim() {
    const t = this.t;
    if (t.length < TRIM_EVERY * 2 || t[TRIM_EVERY] > t[t.length - 1] - KEEP_S) return;
    const cut = (column) => column.splice(0, TRIM_EVERY);
    cut(t);
    cut(this.maneuver);
    this.flight.forEach(cut);
    this.w.forEach(cut);
    for (const source of this.sources()) this.pred[source].forEach(cut);
  }

  newestTime() {
    return this.t.length ? this.t[this.t.length - 1] : null;
  }

  // The index of the first sample at or after t_s (binary search: time only increases).
  indexAt(tS) {
    let lo = 0;
    let hi = this.t.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (this.t[mid] < tS) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }

  // The index of the sample nearest t_s (-1 with none, or when t_s is outside the samples kept).
  nearestIndex(tS) {
    const t = this.t;
    if (!t.length || tS < t[0] || tS > t[t.length - 1]) return -1;
    const i = this.indexAt(tS);
    return i > 0 && tS - t[i - 1] < t[i] - tS ? i - 1 : i;
  }

  // The columns uPlot draws for channel k from index i0: [t, flight, each source], and the
  // tolerance half-widths beside them.
  slice(k, i0) {
    const data = [this.t.slice(i0), this.flight[k].slice(i0)];
    for (const source of this.sources()) data.push(this.pred[source][k].slice(i0));
    return { data, widths: this.w[k].slice(i0) };
  }
}
