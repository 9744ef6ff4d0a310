// flexdyn explore: the page. Talks to the server on one websocket; all numbers come from
// the server (flexdyn's certified analyses), the page only draws them.
"use strict";

const $ = (id) => document.getElementById(id);
const S = {                       // page state
  ws: null, model: null, fieldsKey: "", view: null, freqs: null, modes: null,
  modeIndex: 0, playing: true, eigen: null, sweep: null, frf: null, response: null,
  pending: {}, busy: new Set(),
};
const PLOT_CFG = { displaylogo: false, responsive: true, modeBarButtonsToRemove: ["toImage"] };
const MARGIN = { l: 55, r: 10, t: 26, b: 38 };
const fmt = (v, d = 10) => (v === null || v === undefined || !isFinite(v)) ? "–" :
  Number(v).toPrecision(d).replace(/(\.\d*?)0+(e|$)/, "$1$2").replace(/\.(e|$)/, "$1");

// ------------------------------------------------------------------ connection
function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  S.ws = ws;
  ws.onopen = () => setStatus();
  ws.onclose = () => { $("status").textContent = "disconnected"; $("status").className = "status"; };
  ws.onmessage = (ev) => onMessage(JSON.parse(ev.data));
}
function send(msg) { if (S.ws && S.ws.readyState === 1) S.ws.send(JSON.stringify(msg)); }

function setStatus() {
  const st = $("status");
  if (S.busy.size) { st.textContent = "computing: " + [...S.busy].join(", "); st.className = "status busy"; }
  else { st.textContent = "up to date"; st.className = "status idle"; }
  document.body.dataset.busy = S.busy.size ? "1" : "0";
}

function onMessage(m) {
  switch (m.type) {
    case "model": onModel(m); break;
    case "busy": S.busy.add(m.channel); setStatus(); break;
    case "done": case "cancelled":
      S.busy.delete(m.channel); setStatus();
      if (m.type === "cancelled" && m.channel === "sweep") $("sweep-status").textContent = "cancelled";
      if (m.type === "cancelled" && m.channel === "search") $("winding").textContent = "search cancelled";
      break;
    case "result": onResult(m.panel, m.data); break;
    case "panel-error": panelMessage(m.panel, m.message); break;
    case "progress": onProgress(m); break;
    case "input-error": onInputError(m); break;
    case "accepted": fieldMessage(m.path, ""); break;
    case "bad-request": console.warn("rejected:", m.message); break;
  }
}

// ------------------------------------------------------------------ model table
function onModel(m) {
  S.model = m; S.view = m.view;
  $("model-name").textContent = "— " + m.name;
  $("model-source").textContent = m.source + (m.damped ? " (damped / controlled)" : "");
  $("save-name").textContent = m.save_name;
  $("save").setAttribute("download", m.save_name);
  const key = m.fields.map((f) => f.path).join("|");
  if (key !== S.fieldsKey) { buildTable(m); S.fieldsKey = key; buildSweepChoices(m); }
  else refreshTable(m);
  fillViewControls(m.view);
  $("frequencies-title").textContent = m.damped ?
    "Damped / closed-loop eigenvalues (certified)" : "Natural frequencies (certified)";
  $("count").disabled = m.damped;
  updateCommands();
}

function sliderRange(v) {
  if (v === 0) return [0, 1];
  return v > 0 ? [v / 2, v * 2] : [v * 2, v / 2];
}

function buildTable(m) {
  const tb = $("model").querySelector("tbody");
  tb.innerHTML = "";
  let lastEl = -2;
  const types = Object.fromEntries(m.elements.map(([i, t]) => [i, t]));
  for (const f of m.fields) {
    const el = f.element === null ? -1 : f.element;
    if (el !== lastEl) {
      const tr = document.createElement("tr"); tr.className = "element";
      const th = document.createElement("th"); th.colSpan = 5;
      th.textContent = el < 0 ? "boundary" : `elements[${el}] (${types[el]})`;
      tr.appendChild(th); tb.appendChild(tr); lastEl = el;
    }
    tb.appendChild(fieldRow(f, el));
  }
}

