// The colours the charts draw in, read from the CSS custom properties of /palette.css, which
// the server renders from overplot/palette.py (the hard copies use the same): a swatch per
// source ("--linear", its band "--linear-fill", its words "--linear-text") and per event kind
// ("--ev-divergence", "--ev-divergence-fill", "--ev-divergence-text").

export class Palette {
  // ``element``: the one whose custom properties hold the palette (the document's root).
  constructor(element) {
    this.style = getComputedStyle(element);
    this.swatches = new Map();
    if (!this.swatch("--flight")) throw new Error("the page has no palette: is /palette.css linked?");
  }

  // {colour, fill, text} of the custom properties ``prefix``, ``prefix-fill``, ``prefix-text``,
  // or null where the palette has none.
  swatch(prefix) {
    if (!this.swatches.has(prefix)) {
      const read = (name) => this.style.getPropertyValue(name).trim();
      const colour = read(prefix);
      this.swatches.set(prefix, colour ? { colour, fill: read(`${prefix}-fill`), text: read(`${prefix}-text`) } : null);
    }
    return this.swatches.get(prefix);
  }

  // A source's trace ("flight" or a model's); a source the palette does not know is "other".
  trace(source) {
    return this.swatch(`--${source}`) ?? this.swatch("--other");
  }

  // An event kind's span and label; a kind the palette does not know is shown as a dropout.
  event(kind) {
    return this.swatch(`--ev-${kind}`) ?? this.swatch("--ev-dropout");
  }
}
