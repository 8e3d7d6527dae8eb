// The instrumentation of the benchmark (bench/bench_display.py) and of the browser tests
// (tests/server/): loaded only when the page's address asks for it (``?probe``), it watches
// the page (main.js's ``display``) and puts what they read on ``window.overplot``.
//
// Counts, and latencies from the source time stamp (meaningful when the source stamps frames
// with the wall clock, as the benchmark does). Every frame's draw latency is counted, up to
// the first draw that shows it: a draw that coalesces several frames must not hide how long
// the older ones waited.

const MAX_SAMPLES = 5000;
const wallMs = () => performance.timeOrigin + performance.now();

function keep(samples, value) {
  samples.push(value);
  if (samples.length > MAX_SAMPLES) samples.splice(0, samples.length - MAX_SAMPLES);
}

export function attach(display) {
  const stats = {
    messages: 0, frames: 0, draws: 0, lastFrame: null, lastQuicklook: null,
    receiveLatencyMs: [], drawLatencyMs: [], pingMs: [],
  };
  const pings = new Map();
  let undrawnSrc = [];  // source stamps (s) of the frames taken since the last draw
  const afterCommit = new MessageChannel();  // a task queued in a draw runs after its paint
  afterCommit.port1.onmessage = (event) => {
    const now = wallMs();
    for (const src of event.data) keep(stats.drawLatencyMs, now - src * 1000);
  };

  display.watch({
    message(message, taken) {
      stats.messages++;
      if (message.type === "frame") {
        stats.frames++;
        stats.lastFrame = message;
        if (taken) {
          keep(stats.receiveLatencyMs, wallMs() - message.src * 1000);
          undrawnSrc.push(message.src);
        }
      } else if (message.type === "quicklook") {
        stats.lastQuicklook = message;
      } else if (message.type === "pong" && pings.has(message.id)) {
        keep(stats.pingMs, performance.now() - pings.get(message.id));
        pings.delete(message.id);
      }
    },
    // Drawn means painted: uPlot draws in microtasks at the end of this animation frame, the
    // canvases are rasterized as the frame is committed, and a message posted now is handled
    // in a task after that.
    drew() {
      stats.draws++;
      afterCommit.port2.postMessage(undrawnSrc);
      undrawnSrc = [];
    },
  });

  // The round trip to the server and back (the benchmark's transport baseline).
  function ping() {
    const id = display.link.ping();
    if (id !== null) pings.set(id, performance.now());
    return id;
  }

  window.overplot = {
    stats, store: display.store, panels: display.panels, replay: display.replay, ping, layout: display.layout,
    cursors: display.cursors,
    send: (text) => display.link.send(text),
  };
}