function fieldRow(f, el) {
  const tr = document.createElement("tr"); tr.dataset.path = f.path;
  const prefix = el < 0 ? "boundary." : `elements[${el}].`;
  const td1 = document.createElement("td"); td1.colSpan = 2; td1.title = f.path;
  const rel = f.path.startsWith(prefix) ? f.path.slice(prefix.length) : f.path;
  const cut = rel.lastIndexOf(".");
  if (cut > 0) { const g = document.createElement("span"); g.className = "group"; g.textContent = rel.slice(0, cut + 1) + "\u200b"; td1.appendChild(g); }
  td1.appendChild(document.createTextNode(rel.slice(cut + 1)));
  const td2 = document.createElement("td");
  const td3 = document.createElement("td");
  const td4 = document.createElement("td"); td4.className = "unit"; td4.textContent = f.unit;
  const msg = document.createElement("span"); msg.className = "msg field-msg"; msg.dataset.path = f.path;
  if (f.kind === "choice") {
    const sel = document.createElement("select"); sel.className = "value"; sel.dataset.path = f.path;
    for (const c of f.choices) { const o = document.createElement("option"); o.value = o.textContent = c; sel.appendChild(o); }
    sel.value = f.value;
    sel.addEventListener("change", () => send({ op: "edit", path: f.path, value: sel.value }));
    td2.appendChild(sel);
  } else {
    const inp = document.createElement("input"); inp.className = "value"; inp.dataset.path = f.path;
    inp.value = String(f.value); inp.dataset.good = String(f.value);
    const [lo, hi] = sliderRange(f.value);
    const sl = document.createElement("input"); sl.type = "range"; sl.min = 0; sl.max = 1000; sl.step = 1;
    sl.dataset.path = f.path;
    const a = document.createElement("input"); a.className = "range-end"; a.value = fmt(lo, 4); a.title = "slider minimum";
    const b = document.createElement("input"); b.className = "range-end"; b.value = fmt(hi, 4); b.title = "slider maximum";
    const place = () => { const lo = +a.value, hi = +b.value, v = +inp.value;
      if (isFinite(lo) && isFinite(hi) && hi > lo && isFinite(v)) sl.value = Math.round(1000 * (v - lo) / (hi - lo)); };
    place();
    let timer = null;
    sl.addEventListener("input", () => {
      const lo = +a.value, hi = +b.value;
      const v = lo + (hi - lo) * (+sl.value) / 1000;
      inp.value = fmt(v, 6);
      clearTimeout(timer);
      timer = setTimeout(() => send({ op: "edit", path: f.path, value: inp.value }), 60);
    });
    inp.addEventListener("keydown", (e) => { if (e.key === "Enter") { inp.blur(); } });
    inp.addEventListener("change", () => { send({ op: "edit", path: f.path, value: inp.value.trim() }); place(); });
    a.addEventListener("change", place); b.addEventListener("change", place);
    td2.appendChild(inp); td3.appendChild(a); td3.appendChild(sl); td3.appendChild(b);
    if (f.shared_with) { const s = document.createElement("span"); s.className = "shared";
      s.textContent = " (shared)"; s.title = `one YAML anchor with ${f.shared_with}: editing either changes both`; td1.appendChild(s); }
  }
  td2.appendChild(msg);
  for (const td of [td1, td2, td3, td4]) tr.appendChild(td);
  return tr;
}

function refreshTable(m) {
  for (const f of m.fields) {
    const inp = document.querySelector(`.value[data-path="${CSS.escape(f.path)}"]`);
    if (!inp) continue;
    if (inp.classList.contains("invalid") || document.activeElement === inp) continue;
    const slider = document.querySelector(`input[type=range][data-path="${CSS.escape(f.path)}"]`);
    if (slider && document.activeElement === slider) continue;
    if (inp.tagName === "SELECT") inp.value = f.value;
    else if (+inp.value !== +f.value) inp.value = String(f.value);
    inp.dataset.good = String(f.value);
  }
}

