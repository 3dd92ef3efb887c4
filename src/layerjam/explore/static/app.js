// layerjam explore: the form (one input per case-file key, named by it), live solves, alerts, files.
"use strict";
const $ = (s) => document.querySelector(s);
const AUTO_SWEEP_S = 2; // the sweeps follow every input when one solve takes less than this (s)
const state = { seq: 0, job: null, measured: null, schema: [], timer: null, sweepSeq: 0, checkShown: false };

async function post(url, body) {
  const r = await fetch(url, { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  return r.json();
}
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));

function fmt(v) {
  if (v === null || v === undefined) return "—";
  if (typeof v !== "number") return String(v);
  return String(Number(v.toPrecision(5)));
}

// -- the form ---------------------------------------------------------------------------------------------
function fieldRow(f) {
  const row = document.createElement("div");
  row.className = "field";
  const label = document.createElement("label");
  label.textContent = f.label + (f.unit ? ` (${f.unit})` : "");
  let input;
  if (f.choices) {
    input = document.createElement("select");
    for (const c of f.choices) input.add(new Option(c === "" ? "(default)" : c, c));
  } else {
    input = document.createElement("input");
    input.type = "text";
    input.placeholder = f.hint || (f.unit ? `e.g. 10 ${f.unit}` : "");
  }
  input.name = f.name;
  input.id = "f-" + f.name;
  label.htmlFor = input.id;
  row.append(label, input);
  if (f.slider) {
    const [lo, hi, step] = f.slider;
    const s = document.createElement("input");
    Object.assign(s, { type: "range", min: lo, max: hi, step: step });
    s.value = lo <= 0 && 0 <= hi ? 0 : lo;
    s.dataset.for = f.name;
    s.dataset.unit = f.unit;
    s.setAttribute("aria-label", `${f.label} slider (${f.unit || "number"})`);
    s.addEventListener("input", () => { input.value = f.unit ? `${s.value} ${f.unit}` : s.value; changed(); });
    input.addEventListener("input", () => syncSlider(input));
    row.append(s);
  }
  if (f.hint && !f.choices) {
    const h = document.createElement("small");
    h.textContent = f.hint;
    row.append(h);
  }
  const alert = document.createElement("div");
  alert.className = "alert";
  alert.setAttribute("role", "alert");
  alert.dataset.alertFor = f.name;
  row.append(alert);
  input.addEventListener(f.choices ? "change" : "input", changed);
  return row;
}

function syncSlider(input) {
  const s = document.querySelector(`input[type=range][data-for="${input.name}"]`);
  if (!s) return;
  const m = input.value.trim().match(/^(-?[\d.]+(?:e-?\d+)?)\s*(.*)$/i);
  if (m && m[2] === s.dataset.unit) s.value = m[1];
}

function buildForm(schema) {
  const form = $("#form");
  for (const [title, fields] of schema) {
    const set = document.createElement("fieldset");
    const legend = document.createElement("legend");
    legend.textContent = title;
    set.append(legend, ...fields.map(fieldRow));
    form.append(set);
  }
}

function otherRow(name, value) {
  const f = { name, label: name, unit: "", hint: "" };
  const row = fieldRow(f);
  row.querySelector("input").value = value;
  const x = document.createElement("button");
  x.type = "button";
  x.textContent = "×";
  x.title = `remove ${name}`;
  x.addEventListener("click", () => { row.remove(); changed(); });
  row.insertBefore(x, row.querySelector(".alert"));
  $("#other-rows").append(row);
}

function inputs() {
  return [...document.querySelectorAll("#form [name], #other [name]")];
}

function readFields() {
  const out = {};
  for (const el of inputs()) out[el.name] = el.value;
  return out;
}

function setFields(fields) {
  $("#other-rows").replaceChildren();
  for (const el of inputs()) el.value = el.tagName === "SELECT" ? el.options[0].value : "";
  for (const [name, value] of Object.entries(fields)) {
    const el = document.querySelector(`#form [name="${CSS.escape(name)}"]`);
    if (!el) { otherRow(name, value); continue; }
    if (el.tagName === "SELECT" && ![...el.options].some((o) => o.value === value)) el.add(new Option(value, value));
    el.value = value;
    syncSlider(el);
  }
}

// -- alerts -----------------------------------------------------------------------------------------------
function clearAlerts() {
  for (const a of document.querySelectorAll("[role=alert]")) a.textContent = "";
  for (const el of document.querySelectorAll("[aria-invalid]")) el.removeAttribute("aria-invalid");
}

