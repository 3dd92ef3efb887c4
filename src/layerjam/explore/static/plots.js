// layerjam explore: the charts (Plotly.js from the plotly package). Every number drawn comes from the server.
"use strict";
const Plots = (() => {
  const config = { displaylogo: false, responsive: true, toImageButtonOptions: { format: "svg" } };
  const base = { margin: { l: 55, r: 15, t: 10, b: 40 }, legend: { orientation: "h", x: 0, y: -0.22, yanchor: "top", font: { size: 10 } },
    font: { size: 11 }, paper_bgcolor: "white", plot_bgcolor: "white" };
  const axis = (title, extra) => Object.assign({ title: { text: title }, zeroline: true, gridcolor: "#eee", zerolinecolor: "#bbb" }, extra || {});
  const viridis = ["#440154", "#414487", "#2a788e", "#22a884", "#7ad151", "#fde725"];
  let last = null;
  let checked = null;

  function curve() {
    const p = last;
    const c = p.curve;
    const traces = [{ x: c.deflection, y: c.load, name: c.name, mode: "lines", line: { color: "#1f77b4" } }];
    const loads = c.load.filter((v) => v !== null);
    const top = Math.max(...loads.map(Math.abs));
    const low = Math.min(0, ...loads);
    if (p.bounds) {
      for (const [key, dash, name] of [["jammed", "dash", "jammed bound"], ["unjammed", "dot", "unjammed bound"]]) {
        const k = p.bounds[key];
        if (!k) continue;
        const y0 = low < 0 ? -top : 0;
        traces.push({ x: [y0 / k, top / k], y: [y0, top], name, mode: "lines", line: { color: "#888", dash, width: 1 } });
      }
    }
    if (c.first_slip) traces.push({ x: [c.first_slip[0]], y: [c.first_slip[1]], name: "first slip", mode: "markers",
      marker: { symbol: "circle-open", size: 10, color: "#1f77b4", line: { width: 2 } } });
    if (c.full_slip) traces.push({ x: [c.full_slip[0]], y: [c.full_slip[1]], name: "full slip onset", mode: "markers",
      marker: { symbol: "diamond-open", size: 10, color: "#1f77b4", line: { width: 2 } } });
    if (p.measured) traces.push({ x: p.measured.deflection, y: p.measured.load, mode: "markers",
      name: `measured (${p.measured.name}), RMS ${p.measured.rms_mm === null ? "—" : Number(p.measured.rms_mm.toPrecision(4))} mm`,
      marker: { color: "black", size: 4 } });
    if (checked) traces.push({ x: checked.curve.deflection, y: checked.curve.load, name: checked.model, mode: "lines",
      line: { color: "#d62728", dash: "dashdot" } });
    const xs = c.deflection.concat(p.measured ? p.measured.deflection : [], checked ? checked.curve.deflection : []).filter((v) => v !== null);
    const span = Math.max(...xs) - Math.min(0, ...xs) || 1;
    const range = [Math.min(0, ...xs) - 0.03 * span, Math.max(...xs) + 0.08 * span];
    Plotly.react("plot-curve", traces, Object.assign({}, base, {
      legend: { x: 0.99, y: 0.02, xanchor: "right", yanchor: "bottom", bgcolor: "rgba(255,255,255,0.85)", font: { size: 10 } },
      xaxis: axis("deflection at the load point (mm)", { range }), yaxis: axis(c.axis) }), config);
  }

  function shapes() {
    const s = last.shapes;
    if (!s) { Plotly.purge("plot-shapes"); return; }
    const traces = s.lines.map((l, i) => ({ x: l.x, y: l.y, name: l.label, mode: "lines",
      line: { color: viridis[Math.round(i * (viridis.length - 1) / Math.max(s.lines.length - 1, 1))] } }));
    const clamps = s.supports.filter((q) => q.kind === "clamp");
    const rollers = s.supports.filter((q) => q.kind === "roller");
    if (clamps.length) traces.push({ x: clamps.map((q) => q.at[0]), y: clamps.map((q) => q.at[1]), name: "clamp", mode: "markers",
      marker: { symbol: "line-ns-open", size: 28, color: "#333", line: { width: 5 } } });
    if (rollers.length) traces.push({ x: rollers.map((q) => q.at[0]), y: rollers.map((q) => q.at[1] - s.height / 2), name: "support",
      mode: "markers", marker: { symbol: "triangle-up", size: 13, color: "#333" } });
    if (s.loads.length) traces.push({ x: s.loads.map((q) => q[0]), y: s.loads.map((q) => q[1] + s.height / 2), name: "load point",
      mode: "markers", marker: { symbol: "triangle-down", size: 11, color: "#d62728" } });
    Plotly.react("plot-shapes", traces, Object.assign({}, base, { xaxis: axis("x (mm)"),
      yaxis: axis("y (mm)", { scaleanchor: "x", scaleratio: 1 }) }), config);
  }

  function states() {
    const m = last.states;
    if (!m) { Plotly.purge("plot-states"); return; }
    const colors = ["#9ecae1", "#fdae6b", "#e6550d"];
    const scale = [];
    colors.forEach((c, i) => { scale.push([i / 3, c], [(i + 1) / 3, c]); });
    Plotly.react("plot-states", [{ type: "heatmap", x: m.s, y: m.rows, z: m.state, zmin: -0.5, zmax: 2.5, colorscale: scale,
      colorbar: { tickvals: [0, 1, 2], ticktext: m.names, len: 0.9, thickness: 12 },
      hovertemplate: "s = %{x:.3g} mm<br>%{y:.4g}<br>state %{z}<extra></extra>" }],
    Object.assign({}, base, { xaxis: axis("arc length s (mm)"), yaxis: axis(m.axis) }), config);
  }

  function profile() {
    const select = document.getElementById("station");
    const all = last.profiles;
    const stations = [...new Set(all.map((p) => p.s))];
    const keep = select.value;
    select.replaceChildren(...stations.map((s) => new Option(`s = ${Number(s.toPrecision(4))} mm`, String(s))));
    if (stations.map(String).includes(keep)) select.value = keep;
    if (!stations.length) {
      Plotly.react("plot-profile", [], Object.assign({}, base, { annotations: [{ text: "set output.stations and output.load_factors",
        showarrow: false, xref: "paper", yref: "paper", x: 0.5, y: 0.5 }], xaxis: { visible: false }, yaxis: { visible: false } }), config);
      return;
    }
    const at = Number(select.value);
    const shown = all.filter((p) => p.s === at);
    Plotly.react("plot-profile", shown.map((p, i) => ({ x: p.tau, y: p.y, name: p.label, mode: "lines",
      line: { color: viridis[Math.round(i * 5 / Math.max(shown.length - 1, 1))] } })),
    Object.assign({}, base, { xaxis: axis("τ (MPa)"), yaxis: axis("y (mm)") }), config);
  }

  function sweepOne(id, points, x, title, current) {
    const ok = points.filter((p) => !p.error);
    const layout = Object.assign({}, base, { margin: { l: 55, r: 55, t: 30, b: 40 },
      legend: { orientation: "h", x: 0, y: 1.02, yanchor: "bottom", font: { size: 10 } },
      xaxis: axis(`${x}, ${title}`), yaxis: axis("initial stiffness (N/mm)", { color: "#1f77b4", rangemode: "tozero" }),
      yaxis2: axis("first slip (N)", { overlaying: "y", side: "right", color: "#ff7f0e", zeroline: false, rangemode: "tozero" }),
      shapes: [{ type: "line", x0: current, x1: current, yref: "paper", y0: 0, y1: 1, line: { color: "#aaa", dash: "dot" } }] });
    Plotly.react(id, [
      { x: ok.map((p) => p.x), y: ok.map((p) => p.initial_stiffness_N_per_mm), name: "initial stiffness", mode: "lines+markers", line: { color: "#1f77b4" } },
      { x: ok.map((p) => p.x), y: ok.map((p) => p.first_slip_N), name: "first slip", mode: "lines+markers", yaxis: "y2", line: { color: "#ff7f0e" } },
    ], layout, config);
  }

  function sweep(s) {
    const failed = s.pressure.concat(s.layers).filter((p) => p.error).length;
    sweepOne("plot-sweep-pressure", s.pressure.map((p) => Object.assign({ x: 1000 * p.value }, p)), "pressure (kPa)",
      "the rest as on the left", 1000 * s.current.pressure_MPa);
    sweepOne("plot-sweep-layers", s.layers.map((p) => Object.assign({ x: p.value }, p)), "layers n", "h fixed (thinner sheets)",
      s.current.layers);
    document.getElementById("sweep-status").textContent = failed ? `${failed} designs could not be solved` : "";
  }

  return {
    all(p) { last = p; checked = null; curve(); shapes(); states(); profile(); },
    profile,
    sweep,
    check(c) { checked = c; curve(); },
  };
})();
