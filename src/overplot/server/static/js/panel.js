// One overplot panel: a channel picker, and a uPlot chart of the measured trace with each
// source's prediction, the tolerance band around each prediction (js/band.js), and the
// detector events (shaded spans, labelled). All panels share one time cursor (uPlot's cursor sync), and
// cursors A and B (js/cursors.js).
//
// The chart is drawn whole by ``update`` a few times a second (main.js lets the panels take
// turns); ``ink`` draws the samples that came since, in every animation frame, with the pen
// of ink.js. A rolling window therefore ends ``HEAD_S`` past the newest sample at each whole
// redraw: the room where the pen writes until the next one.

import { aroundZero, fixed, spanning } from "./scales.js";
import { isClockTime, timeLabels, timeOfDay, timeSpacingPx } from "./clock.js";
import { Ink } from "./ink.js";
import { Cursors } from "./cursors.js";
import { FONT, axis, channelLabel, formatValue } from "./format.js";
import { drawLimits, limitLines, toleranceText, withLimits } from "./limits.js";
import { drawMarkers } from "./markers.js";
import { drawBands } from "./band.js";

// The events' labels (their colours are the palette's, js/palette.js); another kind is
// labelled as a dropout. A demand past a limit is labelled with its own words (what the
// model asked, what the actuator gave: compare/saturation.py).
const EVENT_NAMES = {
  rate_saturation: "rate limit", position_limit: "position limit", divergence: "divergence", dropout: "dropout",
  demanded_rate: "demanded rate", demanded_travel: "demanded travel",
};
const DETAILED_EVENTS = new Set(["demanded_rate", "demanded_travel"]);
const SURFACE_EVENTS = new Set(["rate_saturation", "position_limit"]);
const SYNC_KEY = "overplot-time";
const TRACE_WIDTH_PX = 1;
const HEAD_S = 0.8;  // more than the time between two whole redraws of a panel (main.js)
const TIME_LABEL = { seconds: "t, s (source time)", clock: "source time of day, UTC" };

// Canvas pixels per CSS pixel (uPlot draws at the device's resolution).
const px = (u) => u.pxRatio ?? window.devicePixelRatio ?? 1;

// A panel in ``parent``, drawn in the colours of ``palette`` (js/palette.js), with the
// default scales of ``catalog`` (js/channels.js), with the page's ``cursors`` (js/cursors.js);
// ``onChannel(index, name)`` and
// ``onFixed(name, halfRange)`` are told of the user's choices.
export class Panel {
  constructor(index, parent, { palette, catalog, cursors, onChannel, onFixed }) {
    this.index = index;
    this.cursors = cursors ?? new Cursors();  // a panel alone has its own
    this.palette = palette;
    this.catalog = catalog;
    this.root = document.createElement("section");
    this.root.className = "panel";
    this.root.dataset.index = String(index);
    this.root.innerHTML = `
      <div class="panel-head">
        <select class="channel" aria-label="channel of panel ${index + 1}"></select>
        <span class="trim"></span>
        <input class="fixed" type="number" min="0" step="any" aria-label="fixed half-range"
               title="Fixed scale: ± this many units about zero">
        <span class="readout"></span>
      </div>
      <div class="cursor-readout"></div>
      <div class="panel-plot"></div>`;
    parent.appendChild(this.root);
    this.picker = this.root.querySelector(".channel");
    this.trimText = this.root.querySelector(".trim");
    this.fixedInput = this.root.querySelector(".fixed");
    this.readout = this.root.querySelector(".readout");
    this.cursorReadout = this.root.querySelector(".cursor-readout");
    this.plotBox = this.root.querySelector(".panel-plot");
    this.picker.addEventListener("change", () => onChannel(this.index, this.picker.value));
    this.fixedInput.addEventListener("change", () => {
      const value = Number(this.fixedInput.value);
      if (Number.isFinite(value) && value > 0) onFixed(this.channel, value);
    });
    this.plot = null;
    this.channel = null;
    this.builtFor = null;
    this.yRange = [-1, 1];
    this.xRange = [0, 20];
    this.widths = [];
    this.store = null;
    this.pen = null;
    this.inkedUntil = null;  // source time of the newest sample drawn, by the chart or the pen
    this.redrawnAtMs = -Infinity;  // performance.now() of the last whole redraw
    this.mustRedraw = true;  // the chart shows something else than the store: redraw it now
    new ResizeObserver(() => this.resize()).observe(this.plotBox);
  }