function showError(error) {
  const key = error.key || "";
  const names = inputs().map((el) => el.name).concat(["measured"]);
  let best = names.includes(key) ? key : "";
  if (!best) for (const n of names) if (key.startsWith(n) && /^[\[.]/.test(key.slice(n.length)) && n.length > best.length) best = n;
  const box = best ? document.querySelector(`[data-alert-for="${CSS.escape(best)}"]`) : $("#alert-general");
  box.textContent = error.message;
  const el = best && document.querySelector(`[name="${CSS.escape(best)}"]`);
  if (el) el.setAttribute("aria-invalid", "true");
}

// -- jobs -------------------------------------------------------------------------------------------------
function progress(r, statusEl) {
  statusEl.textContent = `${Math.round(100 * (r.fraction || 0))} % ${r.message || ""} (${(r.elapsed_s || 0).toFixed(1)} s)`;
}

async function follow(r, isCurrent, statusEl, withBar) {
  while (r.state === "running") {
    if (!isCurrent()) return null;
    if (withBar) { state.job = r.job; $("#progress").hidden = false; $("#progress").value = r.fraction; $("#cancel").hidden = false; }
    progress(r, statusEl);
    await sleep(200);
    r = await (await fetch(`/api/job/${r.job}`)).json();
  }
  if (withBar) { $("#progress").hidden = true; $("#cancel").hidden = true; state.job = null; }
  return isCurrent() ? r : null;
}

function changed() {
  document.body.dataset.busy = "1";
  clearTimeout(state.timer);
  state.timer = setTimeout(solve, 150);
}

async function solve() {
  const seq = ++state.seq;
  document.body.dataset.busy = "1";
  $("#status").textContent = "solving…";
  const r = await follow(await post("/api/solve", { fields: readFields(), measured: state.measured }),
    () => seq === state.seq, $("#status"), true);
  if (!r) return;
  clearAlerts();
  document.body.dataset.busy = "0";
  if (r.state === "error") { showError(r.error); $("#status").textContent = "input error"; return; }
  if (r.state === "cancelled") { $("#status").textContent = "cancelled"; return; }
  render(r.payload);
  $("#status").textContent = `solved in ${fmt(r.payload.notes.run_time_s)} s` + (r.payload.error ? " (partial)" : "");
  document.body.dataset.solved = String(seq);
  if ((r.payload.notes.run_time_s || 0) < AUTO_SWEEP_S) sweep();
  else {
    ++state.sweepSeq;
    if (state.sweepJob) fetch(`/api/job/${state.sweepJob}`, { method: "POST" }); // cancel the stale sweep
    $("#sweep-status").textContent = "this model is slow: press Sweep to solve the designs around this one";
  }
  if (state.checkShown) $("#check-status").textContent = "the design changed: check again";
}

// -- rendering --------------------------------------------------------------------------------------------
function render(p) {
  const box = $("#numbers");
  box.replaceChildren();
  const shown = p.numbers.concat(p.measured ? [{ key: "rms_difference_mm", label: `RMS to ${p.measured.name}`, value: p.measured.rms_mm, unit: "mm" }] : []);
  for (const n of shown) {
    const card = document.createElement("div");
    card.className = "num";
    const label = document.createElement("span");
    label.className = "label";
    label.textContent = n.label;
    const value = document.createElement("span");
    value.dataset.key = n.key;
    value.title = n.value === null ? "not reached or not given by this model" : String(n.value);
    value.textContent = fmt(n.value) + (n.value !== null && n.unit ? ` ${n.unit}` : "");
    card.append(label, value);
    box.append(card);
  }
  const stress = Object.fromEntries(p.numbers.map((n) => [n.key, n.value]));
  if (stress.strength_MPa !== undefined && stress.peak_stress_MPa > stress.strength_MPa) {
    box.querySelector('[data-key="peak_stress_MPa"]').parentElement.classList.add("over");
  }
  const notes = p.notes;
  $("#model-chosen").textContent = notes.model;
  $("#trusted").textContent = notes.trusted === null ? "—" : notes.trusted ? "trusted" : "not trusted";
  $("#trusted").className = notes.trusted ? "good" : "bad";
  $("#regime").textContent = notes.regime ? `in ${notes.regime} (docs/VALIDATION.md)` : "";
  const list = $("#caveats");
  list.replaceChildren();
  const all = notes.notes.concat(p.bounds_note ? [p.bounds_note] : []);
  if (notes.plan) all.unshift(`plan: ${notes.plan.reason || JSON.stringify(notes.plan)}`);
  for (const n of all) { const li = document.createElement("li"); li.textContent = "note: " + n; list.append(li); }
  $("#alert-solver").textContent = p.error || "";
  $("#summary-json").textContent = JSON.stringify(p.summary, null, 2);
  Plots.all(p);
}

async function sweep() {
  const seq = ++state.sweepSeq;
  const first = await post("/api/sweep", { fields: readFields() });
  state.sweepJob = first.job;
  const r = await follow(first, () => seq === state.sweepSeq, $("#sweep-status"), false);
  if (!r) return;
  $("#sweep-status").textContent = r.state === "done" ? "" : r.state === "error" ? r.error.message : r.state;
  if (r.state === "done") Plots.sweep(r.payload);
}

async function check() {
  state.checkShown = true;
  const r = await follow(await post("/api/check", { fields: readFields() }), () => true, $("#check-status"), true);
  if (!r) return;
  if (r.state !== "done") { $("#check-status").textContent = r.state === "error" ? r.error.message : r.state; return; }
  $("#check-status").textContent = r.payload.error || "";
  const c = r.payload;
  const rows = c.rows.map((row) => `<tr><td>${fmt(row.load)}</td><td>${row.regime || "—"}</td><td>${fmt(row.deflection)}</td>` +
    `<td>${fmt(row.reference)}</td><td>${row.relative === null ? "—" : fmt(100 * row.relative) + " %"}</td></tr>`).join("");
  const mine = Object.fromEntries([...document.querySelectorAll("#numbers [data-key]")].map((e) => [e.dataset.key, e.textContent]));
  const nums = c.numbers.filter((n) => ["first_slip_N", "full_slip_N", "initial_stiffness_N_per_mm", "deflection_mm"].includes(n.key))
    .map((n) => `<tr><td>${n.label}</td><td>${mine[n.key] || "—"}</td><td data-check-key="${n.key}">${fmt(n.value)}${n.value === null ? "" : " " + n.unit}</td></tr>`).join("");
  $("#check-out").innerHTML = `<table><tr><th></th><th>this model</th><th>${c.model}</th></tr>${nums}</table>` +
    `<table><tr><th>load</th><th>regime</th><th>deflection (mm)</th><th>${c.model} (mm)</th><th>difference</th></tr>${rows}</table>`;
  Plots.check(c);
}

async function exportFiles() {
  $("#export-files").replaceChildren();
  const r = await follow(await post("/api/export", { fields: readFields(), measured: state.measured, formats: ["png", "svg"] }),
    () => true, $("#export-status"), true);
  if (!r) return;
  if (r.state !== "done") { $("#export-status").textContent = r.state === "error" ? r.error.message : r.state; return; }
  $("#export-status").textContent = "written as layerjam run writes them:";
  for (const name of r.payload.files) {
    const li = document.createElement("li");
    const a = document.createElement("a");
    a.href = `/api/files/${r.payload.token}/${name}`;
    a.download = name;
    a.textContent = name;
    li.append(a);
    $("#export-files").append(li);
  }
}

async function downloadCase() {
  const r = await fetch("/api/toml", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify({ fields: readFields() }) });
  if ((r.headers.get("content-type") || "").includes("json")) { clearAlerts(); showError((await r.json()).error); return; }
  const a = document.createElement("a");
  a.href = URL.createObjectURL(await r.blob());
  a.download = "case.toml";
  document.body.append(a);
  a.click();
  a.remove();
}

