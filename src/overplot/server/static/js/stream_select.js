// The stream this page shows, when its server shows several (serve --bus with more than one
// stream, GET /api/streams): the selector, shown only then. The choice is the address's
// ?stream=NAME, so a link opens the same stream; without it, the server's first.

const REFRESH_MS = 5000;  // streams appear, and their engines stop and start

// The stream the address names (null: the server's first).
export function chosenStream() {
  return new URLSearchParams(location.search).get("stream");
}

// ``path`` on the server, for the stream the address names: every route takes ?stream=.
export function streamPath(path) {
  const name = chosenStream();
  if (!name) return path;
  return `${path}${path.includes("?") ? "&" : "?"}stream=${encodeURIComponent(name)}`;
}

// ``elements``: the ``select`` and its ``label`` (hidden with fewer than two streams);
// ``onChoose(name)`` is called once the address names the stream chosen.
export class StreamSelect {
  constructor(elements, onChoose) {
    this.el = elements;
    this.onChoose = onChoose;
    this.shown = "";
    elements.select.addEventListener("change", () => this.choose(elements.select.value));
    window.addEventListener("popstate", () => {
      this.refresh();
      onChoose(chosenStream());
    });
    this.refresh();
    setInterval(() => this.refresh(), REFRESH_MS);
  }

  async refresh() {
    try {
      const answer = await fetch("/api/streams");
      if (!answer.ok) return;
      const listing = await answer.json();
      this.show(listing.streams.filter((s) => s.stream !== null), chosenStream() ?? listing.default);
    } catch {
      // the server is away; the status bar says so
    }
  }

  show(streams, current) {
    const key = JSON.stringify([streams, current]);
    if (key === this.shown) return;  // rebuilt only when it changed: an open list stays open
    this.shown = key;
    this.el.label.hidden = streams.length < 2;
    this.el.select.replaceChildren(...streams.map((s) => {
      const text = `${s.stream}${s.testpoint ? ` · ${s.testpoint}` : ""}${s.live ? "" : " (engine not live)"}`;
      return new Option(text, s.stream, false, s.stream === current);
    }));
  }

  choose(name) {
    const url = new URL(location.href);
    url.searchParams.set("stream", name);
    history.pushState(null, "", url.pathname + url.search + url.hash);
    this.shown = "";
    this.refresh();
    this.onChoose(name);
  }
}
