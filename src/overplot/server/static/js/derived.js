// The derived-channel form: a name that states the unit (``nz_minus_1_g``, the channel-name
// rule) and an expression over channels (``nz_g - 1``). The server checks both and computes the
// channel once for every viewer (POST /api/derived, server/derived_columns.py); what it says
// of a wrong one is shown in the message line. An engineer (the operator is one) sees the form.

// ``elements``: the ``form``, its ``name``, ``expression`` and ``panel`` fields (the panel the
// new channel goes on); ``controls`` (js/controls.js) posts with the token; ``onAdded(panel
// index, name)`` once the server has it.
export class DerivedForm {
  constructor(elements, controls, panels, onAdded) {
    this.el = elements;
    this.controls = controls;
    elements.panel.replaceChildren(
      ...Array.from({ length: panels }, (_, i) => new Option(`panel ${i + 1}`, String(i), false, i === panels - 1)),
    );
    elements.form.addEventListener("submit", async (event) => {
      event.preventDefault();
      const name = elements.name.value.trim();
      const expression = elements.expression.value.trim();
      if (await this.define(name, expression)) onAdded(Number(elements.panel.value), name);
    });
  }

  // Define (or replace) one on the server; true when it took it.
  define(name, expression) {
    return this.controls.post("/api/derived", { name, expression }, `derived channel ${name} = ${expression}`, "engineer");
  }

  // The layout's derived channels the server does not have yet (a layout loaded from a file).
  async restore(wanted, have) {
    const known = new Set(have.map((d) => `${d.name}=${d.expression}`));
    for (const d of wanted) {
      if (!known.has(`${d.name}=${d.expression}`)) await this.define(d.name, d.expression);
    }
  }
}
