// The pen at the head of a panel's traces. A panel's chart is redrawn whole only a few
// times a second (panel.js: the panels take turns); between those redraws, the samples that
// arrive are inked here, each in the animation frame it arrives, as short line segments on
// a narrow canvas over the right-hand end of the plot, where the chart leaves room for them.
// A whole redraw of eight charts at every frame costs a page more than the frame is long
// without a GPU; the pen costs a few segments, and only its narrow strip is composited anew.

const MARGIN_PX = 4;  // room left of the newest charted sample, for the line on from it

export class Ink {
  constructor(over) {
    this.canvas = document.createElement("canvas");
    this.canvas.className = "ink";
    over.appendChild(this.canvas);
    this.ctx = this.canvas.getContext("2d");
    this.leftPx = 0;  // where the strip starts, CSS px from the plot area's left edge
  }

  // Cover the plot area (``plotWidthPx`` x ``plotHeightPx``, CSS px) from ``fromPx`` to its
  // right edge, blank: the chart under it has just been drawn with everything inked before.
  reset(fromPx, plotWidthPx, plotHeightPx, pxRatio) {
    this.leftPx = Math.max(0, Math.min(plotWidthPx - 1, Math.floor(fromPx) - MARGIN_PX));
    this.pxRatio = pxRatio;
    const width = plotWidthPx - this.leftPx;
    const style = this.canvas.style;
    style.left = `${this.leftPx}px`;
    style.width = `${width}px`;
    style.height = `${plotHeightPx}px`;
    const w = Math.round(width * pxRatio);
    const h = Math.round(plotHeightPx * pxRatio);
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;  // resizing clears it
      this.canvas.height = h;
    } else {
      this.ctx.clearRect(0, 0, w, h);
    }
  }

  // One polyline per trace through samples from..to of the columns (t first), with the
  // chart's own value-to-pixel mapping ``toX``, ``toY`` (CSS px in the plot area).
  draw(columns, from, to, styles, toX, toY) {
    const ctx = this.ctx;
    const r = this.pxRatio;
    const t = columns[0];
    ctx.save();
    ctx.lineWidth = r;
    styles.forEach((style, s) => {
      const values = columns[1 + s];
      ctx.strokeStyle = style.stroke;
      ctx.setLineDash(style.dash ? style.dash.map((d) => d * r) : []);
      ctx.beginPath();
      let pen = false;
      for (let i = from; i <= to; i++) {
        const v = values[i];
        if (v === null || v === undefined) {
          pen = false;
          continue;
        }
        const x = (toX(t[i]) - this.leftPx) * r;
        const y = toY(v) * r;
        if (pen) ctx.lineTo(x, y);
        else ctx.moveTo(x, y);
        pen = true;
      }
      ctx.stroke();
    });
    ctx.restore();
  }
}