function fieldMessage(path, text) {
  const span = document.querySelector(`.field-msg[data-path="${CSS.escape(path)}"]`);
  const inp = document.querySelector(`.value[data-path="${CSS.escape(path)}"]`);
  if (span) span.textContent = text;
  if (inp) inp.classList.toggle("invalid", !!text);
}

function onInputError(m) {
  if (m.op === "edit" && m.path) { fieldMessage(m.path, m.message); return; }
  const panel = { view: "frf", search: "splane", sweep: "sweep" }[m.op] || "frf";
  panelMessage(panel === "splane" ? "eigen" : panel, m.message);
}

function panelMessage(panel, text) {
  const id = { frequencies: "frequencies", spectrum: "frequencies", modes: "modes", frf: "frf", response: "response",
               eigen: "splane", sweep: "sweep", update: "frequencies", search: "splane" }[panel] || panel;
  const box = $(id + "-msg"); if (box) box.textContent = text;
  if (panel === "sweep") $("sweep-status").textContent = "failed";
}

// ------------------------------------------------------------------ view controls
function fillViewControls(v) {
  const set = (id, val) => { const e = $(id); if (document.activeElement !== e) e.value = val ?? ""; };
  set("count", v.count);
  set("frf-input", v.frf.input); set("frf-output", v.frf.output); set("frf-omega", v.frf.omega || "");
  set("resp-input", v.response.input); set("resp-output", v.response.output); set("resp-tmax", v.response.t_max);
  $("resp-step").checked = !!v.response.step;
  if (!$("region").value) $("region").value = v.region;
}

function sendView(extra) { send({ op: "view", ...extra }); }

function wireControls() {
  $("count").addEventListener("change", () => sendView({ count: parseInt($("count").value, 10) }));
  $("frf-apply").addEventListener("click", () => sendView({ frf: {
    input: $("frf-input").value.trim(), output: $("frf-output").value.trim(),
    omega: $("frf-omega").value.trim() || null, log: true } }));
  $("resp-apply").addEventListener("click", () => {
    const t = parseFloat($("resp-tmax").value);
    if (!(t > 0)) { panelMessage("response", "t_max must be a positive number of seconds"); return; }
    sendView({ response: { input: $("resp-input").value.trim(), output: $("resp-output").value.trim(),
      t_max: t, step: $("resp-step").checked } });
  });
  $("mode-select").addEventListener("change", () => { S.modeIndex = +$("mode-select").value; drawModeFrame(0, true); });
  $("mode-play").addEventListener("click", () => { S.playing = !S.playing; $("mode-play").textContent = S.playing ? "pause" : "play"; });
  $("search").addEventListener("click", () => {
    const r = $("region").value.split(":").map(Number);
    if (r.length !== 4 || r.some((x) => !isFinite(x))) { panelMessage("eigen", `expected RE_MIN:RE_MAX:IM_MIN:IM_MAX, got '${$("region").value}'`); return; }
    search(r);
  });
  $("search-cancel").addEventListener("click", () => send({ op: "cancel", job: "search" }));
  $("sweep-run").addEventListener("click", runSweep);
  $("sweep-cancel").addEventListener("click", () => send({ op: "cancel", job: "sweep" }));
  $("sweep-path").addEventListener("change", sweepDefaults);
  $("open-file").addEventListener("change", openFile);
  $("copy").addEventListener("click", async () => {
    try { await navigator.clipboard.writeText($("commands").textContent); $("copy-msg").textContent = "copied"; }
    catch (e) { $("copy-msg").textContent = "select the text and copy it (" + e.name + ")"; }
  });
}

function search(r) {
  $("splane-msg").textContent = ""; $("region").value = r.map((x) => fmt(x, 5)).join(":");
  send({ op: "search", region: r });
}