  // Point the panel at a channel of the store's session (rebuilding the chart if needed).
  configure(store, channelName) {
    this.store = store;
    const session = store.session;
    this.picker.replaceChildren(
      ...session.channels.map((c) => new Option(channelLabel(c), c.name, false, c.name === channelName)),
    );
    this.channel = channelName;
    const key = `${session.epoch}/${channelName}`;
    if (this.builtFor === key) return;
    this.builtFor = key;
    this.yRange = null;
    this.mustRedraw = true;
    this.build(store.channel(channelName), session.sources);
  }

  build(channel, sources) {
    if (this.plot) this.plot.destroy();
    this.sources = sources;
    const series = [{}];
    // One-pixel lines: the canvas rasterizes them on a fast path, where a wider line is
    // stroked as a polygon at more than twice the cost of the whole redraw (measured in
    // headless Chromium without a GPU; docs/benchmarks.md). Colour and dash tell them apart.
    for (const source of sources) {
      series.push({
        label: source,
        stroke: this.palette.trace(source).colour,
        width: TRACE_WIDTH_PX,
        dash: source === "nonlinear" ? [6, 3] : undefined,
        points: { show: false },
      });
    }
    // Measured on top: where a prediction agrees it hides under the black trace; where they
    // part, both are plain to see.
    series.push({ label: "flight", stroke: this.palette.trace("flight").colour, width: TRACE_WIDTH_PX, points: { show: false } });
    this.penStyles = series.slice(1).map(({ stroke, dash }) => ({ stroke, dash }));
    const { width, height } = this.size();
    this.plot = new uPlot(
      {
        width,
        height,
        legend: { show: false },
        cursor: {
          sync: { key: SYNC_KEY, setSeries: false },
          // No drag on these charts, so no click is a drag's end: uPlot would swallow one
          // whose press and release it placed apart (js/cursors.js sets A and B by clicks).
          drag: { x: false, y: false, setScale: false, click: () => {} },
          points: { show: false },
        },
        scales: {
          x: { time: false, range: () => this.xRange },
          y: { range: () => this.yRange ?? [-1, 1] },
        },
        axes: [
          { ...axis(TIME_LABEL.seconds, 30), values: timeLabels, space: timeSpacingPx },
          axis(channel ? channel.unit || channel.title : "", 58),
        ],
        series,
        hooks: {
          drawClear: [(u) => this.drawUnder(u)],
          draw: [(u) => {
            this.drawLabels(u);
            drawLimits(u, this.limits ?? [], this.palette);
            drawMarkers(u, this.store.markers, this.xRange, this.palette.swatch("--marker")?.colour, px(u), FONT);
            this.cursors.draw(u);
            this.resetInk(u);
          }],
          setCursor: [(u) => this.showReadout(u)],
        },
      },
      [[], ...series.slice(1).map(() => [])],
      this.plotBox,
    );
    this.pen = new Ink(this.plot.over);
    this.cursors.attach(this.plot);
    this.inkedUntil = null;
  }

  // The source time at the page's ``clientX`` on this chart (null off its plotting area).
  timeAt(clientX) {
    const u = this.plot;
    if (!u) return null;
    const left = clientX - u.over.getBoundingClientRect().left;
    return left < 0 || left > u.over.clientWidth ? null : u.posToVal(left, "x");
  }

  size() {
    return { width: Math.max(this.plotBox.clientWidth, 100), height: Math.max(this.plotBox.clientHeight, 60) };
  }

  resize() {
    const size = this.size();
    if (!this.plot || (size.width === this.plot.width && size.height === this.plot.height)) return;
    this.plot.setSize(size);
    this.mustRedraw = true;
  }

  setFixed(value) {
    this.fixedInput.value = String(value);
  }

