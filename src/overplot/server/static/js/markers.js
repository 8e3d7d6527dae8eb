// The engineers' markers: the form that drops one (now, or at the time under the charts'
// cursor) and the vertical line with its text that every panel draws at each. The markers
// themselves come from the server ("markers" message, server/messages.py) to every page.

// Draw ``markers`` ([{t_s, text}]) on the chart ``u`` over ``xRange``, in ``colour``; ``ratio``
// canvas pixels a CSS pixel.
export function drawMarkers(u, markers, xRange, colour, ratio, font) {
  if (!markers || !markers.length || !colour) return;
  const { ctx, bbox } = u;
  ctx.save();
  ctx.strokeStyle = colour;
  ctx.fillStyle = colour;
  ctx.lineWidth = ratio;
  ctx.font = `${11 * ratio}px ${font}`;
  ctx.textAlign = "left";
  ctx.textBaseline = "bottom";
  for (const m of markers) {
    if (m.t_s < xRange[0] || m.t_s > xRange[1]) continue;
    const x = Math.round(u.valToPos(m.t_s, "x", true));
    ctx.beginPath();
    ctx.moveTo(x, bbox.top);
    ctx.lineTo(x, bbox.top + bbox.height);
    ctx.stroke();
    ctx.fillText(m.text, x + 3 * ratio, bbox.top + bbox.height - 2 * ratio);
  }
  ctx.restore();
}

// ``elements``: the ``form`` with its ``text`` field and ``where`` choice ("now" or
// "cursor"); ``controls`` (js/controls.js) holds the token and whether it is an engineer's;
// ``cursorTime()`` the source time under the charts' cursor (null when none).
export class MarkerForm {
  constructor(elements, controls, messages, path, cursorTime) {
    this.el = elements;
    elements.form.addEventListener("submit", async (event) => {
      event.preventDefault();
      const text = elements.text.value.trim();
      if (!text) return;
      const body = { text };
      if (elements.where.value === "cursor") {
        const t = cursorTime();
        if (t === null) {
          messages.show("no cursor on the charts: point at a moment first, or mark now");
          return;
        }
        body.t_s = t;
      }
      const answer = await fetch(path("/api/marker"), {
        method: "POST",
        headers: { "Content-Type": "application/json", "X-Operator-Token": controls.token ?? "" },
        body: JSON.stringify(body),
      });
      const reply = await answer.json();
      if (!answer.ok) messages.show(reply.error ?? `refused (${answer.status})`);
      else {
        elements.text.value = "";
        messages.show(`marker "${reply.marker.text}" at ${reply.marker.t_s.toFixed(2)} s`, true);
      }
    });
  }
}