// ------------------------------------------------------------------ results
function onResult(panel, d) {
  const box = $(({ eigen: "splane", spectrum: "frequencies" }[panel] || panel) + "-msg");
  if (box) box.textContent = "";
  if (panel === "frequencies") { S.freqs = d; drawFrequencies(d); drawSplane(); if (S.frf) drawFrf(S.frf); }
  else if (panel === "modes") { S.modes = d; drawModesSelector(d); }
  else if (panel === "frf") { S.frf = d; drawFrf(d); }
  else if (panel === "response") { S.response = d; drawResponse(d); }
  else if (panel === "spectrum") { S.spectrum = d; drawDampedTable(d); drawSplane(); }
  else if (panel === "eigen") { S.eigen = d; drawEigen(d); drawSplane(); }
  else if (panel === "sweep") { S.sweep = d; drawSweep(d); $("sweep-status").textContent = "done"; $("sweep-progress").value = 1; }
  updateCommands();
}

function table(id, head, rows) {
  const t = $(id);
  t.querySelector("thead").innerHTML = "<tr>" + head.map((h) => `<th>${h}</th>`).join("") + "</tr>";
  const tb = t.querySelector("tbody"); tb.innerHTML = "";
  for (const r of rows) { const tr = document.createElement("tr");
    for (const c of r) { const td = document.createElement("td"); td.textContent = c; tr.appendChild(td); }
    tb.appendChild(tr); }
}

function drawFrequencies(d) {
  const rows = d.omega.map((w, i) => [i + 1, fmt(d.hz[i]), fmt(w),
    ((d.upper[i] - d.lower[i]) / (2 * w)).toExponential(1), d.multiplicity[i]]);
  table("frequencies", ["mode", "f [Hz]", "ω [rad/s]", "± (rel.)", "mult."], rows);
  $("certificate").textContent = `${d.rigid_body_modes} rigid-body mode(s); complete below ` +
    `${fmt(d.bound, 6)} rad/s. Certified: ${d.certificate}.`;
}

function drawDampedTable(d) {
  const rows = [];
  d.re.forEach((re, i) => { if (d.im[i] >= 0) rows.push([rows.length + 1, fmt(d.im[i] / (2 * Math.PI)), fmt(d.im[i]),
    fmt(d.hz[i]), fmt(d.zeta[i], 6), fmt(re)]); });
  table("frequencies", ["#", "Im s / 2π [Hz]", "Im s [rad/s]", "|s| / 2π [Hz]", "ζ", "Re s [1/s]"], rows);
  $("certificate").textContent = `Region Re [${d.region[0]}, ${d.region[1]}], Im [${d.region[2]}, ` +
    `${d.region[3]}], winding number ${d.winding_number}. Certified: ${d.certificate}.`;
}

function drawModesSelector(d) {
  const sel = $("mode-select"); const keep = S.modeIndex;
  sel.innerHTML = "";
  d.modes.forEach((m, i) => { const o = document.createElement("option"); o.value = i;
    o.textContent = `${m.number}: ${fmt(m.hz, 6)} Hz`; sel.appendChild(o); });
  S.modeIndex = Math.min(keep, d.modes.length - 1); sel.value = S.modeIndex;
  drawModeFrame(0, true);
}

function modeGeometry(m, phase, scale) {
  const c = Math.cos(phase);
  if (m.x) return { x: m.x, y: m.w.map((w) => scale * w * c) };
  const P = m.position, U = m.displacement;
  return { x: P.map((p, i) => p[0] + scale * U[i][0] * c), y: P.map((p, i) => p[1] + scale * U[i][1] * c),
           z: P.map((p, i) => p[2] + scale * U[i][2] * c) };
}

