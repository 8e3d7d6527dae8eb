// The status bar: telemetry rate, data age with the STALE badge, dropped and rejected frames,
// the test point and its models, the maneuver, the viewers. The data age is measured here,
// from the last frame this page received, so the badge also tells of a stalled link.

const STALE_PERIODS = 3;
const AGE_PERIOD_MS = 250;
const AXIS = { longitudinal: "long.", lateral: "lat.-dir." };

const $ = (id) => document.getElementById(id);

export class StatusBar {
  constructor() {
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
    $("st-link").hidden = connected;
    this.tick();
  }

  setSession(session) {
    this.session = session;
    $("st-testpoint").textContent = session.testpoint ?? "none selected";
    $("st-models").textContent = session.models.length
      ? session.models.map((m) => `${AXIS[m.axis] ?? m.axis} ${m.order} states (${m.drive})`).join(" · ")
      : "—";
  }

  setStatus(status) {
    this.status = status;
    const t = status.telemetry;
    $("st-rate").textContent = t.frame_rate_hz > 0 ? `${t.frame_rate_hz.toFixed(1)} Hz` : "no frames";
    $("st-dropped").textContent = String(t.dropped_total);
    const rejected = Object.entries(t.rejected).map(([k, v]) => `${k} ${v}`).join(", ");
    $("st-rejected").textContent = String(t.rejected_total);
    $("st-rejected").title = rejected || "none";
    const m = status.maneuver;
    const state = m.state === "lost" ? "LOST — initialize again" : m.state;
    $("st-maneuver").textContent = m.number ? `${m.number} · ${state}` : state;
    $("st-viewers").textContent = String(status.viewers);
    document.body.classList.toggle("lost", m.state === "lost");
  }

  // Staleness is checked every 50 ms, so the badge comes within a few frame periods; the age
  // is written four times a second, as often as it can be read (each write repaints the bar).
  tick() {
    const now = performance.now();
    const ageS = this.lastFrameAt === null ? null : (now - this.lastFrameAt) / 1000;
    const stale = !this.connected || ageS === null || ageS > STALE_PERIODS * this.framePeriodS();
    if (stale !== this.stale || now - this.ageWrittenAt >= AGE_PERIOD_MS) {
      this.ageWrittenAt = now;
      $("st-age").textContent = ageS === null ? "no data" : ageS < 1 ? `${Math.round(ageS * 1000)} ms` : `${ageS.toFixed(1)} s`;
    }
    if (stale !== this.stale) {
      this.stale = stale;
      $("st-stale").hidden = !stale;
      document.body.classList.toggle("stale", stale);
    }
  }
}
