// The viewer's websocket: binary messages of UTF-8 JSON (see server/messages.py), each handed
// to onMessage; reconnects by itself with a growing delay (0.5 s to 5 s) when the link drops,
// and at once to ``path()`` (the stream chosen) when asked to (``reopen``).

const decoder = new TextDecoder();
const ACK_EVERY = 2;  // frames (the server's ACK_WINDOW is 8)

export function connect({ onMessage, onOpen, onClose, path = () => "/ws" }) {
  let delayMs = 500;
  let socket = null;
  let retry = null;
  let nextPing = 1;
  let framesTaken = 0;  // frame messages of this connection handled

  function open() {
    const scheme = location.protocol === "https:" ? "wss:" : "ws:";
    socket = new WebSocket(`${scheme}//${location.host}${path()}`);
    socket.binaryType = "arraybuffer";
    socket.onopen = () => {
      delayMs = 500;
      framesTaken = 0;
      onOpen();
    };
    socket.onmessage = (event) => {
      const text = typeof event.data === "string" ? event.data : decoder.decode(event.data);
      let message;
      try {
        message = JSON.parse(text);
      } catch (err) {
        console.error("overplot: a message that is not JSON", err);
        return;
      }
      onMessage(message);
      if (message.type === "frame") {
        // Tell the server what this page has taken: it then sends at most a few frames
        // ahead, so a page that falls behind is sent the newest data, not a backlog. Every
        // other frame is enough for a window of eight, at half the messages to the server.
        framesTaken += 1;
        if (framesTaken % ACK_EVERY === 0) socket.send(`{"type":"ack","frames":${framesTaken}}`);
      }
    };
    socket.onclose = () => {
      onClose();
      retry = setTimeout(open, delayMs);
      delayMs = Math.min(delayMs * 2, 5000);
    };
  }

  open();
  return {
    // Drop this connection and open another now (the page chose another stream).
    reopen() {
      clearTimeout(retry);
      socket.onclose = null;
      socket.onmessage = null;
      socket.close();
      onClose();
      delayMs = 500;
      open();
    },
    // The round trip to the server and back (the benchmark's transport baseline).
    ping() {
      if (socket && socket.readyState === WebSocket.OPEN) {
        const id = nextPing++;
        socket.send(JSON.stringify({ type: "ping", id }));
        return id;
      }
      return null;
    },
    send(text) {
      if (socket && socket.readyState === WebSocket.OPEN) socket.send(text);
    },
  };
}