function drawModeFrame(t, fresh) {
  const d = S.modes; if (!d || !d.modes.length) return;
  const m = d.modes[S.modeIndex];
  const extent = m.x ? (m.x[m.x.length - 1] - m.x[0]) :
    Math.max(...m.position.map((p) => Math.hypot(p[0], p[1], p[2])));
  const umax = m.x ? Math.max(...m.w.map(Math.abs)) :
    Math.max(...m.displacement.map((u) => Math.hypot(u[0], u[1], u[2])));
  const scale = 0.15 * (extent || 1) / (umax || 1);
  const g = modeGeometry(m, 2 * Math.PI * t, scale);
  const plot = $("modes-plot");
  if (d.geometry === "spatial") {
    const g0 = modeGeometry(m, Math.PI / 2, scale);
    const traces = [{ type: "scatter3d", mode: "lines", x: g0.x, y: g0.y, z: g0.z, line: { color: "#bbb" }, name: "undeformed" },
                    { type: "scatter3d", mode: "lines", x: g.x, y: g.y, z: g.z, line: { color: "#1f5fa8", width: 5 }, name: `mode ${m.number}` }];
    if (fresh) Plotly.react(plot, traces, { margin: { l: 0, r: 0, t: 20, b: 0 }, showlegend: false,
      scene: { aspectmode: "data" }, title: { text: `mode ${m.number}: ${fmt(m.hz, 7)} Hz`, font: { size: 12 } } }, PLOT_CFG);
    else Plotly.restyle(plot, { x: [g.x], y: [g.y], z: [g.z] }, [1]);
  } else {
    const yname = d.geometry === "planar" ? "w (scaled)" : "z [m]";
    const gy = d.geometry === "planar" ? g.y : g.z;
    const x0 = d.geometry === "planar" ? m.x : m.position.map((p) => p[0]);
    const y0 = d.geometry === "planar" ? m.x.map(() => 0) : m.position.map((p) => p[2]);
    const traces = [{ x: x0, y: y0, mode: "lines", line: { color: "#bbb" }, name: "undeformed" },
                    { x: g.x, y: gy, mode: "lines", line: { color: "#1f5fa8", width: 3 }, name: `mode ${m.number}` }];
    if (fresh) {
      const lim = 1.2 * scale * (umax || 1) + (d.geometry === "planar" ? 0 : Math.max(...y0.map(Math.abs)));
      Plotly.react(plot, traces, { margin: MARGIN, showlegend: false, xaxis: { title: { text: "x [m]" } },
        yaxis: { title: { text: yname }, range: [-lim - 1e-9, lim + 1e-9], scaleanchor: d.geometry === "planar" ? undefined : "x" },
        title: { text: `mode ${m.number}: ${fmt(m.hz, 7)} Hz`, font: { size: 12 } } }, PLOT_CFG);
    } else Plotly.restyle(plot, { x: [g.x], y: [gy] }, [1]);
  }
  $("modes-info").textContent = `ω = ${fmt(m.omega)} rad/s; Rayleigh-quotient check ${m.rayleigh_error.toExponential(1)}; ` +
    `drawn exaggerated (${fmt(scale, 2)}×${m.x ? " max |w| = 1" : ""}).`;
}

function animate(ts) {
  if (S.playing && S.modes && S.modes.modes.length && !document.hidden) drawModeFrame((ts / 1000) * 0.8, false);
  setTimeout(() => requestAnimationFrame(animate), 50);
}

