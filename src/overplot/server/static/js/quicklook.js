// The last maneuver's quick look (the ``quicklook`` message, server/messages.py): the
// channels' verdicts as badges, the modes per source as a table and on the s-plane (SVG,
// each pole with its 1-sigma bars), and the identified derivatives as bars of estimate over
// the card's value with their 2-sigma bounds, or "not identified". Drawn from the message's
// data only; the hard copy's page draws the same (report/quicklook_plots.py).

const SVG = "http://www.w3.org/2000/svg";
const MARKERS = { flight: "circle", linear: "square", nonlinear: "diamond" };
const fixed = (v, digits) => (v === null || v === undefined ? "" : v.toFixed(digits));

function svgElement(name, attributes, text) {
  const e = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attributes)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

function fillTable(table, headings, rows) {
  table.replaceChildren();
  if (!rows.length) return;
  const head = table.insertRow();
  for (const name of headings) {
    const th = document.createElement("th");
    th.textContent = name;
    head.append(th);
  }
  for (const cells of rows) {
    const row = table.insertRow();
    for (const cell of cells) {
      const td = row.insertCell();
      if (cell instanceof Node) td.append(cell);
      else td.textContent = cell;
    }
  }
}

function badge(text, kind) {
  const span = document.createElement("span");
  span.className = `badge verdict-badge ${kind}`;
  span.textContent = text;
  return span;
}

export class QuickLookView {
  // ``elements``: box, title, verdicts, modes, derivatives (tables), splane, bars (svg),
  // note (the identification's words), text (the lines, folded away); colours from palette.
  constructor(elements, palette) {
    this.e = elements;
    this.palette = palette;
  }

  hide() {
    this.e.box.hidden = true;
  }

  show(message) {
    const e = this.e;
    e.title.textContent = `Maneuver ${message.maneuver}, quick look` +
      (message.axis ? `: ${message.axis.replace("_", " ")} mode` : "");
    this.showVerdicts(message.verdicts ?? []);
    const modes = message.modes ?? [];
    fillTable(e.modes, ["source", "ωn, rad/s", "± 1σ", "ζ", "± 1σ", "fit quality"],
      modes.map((m) => [m.source, fixed(m.wn_radps, 3), fixed(m.wn_sigma_radps, 3), fixed(m.zeta, 3),
        fixed(m.zeta_sigma, 3), fixed(m.quality, 3)]));
    e.modes.dataset.response = message.channel ? `${message.input} to ${message.channel}` : "";
    this.drawSPlane(modes, message.modes_note ?? "");
    const identification = message.identification ?? { identified: false, note: "", derivatives: [] };
    this.drawBars(identification);
    e.text.textContent = message.lines.join("\n");
    e.box.hidden = false;
  }

  // U is blank where the channel was not excited, as in the hard copy's table.
  showVerdicts(verdicts) {
    fillTable(this.e.verdicts, ["channel", "verdict", "U", "noise", "excited"], verdicts.map((v) => {
      const verdict = v.verdict ?? "-";
      return [v.channel, badge(verdict, `verdict-${verdict.replace(" ", "-")}`),
        v.tic === null ? "" : v.tic.toFixed(3), v.noise_rms === null ? "" : v.noise_rms.toPrecision(2),
        v.excited === undefined ? "" : v.excited ? "yes" : "no"];
    }));
    [...this.e.verdicts.rows].slice(1).forEach((row, i) => {
      row.dataset.channel = verdicts[i].channel;
      row.cells[1].className = `verdict-${(verdicts[i].verdict ?? "-").replace(" ", "-")}`;
    });
  }

