// The operator's controls (select test point, initialize, halt) and the hard-copy list.
// Anyone may watch; the controls work only with the operator token, which the page takes
// from the link the server printed (?token=..., then removed from the address bar) or from
// the token field, checks with the server, and keeps for this tab (sessionStorage).

const TOKEN_KEY = "overplot.token";
const REPORTS_EVERY_MS = 5000;
const MESSAGE_FOR_MS = 8000;

// The page's one-line messages (a refusal, a layout loaded), in ``element``, for 8 s each.
export class MessageLine {
  constructor(element) {
    this.element = element;
    this.timer = null;
  }

  show(text, ok = false) {
    this.element.textContent = text;
    this.element.classList.toggle("ok", ok);
    clearTimeout(this.timer);
    this.timer = setTimeout(() => { this.element.textContent = ""; }, MESSAGE_FOR_MS);
  }
}

// ``elements``: the test-point picker ``testpoint``, the buttons ``initialize`` and ``halt``,
// the ``role`` badge, the ``tokenForm`` and its ``token`` field, the ``reports`` list, and
// the ``body`` (its class "operator" hides the token form); ``messages``, a MessageLine;
// ``path(p)``, the server's route ``p`` for the stream shown (js/stream_select.js).
export class Controls {
  constructor(elements, messages, path = (p) => p) {
    this.el = elements;
    this.path = path;
    this.messages = messages;
    this.token = null;
    this.operator = false;
    this.engineer = false;
    this.session = null;
    this.takeTokenFromUrl();
    const el = this.el;
    el.tokenForm.addEventListener("submit", (event) => {
      event.preventDefault();
      this.check(el.token.value.trim(), true);
    });
    el.initialize.addEventListener("click", () => this.post("/api/initialize", {}, "initialized"));
    el.halt.addEventListener("click", () => this.post("/api/halt", {}, "halted"));
    el.testpoint.addEventListener("change", () =>
      this.post("/api/testpoint", { name: el.testpoint.value }, `test point ${el.testpoint.value} selected: initialize when trimmed`));
    this.check(sessionStorage.getItem(TOKEN_KEY), false);
    this.refreshReports();
    setInterval(() => this.refreshReports(), REPORTS_EVERY_MS);
  }

  // Another stream shown: its engine checks the token again, its hard copies are listed.
  streamChanged() {
    this.check(this.token ?? sessionStorage.getItem(TOKEN_KEY), false);
    this.refreshReports();
  }

  takeTokenFromUrl() {
    const url = new URL(location.href);
    const token = url.searchParams.get("token");
    if (token) {
      sessionStorage.setItem(TOKEN_KEY, token);
      url.searchParams.delete("token");
      history.replaceState(null, "", url.pathname + url.search + url.hash);
    }
  }

  async check(token, said) {
    if (!token) {
      this.setEngineer(false);
      this.setOperator(false);
      return;
    }
    try {
      const answer = await fetch(this.path("/api/operator"), { headers: { "X-Operator-Token": token } });
      const reply = answer.ok ? await answer.json() : {};
      const ok = reply.operator === true;
      const engineer = ok || reply.engineer === true;  // the operator is an engineer too
      this.setEngineer(engineer);
      if (engineer) {
        this.token = token;
        sessionStorage.setItem(TOKEN_KEY, token);
      } else {
        sessionStorage.removeItem(TOKEN_KEY);
        if (said) this.messages.show("that is not an operator's or engineer's token: watching only");
      }
      this.setOperator(ok);
    } catch (err) {
      this.messages.show(`could not check the token: ${err.message}`);
    }
  }

  // An engineer drops markers (js/markers.js); the body's class "engineer" shows the form.
  setEngineer(engineer) {
    this.engineer = engineer;
    this.el.body.classList.toggle("engineer", engineer);
    if (engineer && !this.operator) this.el.role.textContent = "Engineer";
  }

  setOperator(operator) {
    this.operator = operator;
    const role = this.el.role;
    this.el.body.classList.toggle("operator", operator);
    role.textContent = operator ? "Operator" : this.engineer ? "Engineer" : "Watching";
    role.classList.toggle("operator", operator);
    role.title = operator ? "You may initialize, halt and select the test point" : "Controls need the operator token";
    this.refreshButtons();
  }

  setSession(session) {
    this.session = session;
    const select = this.el.testpoint;
    const options = session.testpoint ? [] : [new Option("— select —", "", true, true)];
    for (const name of session.testpoints) options.push(new Option(name, name, false, name === session.testpoint));
    select.replaceChildren(...options);
    this.refreshButtons();
  }

  refreshButtons() {
    const selected = Boolean(this.session && this.session.testpoint);
    this.el.testpoint.disabled = !this.operator;
    this.el.initialize.disabled = !this.operator || !selected;
    this.el.halt.disabled = !this.operator || !selected || !this.session.initialized;
  }

  // Post an action ``role`` may take ("operator", or "engineer": markers, derived channels,
  // control.ENGINEER_ACTIONS); true when the server took it (a refusal's line goes to the
  // messages).
  async post(path, body, done, role = "operator") {
    if (!(role === "engineer" ? this.engineer : this.operator)) return false;
    try {
      const answer = await fetch(this.path(path), {
        method: "POST",
        headers: { "Content-Type": "application/json", "X-Operator-Token": this.token },
        body: JSON.stringify(body),
      });
      const reply = await answer.json();
      if (!answer.ok) this.messages.show(reply.error ?? `refused (${answer.status})`);
      else this.messages.show(done, true);
      return answer.ok;
    } catch (err) {
      this.messages.show(`the server did not answer: ${err.message}`);
      return false;
    }
  }

  async refreshReports() {
    try {
      const answer = await fetch(this.path("/api/reports"));
      if (!answer.ok) return;
      const { reports, printing } = await answer.json();
      const list = this.el.reports;
      if (!reports.length) {
        list.textContent = printing === false
          ? "none: this server prints no hard copies (--no-reports)"
          : "none yet (each maneuver's hard copy appears here once it is halted)";
        return;
      }
      list.replaceChildren(...reports.map((r) => {
        const link = document.createElement("a");
        link.href = r.url;
        link.target = "_blank";
        link.rel = "noopener";
        link.textContent = r.name;
        link.title = `${r.modified}, ${Math.round(r.size_bytes / 1024)} KiB`;
        return link;
      }));
    } catch {
      // the server is away; the status bar says so
    }
  }
}