function drawFrf(d) {
  const label = `${d.label} [${d.units}]`;
  const res = (S.freqs && !(S.model && S.model.damped)) ? S.freqs.hz : [];
  const shapes = res.map((f) => ({ type: "line", x0: f, x1: f, yref: "paper", y0: 0, y1: 1,
    line: { color: "#ccc", width: 1 } }));
  Plotly.react("bode-plot", [
    { x: d.hz, y: d.magnitude, mode: "lines", name: "|H|", line: { color: "#1f5fa8" } },
    { x: d.hz, y: d.phase_deg, mode: "lines", name: "phase", xaxis: "x2", yaxis: "y2", line: { color: "#b7791f" } }],
    { margin: MARGIN, showlegend: false, title: { text: `Bode: ${label}`, font: { size: 12 } }, shapes,
      xaxis: { type: "log", anchor: "y", matches: "x2", showticklabels: false },
      xaxis2: { type: "log", anchor: "y2", title: { text: "f [Hz]" } },
      yaxis: { type: "log", domain: [0.4, 1], title: { text: "|H|" }, exponentformat: "power" },
      yaxis2: { domain: [0, 0.34], title: { text: "phase [deg]" } } }, PLOT_CFG);
  // near an undamped resonance |H| is unbounded: frame the polar plots on the bulk of the curve
  const rx = robustRange(d.re), ry = robustRange(d.im), rp = robustRange(d.popov_y);
  const real = d.im.every((v) => v === null || v === 0);
  Plotly.react("nyquist-plot", [{ x: d.re, y: d.im, mode: "lines", line: { color: "#1f5fa8" } }],
    { margin: MARGIN, title: { text: real ? "Nyquist (undamped: H is real)" : "Nyquist (polar)", font: { size: 12 } },
      xaxis: { title: { text: "Re H" }, range: rx, exponentformat: "power" },
      yaxis: { title: { text: "Im H" }, range: ry, exponentformat: "power" } }, PLOT_CFG);
  Plotly.react("popov-plot", [{ x: d.re, y: d.popov_y, mode: "lines", line: { color: "#2f7d4f" } }],
    { margin: MARGIN, title: { text: "modified polar (Popov)", font: { size: 12 } },
      xaxis: { title: { text: "Re H" }, range: rx, exponentformat: "power" },
      yaxis: { title: { text: "ω Im H" }, range: rp, exponentformat: "power" } }, PLOT_CFG);
}

function robustRange(v) {
  const a = v.filter((x) => x !== null && isFinite(x)).sort((p, q) => p - q);
  if (!a.length) return undefined;
  const lo = a[Math.floor(0.03 * (a.length - 1))], hi = a[Math.ceil(0.97 * (a.length - 1))];
  const pad = 0.15 * (hi - lo || Math.abs(hi) || 1);
  return [Math.min(lo, 0) - pad, Math.max(hi, 0) + pad];
}

function drawResponse(d) {
  Plotly.react("response-plot", [{ x: d.t, y: d.y, mode: "lines", line: { color: "#1f5fa8" } }],
    { margin: MARGIN, title: { text: `${d.kind} response ${d.label} [${d.units}]`, font: { size: 12 } },
      xaxis: { title: { text: "t [s]" } }, yaxis: { title: { text: d.label } } }, PLOT_CFG);
  $("response-info").textContent = `error estimate ${d.error_estimate.toExponential(2)} (t ≥ ${fmt(d.t_ref, 3)} s; ` +
    `peak ${d.peak.toExponential(3)}; the page aims at ${d.rtol} of the peak, flexdyn impulse at 1e-6)` +
    (d.unsafe ? ` — UNSAFE: ${d.unsafe}` : "");
}