  // Redraw the chart whole from the store.
  update(layout) {
    const store = this.store;
    if (!this.plot || !store || !store.session) return;
    const k = store.channelIndex(this.channel);
    if (k < 0) return;
    const channel = store.session.channels[k];
    this.mustRedraw = false;
    this.redrawnAtMs = performance.now();
    this.inkedUntil = store.newestTime();
    // A strip chart: the traces grow from the left edge until they fill the window, then
    // the window rolls, the newest sample HEAD_S before the right edge; scrolling
    // continuously, the newest is always at the right edge (main.js redraws at every drawing).
    const first = store.t.length ? store.t[0] : 0;
    const end = (this.inkedUntil ?? 0) + (layout.scroll === "continuous" ? 0 : HEAD_S);
    const start = layout.scroll === "continuous" ? end - layout.window_s : Math.max(first, end - layout.window_s);
    this.xRange = [start, start + layout.window_s];
    this.plot.axes[0].label = isClockTime(start) ? TIME_LABEL.clock : TIME_LABEL.seconds;
    const { data, widths } = store.slice(k, store.indexAt(start));
    // store order is [t, flight, sources...]; draw the predictions first, flight on top
    const columns = [data[0], ...data.slice(2), data[1]];
    this.widths = widths;
    const initialized = store.session.initialized;
    if (!initialized) {
      this.yRange = spanning([data[1]], this.catalog.floor(channel.name));
    } else if (layout.scale === "fixed") {
      this.yRange = fixed(layout.fixed[channel.name] ?? this.catalog.fixedHalfRange(channel.name));
    } else {
      // the band goes with the predictions: put them first so extent() widens them by it
      this.yRange = aroundZero(
        [data[1], ...data.slice(2)], widths, this.catalog.floor(channel.name), this.yRange, channel.tolerance,
      );
    }
    this.limits = limitLines(channel, store.session);  // in the auto scales, always in sight
    if (layout.scale !== "fixed") this.yRange = withLimits(this.yRange, this.limits);
    const trim = store.session.trim[channel.name];
    this.trimText.textContent = `${initialized
      ? trim === undefined ? "absolute" : `from trim ${formatValue(trim, channel.unit)} ${channel.unit}`
      : "absolute"}  ${toleranceText(channel)}`;
    this.plot.setData(columns, true);
  }

  // The pen: the samples that came after the chart's newest, from it on.
  ink() {
    const store = this.store;
    const u = this.plot;
    if (!u || !store || !store.session || this.inkedUntil === null || this.mustRedraw) return;
    const newest = store.newestTime();
    if (newest === null || newest <= this.inkedUntil) return;
    const k = store.channelIndex(this.channel);
    if (k < 0) return;
    const { data } = store.slice(k, store.indexAt(this.inkedUntil));
    const columns = [data[0], ...data.slice(2), data[1]];
    this.pen.draw(columns, 0, data[0].length - 1, this.penStyles, (t) => u.valToPos(t, "x"), (v) => u.valToPos(v, "y"));
    this.inkedUntil = newest;
  }

  // After a whole redraw the pen starts again from the chart's newest sample.
  resetInk(u) {
    const t = u.data[0];
    const from = t.length ? u.valToPos(t[t.length - 1], "x") : 0;
    this.pen.reset(from, u.bbox.width / px(u), u.bbox.height / px(u), px(u));
  }

  // The readout: the values under the cursor or, with the cursor away, the newest sample
  // (main.js has every panel show it at the same moment, a few times a second).
  showReadout(u) {
    const i = u.cursor.idx;
    if (i === null || i === undefined || u.cursor.left < 0) this.showNewest();
    else this.writeReadout("t", u.data, i);
  }

  refreshReadout() {
    if (this.plot) this.showReadout(this.plot);
    if (this.store?.session) this.cursorReadout.innerHTML = this.cursors.readout(this.store, this.channel, this.sources);
  }

  showNewest() {
    const store = this.store;
    const k = store ? store.channelIndex(this.channel) : -1;
    if (k < 0 || !store.t.length) {
      this.readout.textContent = "";
      return;
    }
    const { data } = store.slice(k, store.t.length - 1);
    this.writeReadout("now", [data[0], ...data.slice(2), data[1]], 0);
  }