async function loadCaseFile(file) {
  const r = await (await fetch("/api/case", { method: "POST", body: await file.text() })).json();
  clearAlerts();
  if (r.error) { showError(r.error); return; }
  setFields(r.fields);
  solve();
}

async function loadMeasured(file) {
  const r = await (await fetch("/api/measured", { method: "POST", headers: { "x-filename": file.name }, body: await file.text() })).json();
  clearAlerts();
  if (r.error) { showError({ key: "measured", message: r.error.message }); return; }
  state.measured = r.token;
  $("#measured-name").textContent = `${r.name}: ${r.points} points`;
  solve();
}

async function start() {
  const info = await (await fetch("/api/start")).json();
  buildForm(info.schema);
  for (const name of info.presets) $("#preset").add(new Option(name, name));
  $("#preset").add(new Option("(as loaded)", ""), 0);
  $("#preset").value = "";
  $("#preset").addEventListener("change", async (e) => {
    if (!e.target.value) return;
    setFields((await (await fetch(`/api/preset/${e.target.value}`)).json()).fields);
    solve();
  });
  $("#case-file").addEventListener("change", (e) => e.target.files[0] && loadCaseFile(e.target.files[0]));
  $("#measured").addEventListener("change", (e) => e.target.files[0] && loadMeasured(e.target.files[0]));
  $("#download-case").addEventListener("click", downloadCase);
  $("#run-check").addEventListener("click", check);
  $("#run-sweep").addEventListener("click", sweep);
  $("#run-export").addEventListener("click", exportFiles);
  $("#cancel").addEventListener("click", () => state.job && fetch(`/api/job/${state.job}`, { method: "POST" }));
  $("#add-key").addEventListener("click", () => { const k = $("#new-key").value.trim(); if (k) { otherRow(k, ""); $("#new-key").value = ""; } });
  $("#station").addEventListener("change", () => Plots.profile());
  setFields(info.fields);
  solve();
}
start();