  drawSPlane(modes, note) {
    const svg = this.e.splane;
    svg.replaceChildren();
    const [W, H, L, B] = [340, 230, 44, 30];  // size, left and bottom margins
    svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
    svg.append(svgElement("text", { x: 4, y: 12, class: "ql-heading" }, "Modes on the s-plane (1σ bars)"));
    if (!modes.length) {
      svg.append(svgElement("text", { x: W / 2, y: H / 2, "text-anchor": "middle" }, `no estimate: ${note}`));
      return;
    }
    const reach = 1.3 * Math.max(...modes.map((m) => Math.max(m.wn_radps, m.roll_pole_radps ?? 0)));
    const x = (re) => L + ((re + reach) / (1.15 * reach)) * (W - L - 8);
    const y = (im) => H - B - ((im + 0.05 * reach) / (1.05 * reach)) * (H - B - 20);
    const line = (x1, y1, x2, y2, cls) => svg.append(svgElement("line", { x1, y1, x2, y2, class: cls }));
    line(x(-reach), y(0), x(0.15 * reach), y(0), "ql-axis");
    line(x(0), y(-0.05 * reach), x(0), y(reach), "ql-axis");
    for (const zeta of [0.1, 0.3, 0.5, 0.7]) {
      const [re, im] = [-zeta * reach, Math.sqrt(1 - zeta * zeta) * reach];
      line(x(0), y(0), x(re), y(im), "ql-grid");
      svg.append(svgElement("text", { x: x(re) + 2, y: y(im) + 10, class: "ql-tick" }, `ζ ${zeta}`));
    }
    for (const v of [-reach, -reach / 2, 0]) {
      svg.append(svgElement("text", { x: x(v), y: H - B + 12, "text-anchor": "middle", class: "ql-tick" }, v.toFixed(1)));
    }
    svg.append(svgElement("text", { x: x(-reach / 2), y: H - 4, "text-anchor": "middle", class: "ql-tick" }, "real part, rad/s"));
    svg.append(svgElement("text", { x: 4, y: y(reach) + 4, class: "ql-tick" }, `${reach.toFixed(1)} j`));
    modes.forEach((m, n) => {
      const colour = this.palette.trace(m.source).colour;
      const [cx, cy] = [x(m.re_radps), y(m.im_radps)];
      const bars = svgElement("g", { stroke: colour, class: "ql-pole", "data-source": m.source });
      if (m.re_sigma_radps !== null) {
        bars.append(svgElement("line", { x1: x(m.re_radps - m.re_sigma_radps), y1: cy, x2: x(m.re_radps + m.re_sigma_radps), y2: cy }));
        bars.append(svgElement("line", { x1: cx, y1: y(m.im_radps - m.im_sigma_radps), x2: cx, y2: y(m.im_radps + m.im_sigma_radps) }));
      }
      const shape = MARKERS[m.source] ?? "circle";
      const mark = shape === "circle" ? svgElement("circle", { cx, cy, r: 4 })
        : svgElement("rect", { x: cx - 3.5, y: cy - 3.5, width: 7, height: 7,
          transform: shape === "diamond" ? `rotate(45 ${cx} ${cy})` : "" });
      mark.setAttribute("fill", "none");
      bars.append(mark);
      if (m.roll_pole_radps !== null) {
        const rx = x(-m.roll_pole_radps);
        bars.append(svgElement("path", { d: `M${rx - 4} ${y(0) - 4}l8 8m0 -8l-8 8` }));
      }
      svg.append(bars);
      svg.append(svgElement("text", { x: L + 6, y: H - B - 8 - 12 * n, fill: colour, class: "ql-tick" },
        `${m.source}: ωn ${m.wn_radps.toFixed(2)}, ζ ${m.zeta.toFixed(2)}`));
    });
  }

  drawBars(identification) {
    const svg = this.e.bars;
    svg.replaceChildren();
    this.e.note.textContent = identification.identified
      ? `Identification (${identification.note}): ${identification.verdict}`
      : `not identified (${identification.note})`;
    const rows = identification.identified ? identification.derivatives.filter((d) => d.card !== 0) : [];
    fillTable(this.e.derivatives, ["derivative", "card", "estimate", "2σ", ""],
      rows.map((d) => [d.name, d.card.toPrecision(4), d.estimate.toPrecision(4), d.bound_2sigma.toPrecision(2),
        d.moved ? badge("wrong", "verdict-disagrees") : ""]));
    const [W, L, R, step] = [340, 60, 10, 16];
    const H = Math.max(60, 36 + step * rows.length);
    svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
    svg.append(svgElement("text", { x: 4, y: 12, class: "ql-heading" }, "Derivatives, estimate / card (2σ bars)"));
    if (!rows.length) {
      svg.append(svgElement("text", { x: W / 2, y: 40, "text-anchor": "middle" }, "not identified"));
      return;
    }
    const ratios = rows.flatMap((d) => [d.estimate / d.card - d.bound_2sigma / Math.abs(d.card),
      d.estimate / d.card + d.bound_2sigma / Math.abs(d.card)]);
    const [lo, hi] = [Math.min(0, ...ratios), Math.max(1.2, ...ratios)];
    const x = (r) => L + ((r - lo) / (hi - lo)) * (W - L - R);
    rows.forEach((d, n) => {
      const yc = 26 + step * n;
      const [ratio, bound] = [d.estimate / d.card, d.bound_2sigma / Math.abs(d.card)];
      svg.append(svgElement("text", { x: L - 4, y: yc + 4, "text-anchor": "end", class: "ql-tick" }, d.name));
      svg.append(svgElement("rect", { x: Math.min(x(0), x(ratio)), y: yc - 5, width: Math.abs(x(ratio) - x(0)),
        height: 10, class: d.moved ? "ql-bar moved" : "ql-bar", "data-name": d.name }));
      svg.append(svgElement("line", { x1: x(ratio - bound), y1: yc, x2: x(ratio + bound), y2: yc, class: "ql-whisker" }));
    });
    const bottom = 26 + step * rows.length;
    svg.append(svgElement("line", { x1: x(1), y1: 18, x2: x(1), y2: bottom - 6, class: "ql-card" }));
    svg.append(svgElement("text", { x: x(1), y: bottom + 6, "text-anchor": "middle", class: "ql-tick" }, "card"));
    svg.append(svgElement("text", { x: x(0), y: bottom + 6, "text-anchor": "middle", class: "ql-tick" }, "0"));
  }
}