  // ``columns`` as the chart's: [t, each source, flight].
  writeReadout(label, columns, i) {
    const store = this.store;
    const channel = store && store.session ? store.channel(this.channel) : null;
    if (!channel || i < 0 || i >= columns[0].length) {
      this.readout.textContent = "";
      return;
    }
    const t = columns[0][i];
    const when = isClockTime(t) ? timeOfDay(t, 0.01) : `${t.toFixed(2)} s`;
    const parts = [`${label} ${when}`];
    parts.push(`<span class="flight">flight ${formatValue(columns[columns.length - 1][i], channel.unit)}</span>`);
    this.sources.forEach((source, s) => {
      if (store.session.initialized && channel.predicted.includes(source)) {
        parts.push(`<span class="${source}">${source} ${formatValue(columns[1 + s][i], channel.unit)}</span>`);
      }
    });
    this.readout.innerHTML = parts.join("  ");
  }

  // -- drawing under and over the traces ---------------------------------------------
  relevantEvents() {
    const store = this.store;
    return store.events.filter(
      (e) => e.channel === this.channel || e.channel === "*" || SURFACE_EVENTS.has(e.kind),
    );
  }

  drawUnder(u) {
    const { ctx, bbox } = u;
    ctx.save();
    ctx.beginPath();
    ctx.rect(bbox.left, bbox.top, bbox.width, bbox.height);
    ctx.clip();
    drawBands(u, this.sources, this.widths, this.palette, px(u));
    const newest = this.store.newestTime() ?? 0;
    for (const e of this.relevantEvents()) {
      const span = this.eventSpan(u, e, newest);
      if (!span) continue;
      ctx.fillStyle = this.palette.event(e.kind).fill;
      const own = e.channel === this.channel || e.channel === "*";
      const h = own ? bbox.height : 8 * px(u);  // another surface's event: a strip on top
      ctx.fillRect(span[0], bbox.top, span[1] - span[0], h);
    }
    ctx.restore();
  }

  eventSpan(u, e, newest) {
    const [x0, x1] = this.xRange;
    const start = Math.max(e.t_start, x0);
    const end = Math.min(e.t_end ?? newest, x1);
    if (end < x0 || start > x1) return null;
    const left = u.valToPos(start, "x", true);
    const right = Math.max(u.valToPos(end, "x", true), left + 2 * px(u));
    return [left, right];
  }

  // One label per event of this panel's channel, at the top of its span; labels that would
  // overlap the one before go a line lower, three lines at most: one with no room left is
  // not written (its span is still shaded; written over another, both were unreadable).
  drawLabels(u) {
    const { ctx, bbox } = u;
    const newest = this.store.newestTime() ?? 0;
    const line = 13 * px(u);
    const rightEnds = [-Infinity, -Infinity, -Infinity];
    ctx.save();
    ctx.font = `bold ${11 * px(u)}px ${FONT}`;
    ctx.textAlign = "left";  // uPlot leaves the alignment of its last axis label behind
    ctx.textBaseline = "top";
    for (const e of this.relevantEvents()) {
      if (e.channel !== this.channel && e.channel !== "*") continue;
      // a bridged dropout (a few frames late) is shaded only: on a busy link the labels
      // would bury the ones that matter
      if (e.kind === "dropout" && e.detail === "bridged") continue;
      const span = this.eventSpan(u, e, newest);
      if (!span) continue;
      const name = EVENT_NAMES[e.kind] ?? EVENT_NAMES.dropout;
      const what = e.kind === "divergence" ? `${name} (${e.detail})`
        : DETAILED_EVENTS.has(e.kind) && e.detail ? e.detail : name;
      const width = ctx.measureText(what).width;
      const x = Math.max(bbox.left + 2, Math.min(span[0] + 3 * px(u), bbox.left + bbox.width - width - 2));
      const row = rightEnds.findIndex((end) => end < x);
      if (row < 0) continue;
      rightEnds[row] = x + width + 4 * px(u);
      ctx.fillStyle = "rgba(255, 255, 255, 0.75)";
      ctx.fillRect(x - 1, bbox.top + 1 + row * line, width + 2, line);
      ctx.fillStyle = this.palette.event(e.kind).text;
      ctx.fillText(what, x, bbox.top + 2 * px(u) + row * line);
    }
    ctx.restore();
  }
}