function drawSplane() {
  const traces = [];
  const shapes = [];
  if (S.freqs && !(S.model && S.model.damped)) {
    const w = S.freqs.omega;
    traces.push({ x: w.map(() => 0).concat(w.map(() => 0)), y: w.concat(w.map((v) => -v)), mode: "markers",
      marker: { symbol: "circle-open", color: "#888", size: 8 }, name: "±iω (undamped)" });
  }
  if (S.spectrum && S.model && S.model.damped) {
    const d = S.spectrum, r = d.region;
    traces.push({ x: d.re, y: d.im, mode: "markers", marker: { symbol: "circle-open", color: "#666", size: 8 },
      name: "eigenvalues in the model's region" });
    shapes.push({ type: "rect", x0: r[0], x1: r[1], y0: r[2], y1: r[3], line: { color: "#aaa", dash: "dot", width: 1 } });
  }
  const e = S.eigen;
  if (e) {
    traces.push({ x: e.re, y: e.im, mode: "markers", marker: { symbol: "x", color: "#c53030", size: 9 }, name: "eigenvalues" });
    const r = e.region;
    shapes.push({ type: "rect", x0: r[0], x1: r[1], y0: r[2], y1: r[3], line: { color: "#1f5fa8", dash: "dot" } });
    for (const b of e.boxes) shapes.push({ type: "rect", x0: b[0], x1: b[1], y0: b[2], y1: b[3], line: { color: "#c53030", width: 1 } });
  }
  if (!traces.length) traces.push({ x: [0], y: [0], mode: "markers", marker: { size: 1, color: "#fff" }, name: "" });
  Plotly.react("splane-plot", traces, { margin: MARGIN, showlegend: false, dragmode: "select",
    shapes, xaxis: { title: { text: "Re s [1/s]" }, zeroline: true }, yaxis: { title: { text: "Im s [rad/s]" } },
    title: { text: "drag a rectangle to search", font: { size: 12 } } }, PLOT_CFG);
}

function drawEigen(d) {
  const rows = d.re.map((re, i) => [fmt(re), fmt(d.im[i]), fmt(d.hz[i], 8), fmt(d.zeta[i], 6), d.multiplicity[i]]);
  const tb = $("roots").querySelector("tbody"); tb.innerHTML = "";
  for (const r of rows) { const tr = document.createElement("tr");
    for (const c of r) { const td = document.createElement("td"); td.textContent = c; tr.appendChild(td); } tb.appendChild(tr); }
  $("winding").textContent = `winding number ${d.winding_number}: ${d.re.length} eigenvalue(s) in ` +
    `Re [${fmt(d.region[0], 6)}, ${fmt(d.region[1], 6)}] × Im [${fmt(d.region[2], 6)}, ${fmt(d.region[3], 6)}], ` +
    `${d.evaluations} evaluations, ${fmt(d.seconds, 3)} s. Certified: ${d.certificate}.`;
  $("winding").dataset.winding = d.winding_number;
  $("winding").dataset.region = JSON.stringify(d.region);
  $("region").value = d.region.map((x) => fmt(x, 6)).join(":");
}

function wireSplane() {
  const plot = $("splane-plot");
  drawSplane();
  plot.on("plotly_selected", (ev) => {
    if (!ev || !ev.range) return;
    const [x0, x1] = ev.range.x, [y0, y1] = ev.range.y;
    Plotly.relayout(plot, { selections: [] });
    if (x1 > x0 && y1 > y0) search([x0, x1, y0, y1]);
  });
}

