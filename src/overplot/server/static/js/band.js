// The tolerance band about each prediction on a chart: prediction ± the band's half-width
// (the store's widths, one per sample), over each run of samples where both are known. The
// first source's band is shaded; the others' are outlined in their colour (two translucent
// fills on top of each other would muddy both).

// The bands of ``sources`` on the uPlot chart ``u``, whose data are [t, each source, ...],
// in the colours of ``palette``; ``ratio`` is canvas pixels per CSS pixel.
export function drawBands(u, sources, widths, palette, ratio) {
  sources.forEach((source, s) => {
    const { colour, fill } = palette.trace(source);
    drawBand(u, u.data[1 + s], widths, s === 0 ? fill : null, colour, ratio);
  });
}

// One band: filled with ``fill``, or (``fill`` null) its two edges dotted in ``edge``.
function drawBand(u, prediction, widths, fill, edge, ratio) {
  const t = u.data[0];
  const ctx = u.ctx;
  const x = (j) => u.valToPos(t[j], "x", true);
  const y = (j, sign) => u.valToPos(prediction[j] + sign * widths[j], "y", true);
  const known = (j) => prediction[j] !== null && widths[j] !== null && widths[j] !== undefined;
  ctx.save();
  if (fill) ctx.fillStyle = fill;
  else {
    ctx.strokeStyle = edge;
    ctx.lineWidth = ratio;
    ctx.setLineDash([2 * ratio, 3 * ratio]);
  }
  // A band is smooth: one vertex every two pixels is plenty, and a polygon of a few
  // hundred vertices fills several times faster than one of a vertex per sample.
  const across = Math.max(1, Math.floor(u.bbox.width / (2 * ratio)));
  let i = 0;
  while (i < t.length) {
    while (i < t.length && !known(i)) i++;
    const start = i;
    while (i < t.length && known(i)) i++;
    if (i - start < 2) continue;
    const step = Math.max(1, Math.ceil((i - start) / across));
    const run = [];
    for (let j = start; j < i - 1; j += step) run.push(j);
    run.push(i - 1);
    ctx.beginPath();
    run.forEach((j, n) => (n === 0 ? ctx.moveTo(x(j), y(j, 1)) : ctx.lineTo(x(j), y(j, 1))));
    if (fill) {
      for (let n = run.length - 1; n >= 0; n--) ctx.lineTo(x(run[n]), y(run[n], -1));
      ctx.closePath();
      ctx.fill();
    } else {
      run.forEach((j, n) => (n === 0 ? ctx.moveTo(x(j), y(j, -1)) : ctx.lineTo(x(j), y(j, -1))));
      ctx.stroke();
    }
  }
  ctx.restore();
}
