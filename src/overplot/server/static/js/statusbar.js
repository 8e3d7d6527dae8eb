// The status bar: telemetry rate, data age with the STALE badge, dropped and rejected frames,
// the test point and its models, the maneuver, the viewers. The data age is measured here,
// from the last frame this page received, so the badge also tells of a stalled link.

const STALE_PERIODS = 3;
const AGE_PERIOD_MS = 250;
const AXIS = { longitudinal: "long.", lateral: "lat.-dir." };

// ``elements``: the fields ``rate``, ``age``, ``dropped``, ``rejected``, ``testpoint``,
// ``models``, ``maneuver``, ``viewers``, the badges ``stale`` and ``link``, the banner's
// ``streamNote`` (a new telemetry stream, until initialized on it), a bus-fed server's bus
// (``busItem``, its text ``bus`` and badge ``busLost``), and the ``body`` (its classes
// "stale", "lost" and "bus-lost" colour the page).
export class StatusBar {
  constructor(elements) {
    this.el = elements;
    this.status = null;
    this.session = null;
    this.lastFrameAt = null;   // performance.now() of the last frame message
    this.connected = false;
    this.stale = false;
    this.ageWrittenAt = -Infinity;
    setInterval(() => this.tick(), 50);
  }

  framePeriodS() {
    const rate = this.status ? this.status.telemetry.frame_rate_hz : 0;
    if (rate > 0) return 1 / rate;
    return this.session ? this.session.dt_s : 0.025;
  }

  frameArrived() {
    this.lastFrameAt = performance.now();
    if (this.stale) this.tick();
  }

  setConnected(connected) {
    this.connected = connected;
    this.el.link.hidden = connected;
    this.tick();
  }

  setSession(session) {
    this.session = session;
    this.el.testpoint.textContent = session.testpoint ?? "none selected";
    this.el.models.textContent = session.models.length
      ? session.models.map((m) => `${AXIS[m.axis] ?? m.axis} ${m.order} states (${m.drive})`).join(" · ")
      : "—";
  }

  setStatus(status) {
    this.status = status;
    const t = status.telemetry;
    const el = this.el;
    el.rate.textContent = t.frame_rate_hz > 0 ? `${t.frame_rate_hz.toFixed(1)} Hz` : "no frames";
    el.dropped.textContent = String(t.dropped_total);
    const rejected = Object.entries(t.rejected).map(([k, v]) => `${k} ${v}`).join(", ");
    el.rejected.textContent = String(t.rejected_total);
    el.rejected.title = rejected || "none";
    const m = status.maneuver;
    const state = m.state === "lost" ? "LOST — initialize again" : m.state;
    el.maneuver.textContent = m.number ? `${m.number} · ${state}` : state;
    el.viewers.textContent = String(status.viewers);
    el.body.classList.toggle("lost", m.state === "lost");
    this.showBus(status.bus);
    // The source's time went back (a restarted sender): the old trim is void until the
    // operator initializes on the new stream (status.telemetry.stream, docs/display.md).
    const s = t.stream;
    const fresh = Boolean(s) && !status.initialized;
    el.streamNote.hidden = !fresh;
    el.streamNote.textContent = fresh
      ? `NEW STREAM (${t.new_streams}) — the telemetry time went back from ${s.previous_t_end_s.toFixed(2)} s to ${s.t_start_s.toFixed(2)} s (a restarted source): the old trim is void.`
      : "";
  }

  // A bus-fed server's connection (server/bus_display.py status): "BUS LOST" while it is
  // down, and the last outage after, as the frames of that span never reached the bus.
  showBus(bus) {
    const el = this.el;
    el.busItem.hidden = !bus;
    if (!bus) return;
    const lost = !bus.connected;
    el.busLost.hidden = !lost;
    el.body.classList.toggle("bus-lost", lost);
    const parts = [lost ? `down ${(bus.down_s ?? 0).toFixed(1)} s` : "connected"];
    if (!lost && bus.lag_s !== null) parts.push(`lag ${bus.lag_s.toFixed(2)} s`);
    if (bus.last_gap_s !== null) {
      const at = new Date(bus.last_gap_end * 1000).toLocaleTimeString();
      parts.push(`bus gap ${bus.last_gap_s.toFixed(1)} s (to ${at})`);
    }
    if (bus.missed) parts.push(`missed ${bus.missed}`);
    el.bus.textContent = parts.join(" · ");
  }

  // Staleness is checked every 50 ms, so the badge comes within a few frame periods; the age
  // is written four times a second, as often as it can be read (each write repaints the bar).
  tick() {
    const now = performance.now();
    const ageS = this.lastFrameAt === null ? null : (now - this.lastFrameAt) / 1000;
    const stale = !this.connected || ageS === null || ageS > STALE_PERIODS * this.framePeriodS();
    if (stale !== this.stale || now - this.ageWrittenAt >= AGE_PERIOD_MS) {
      this.ageWrittenAt = now;
      this.el.age.textContent = ageS === null ? "no data" : ageS < 1 ? `${Math.round(ageS * 1000)} ms` : `${ageS.toFixed(1)} s`;
    }
    if (stale !== this.stale) {
      this.stale = stale;
      this.el.stale.hidden = !stale;
      this.el.body.classList.toggle("stale", stale);
    }
  }
}
