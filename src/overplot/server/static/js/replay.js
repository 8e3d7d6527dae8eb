// A maneuver read back from the recording (GET /api/maneuvers/{session}/{n}), drawn beside
// the live view with the same panels: its own store and charts, filled once from the
// "session" and "history" the route gives in the live wire format; the live view goes on.

import { Store } from "./store.js";
import { Panel } from "./panel.js";
import { channelsShown } from "./layout.js";

const ROOM_S = 1.0;  // past the maneuver's end: the charts end where a live one's pen would

// ``elements``: the ``box`` shown while a maneuver is open, its ``title``, ``panels`` (their
// parent) and ``close`` button; ``options``, the live panels' (palette, catalog); ``count``
// the panels; ``body`` gets the class "replaying" while one is open.
export class ReplayView {
  constructor(elements, options, count, body) {
    this.el = elements;
    this.body = body;
    this.store = new Store();
    this.options = options;
    this.count = count;
    this.panels = [];  // made when a maneuver is first opened: a page that never opens one has none
    this.row = null;
    elements.close.addEventListener("click", () => this.close());
  }

  async open(row, path) {
    const answer = await fetch(path(row.frames));
    const view = await answer.json();
    if (!answer.ok) throw new Error(view.error ?? `refused (${answer.status})`);
    this.row = row;
    while (this.panels.length < this.count) {
      this.panels.push(new Panel(this.panels.length, this.el.panels,
        { ...this.options, onChannel: () => {}, onFixed: () => {} }));
    }
    this.store.setSession(view.session);
    for (const frame of view.history.frames) this.store.add(frame);
    this.store.markers = [];
    this.el.title.textContent = `Maneuver ${row.number}, ${row.testpoint} (recorded)`;
    this.el.box.hidden = false;
    this.body.classList.add("replaying");
  }

  close() {
    this.row = null;
    this.el.box.hidden = true;
    this.body.classList.remove("replaying");
  }

  // Draw the maneuver whole in the live view's channels (where the recording lacks one, by
  // the live view's own rule: js/layout.js channelsShown).
  draw(channels, layout, markers) {
    if (!this.row || !this.store.session) return;
    this.store.markers = markers;
    const shown = channelsShown(channels, this.store.session.channels.map((c) => c.name), this.options.catalog);
    const t = this.store.t;
    const span = t.length ? t[t.length - 1] - t[0] + ROOM_S : layout.window_s;
    const whole = { ...layout, window_s: span };
    this.panels.forEach((panel, i) => {
      panel.configure(this.store, shown[i]);
      panel.resize();
      panel.update(whole);
    });
  }
}
