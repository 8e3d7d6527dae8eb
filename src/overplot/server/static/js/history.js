// The session's maneuvers (GET /api/maneuvers, server/maneuver_history.py): a row each with
// its number, test point, time, each channel's verdict as a badge and its hard copy's link;
// choosing one opens it beside the live view (js/replay.js).

const REFRESH_MS = 2000;

// ``list``: the element the rows go in; ``path(p)``, the server's route for the stream shown;
// ``onOpen(row)`` is told of the maneuver chosen.
export class ManeuverHistory {
  constructor(list, path, onOpen) {
    this.list = list;
    this.path = path;
    this.onOpen = onOpen;
    this.shown = "";
    this.open = null;  // the frames URL of the maneuver open beside the live view
    this.refresh();
    setInterval(() => this.refresh(), REFRESH_MS);
  }

  async refresh() {
    try {
      const answer = await fetch(this.path("/api/maneuvers"));
      if (!answer.ok) return;
      const { maneuvers } = await answer.json();
      const key = JSON.stringify(maneuvers);
      if (key === this.shown) return;
      this.shown = key;
      this.render(maneuvers);
    } catch {
      // the server is away; the status bar says so
    }
  }

  render(maneuvers) {
    if (!maneuvers.length) {
      this.list.textContent = "none yet";
      return;
    }
    this.list.replaceChildren(...maneuvers.slice().reverse().map((row) => this.row(row)));
  }

  row(row) {
    const item = document.createElement("li");
    item.className = "maneuver-row";
    item.dataset.number = String(row.number);
    item.classList.toggle("open", row.frames !== null && row.frames === this.open);
    const open = document.createElement("button");
    open.className = "maneuver-open";
    open.textContent = `M${row.number}`;
    open.title = row.frames ? "Open beside the live view" : "Not recorded (serve --record)";
    open.disabled = row.frames === null;
    open.addEventListener("click", () => {
      this.open = row.frames;
      this.onOpen(row);
      this.shown = "";
      this.refresh();
    });
    const what = document.createElement("span");
    what.className = "maneuver-what";
    what.textContent = `${row.testpoint} · ${row.t_start_s.toFixed(1)}–${row.t_end_s.toFixed(1)} s`;
    const badges = document.createElement("span");
    badges.className = "maneuver-badges";
    for (const v of row.verdicts) {
      const badge = document.createElement("span");
      const verdict = v.verdict ?? "none";
      badge.className = `verdict-badge verdict-${verdict.replace(" ", "-")}`;
      badge.dataset.channel = v.channel;
      badge.dataset.verdict = verdict;
      badge.textContent = v.channel;
      badge.title = `${v.channel}: ${verdict}`;
      badges.append(badge);
    }
    item.append(open, what, badges);
    if (row.report) {
      const link = document.createElement("a");
      link.href = row.report;
      link.target = "_blank";
      link.rel = "noopener";
      link.textContent = "hard copy";
      item.append(link);
    }
    return item;
  }
}