// ------------------------------------------------------------------ sweep
function buildSweepChoices(m) {
  const sel = $("sweep-path"); sel.innerHTML = "";
  for (const f of m.fields) if (f.kind === "number" && !f.shared_with) {
    const o = document.createElement("option"); o.value = f.path; o.textContent = `${f.path} [${f.unit}]`; sel.appendChild(o); }
  const want = m.view.sweep ? m.view.sweep.split("=")[0] : null;
  if (want && [...sel.options].some((o) => o.value === want)) sel.value = want;
  sweepDefaults();
}
function sweepDefaults() {
  const f = S.model && S.model.fields.find((x) => x.path === $("sweep-path").value);
  if (!f) return;
  const want = S.model.view.sweep;
  if (want && want.startsWith(f.path + "=")) {
    const [a, b, n] = want.split("=")[1].split(":"); $("sweep-start").value = a; $("sweep-stop").value = b; $("sweep-n").value = n;
  } else { const [lo, hi] = sliderRange(f.value); $("sweep-start").value = fmt(lo, 4); $("sweep-stop").value = fmt(hi, 4); }
}
function runSweep() {
  const r = $("region").value.split(":").map(Number);
  const msg = { op: "sweep", path: $("sweep-path").value, start: +$("sweep-start").value,
    stop: +$("sweep-stop").value, n: parseInt($("sweep-n").value, 10), region: r };
  if (![msg.start, msg.stop, msg.n].every(isFinite) || r.length !== 4 || r.some((x) => !isFinite(x))) {
    panelMessage("sweep", "give numbers for from, to, steps and the s-plane region"); return; }
  $("sweep-msg").textContent = ""; $("sweep-progress").value = 0; $("sweep-status").textContent = "running";
  S.sweepRequest = msg; send(msg); updateCommands();
}
function onProgress(m) {
  if (m.panel !== "sweep") return;
  $("sweep-progress").value = m.done / m.total;
  $("sweep-status").textContent = `${m.done} / ${m.total}`;
  drawSweep(m.data);
}
function drawSweep(d) {
  const traces = d.loci.map((L, i) => ({ x: L.re, y: L.im, mode: "lines+markers", marker: { size: 5 }, name: `locus ${i + 1}` }));
  d.loci.forEach((L) => { const k = L.re.findIndex((v) => v !== null);
    if (k >= 0) traces.push({ x: [L.re[k]], y: [L.im[k]], mode: "markers", marker: { symbol: "circle-open", size: 11, color: "#000" }, showlegend: false }); });
  Plotly.react("sweep-plot", traces, { margin: MARGIN, showlegend: false,
    title: { text: `root locus: ${$("sweep-path").value} (o = first value)`, font: { size: 12 } },
    xaxis: { title: { text: "Re s [1/s]" } }, yaxis: { title: { text: "Im s [rad/s]" } } }, PLOT_CFG);
}

// ------------------------------------------------------------------ save / open / commands
async function openFile() {
  const file = $("open-file").files[0]; if (!file) return;
  $("open-msg").textContent = "";
  const text = await file.text();
  const res = await fetch(`/api/model?name=${encodeURIComponent(file.name)}`, { method: "POST", body: text,
    headers: { "Content-Type": "application/x-yaml" } });
  const out = await res.json();
  $("open-msg").textContent = out.ok ? "" : out.error;
  $("open-file").value = "";
  if (out.ok) { S.fieldsKey = ""; S.eigen = null; S.freqs = null; S.modes = null; $("region").value = ""; }
}

function q(s) { return /^[A-Za-z0-9_.:\/=+-]+$/.test(s) ? s : `'${s}'`; }
function updateCommands() {
  if (!S.model) return;
  const M = q(S.model.save_name), v = S.model.view, lines = [];
  if (!S.model.damped) {
    lines.push(`flexdyn frequencies ${M} --count ${v.count} --json`);
    lines.push(`flexdyn modes ${M} --mode ${(S.modes && S.modes.modes[S.modeIndex]) ? S.modes.modes[S.modeIndex].number : 1} --points ${v.points}`);
  }
  const omega = v.frf.omega ? v.frf.omega + (v.frf.log ? " --log" : "") : (S.frf ? S.frf.omega_spec : null);
  if (omega) lines.push(`flexdyn frf ${M} --input ${v.frf.input} --output ${v.frf.output} --omega ${omega}`);
  lines.push(`flexdyn impulse ${M} --input ${v.response.input} --output ${v.response.output} --t-max ${v.response.t_max}${v.response.step ? " --step" : ""}`);
  const region = S.eigen ? S.eigen.region.map((x) => fmt(x, 8)).join(":") : ($("region").value || v.region);
  lines.push(`flexdyn eigenvalues ${M} --region ${region}`);
  const sw = S.sweepRequest;
  if (sw) lines.push(`flexdyn sweep ${M} --param '${sw.path}=${sw.start}:${sw.stop}:${sw.n}' --eigenvalues ${sw.region.join(":")}`);
  lines.push(`flexdyn run ${M} --out out/`);
  $("commands").textContent = lines.join("\n");
}

window.addEventListener("DOMContentLoaded", () => {
  wireControls(); wireSplane(); connect(); requestAnimationFrame(animate);
});
