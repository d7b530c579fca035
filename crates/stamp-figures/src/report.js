"use strict";
// Replays a run over the inline map and task-graph SVGs. Position k in 0..n-1 shows slice k;
// position n shows the final solution. Everything drawn per position lives in two overlay
// groups that are emptied and redrawn on every step.
(function () {
  const data = JSON.parse(document.getElementById("run-data").textContent);
  const slices = data.slices;
  const last = slices.length; // the final view
  const SVG = "http://www.w3.org/2000/svg";
  const mapSvg = document.querySelector("#map svg");
  const graphSvg = document.querySelector("#graph svg");
  const mapLayer = document.createElementNS(SVG, "g");
  mapLayer.setAttribute("id", "map-overlay");
  const graphLayer = document.createElementNS(SVG, "g");
  graphLayer.setAttribute("id", "graph-overlay");
  mapSvg.appendChild(mapLayer);
  // Under the vertices, over the edges: the second child after the white background.
  graphSvg.insertBefore(graphLayer, graphSvg.querySelector("rect").nextSibling);

  const f = data.frame;
  const px = (p) => [f.origin[0] + (p[0] - f.min[0]) * f.ppm, f.origin[1] + (f.max[1] - p[1]) * f.ppm];
  const fmt = (v, d) => (v === null || v === undefined ? "–" : Number(v).toFixed(d));

  // Probability → colour, viridis-like: dark purple (0) to yellow (1).
  const STOPS = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  function probColour(p) {
    const t = Math.min(1, Math.max(0, p)) * (STOPS.length - 1);
    const i = Math.min(STOPS.length - 2, Math.floor(t));
    const u = t - i;
    const c = STOPS[i].map((a, k) => Math.round(a + (STOPS[i + 1][k] - a) * u));
    return "rgb(" + c.join(",") + ")";
  }

  function el(layer, tag, attrs) {
    const e = document.createElementNS(SVG, tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    layer.appendChild(e);
    return e;
  }
  const pts = (list) => list.map((p) => p[0].toFixed(1) + "," + p[1].toFixed(1)).join(" ");
  function polyline(points, colour, width, extra) {
    return el(mapLayer, "polyline", Object.assign({ points: pts(points.map(px)), fill: "none",
      stroke: colour, "stroke-width": width, "stroke-linejoin": "round", "stroke-linecap": "round" }, extra || {}));
  }
  function footprint(pose, colour) {
    const d = data.footprint_side / 2, c = Math.cos(pose[2]), s = Math.sin(pose[2]);
    const corners = [[-d, -d], [d, -d], [d, d], [-d, d]].map(([u, v]) => [pose[0] + c * u - s * v, pose[1] + s * u + c * v]);
    el(mapLayer, "polygon", { points: pts(corners.map(px)), fill: colour, "fill-opacity": 0.25,
      stroke: colour, "stroke-width": 1.2, class: "footprint" });
    const tip = px([pose[0] + c * d, pose[1] + s * d]), mid = px(pose);
    el(mapLayer, "line", { x1: mid[0], y1: mid[1], x2: tip[0], y2: tip[1], stroke: colour, "stroke-width": 1.2 });
  }

  const edgeKey = (e) => e.from + " \u2192 " + e.to + " [" + e.option + "]";
  function taskEdge(from, to) {
    return data.task_edges.find((e) => e.from === from && e.to === to);
  }
  function highlightTask(path, colour, width, cls) {
    for (const step of path) {
      const e = taskEdge(step.from, step.to);
      if (!e) continue;
      el(graphLayer, "polyline", { points: pts(e.route), fill: "none", stroke: colour,
        "stroke-width": width, "stroke-opacity": 0.8, "stroke-linecap": "round", class: cls });
    }
  }
  function highlightRegions(names, colour) {
    for (const r of data.regions) {
      if (!names.includes(r.label)) continue;
      el(mapLayer, "polygon", { points: pts(r.outline.map(px)), fill: colour, "fill-opacity": 0.18,
        stroke: colour, "stroke-width": 2.5, class: "hl-region" });
    }
  }

  function table(head, rows) {
    const t = document.createElement("table");
    const tr = t.insertRow();
    for (const h of head) { const th = document.createElement("th"); th.textContent = h; tr.appendChild(th); }
    for (const row of rows) {
      const r = t.insertRow();
      for (const v of row) r.insertCell().textContent = v;
    }
    return t;
  }
  function section(id, heading, content) {
    const box = document.getElementById(id);
    box.replaceChildren();
    const h = document.createElement("h2");
    h.textContent = heading;
    box.appendChild(h);
    if (typeof content === "string") {
      const p = document.createElement("p");
      p.textContent = content;
      box.appendChild(p);
    } else if (content) box.appendChild(content);
    return box;
  }

  // Every plan found up to and including position k, faint, in its probability's colour.
  function drawPlans(k, width) {
    for (let i = 0; i < Math.min(k + 1, slices.length); i++) {
      const o = slices[i].outcome;
      if (o.kind === "plan" && o.base_path.length > 1) {
        polyline(o.base_path, probColour(o.probability), width, { "stroke-opacity": 0.55, class: "plan" });
      }
    }
  }

  function outcomeText(s) {
    const o = s.outcome;
    if (o.kind === "plan") return "plan found: probability " + fmt(o.probability, 3) + ", length " + fmt(o.length, 3) + " (m+rad)";
    if (o.kind === "no_plan") return "slice spent without a plan: " + o.reason;
    return "marked infeasible: " + o.reason;
  }

  // Per TMM edge, its budget and slices so far: the latest record of each edge up to k.
  function timesUpTo(k) {
    const latest = new Map();
    for (let i = 0; i <= k && i < slices.length; i++) latest.set(edgeKey(slices[i].edge), slices[i]);
    const rows = [...latest.entries()].sort((a, b) => b[1].edge_time - a[1].edge_time);
    return table(["TMM edge", "time (s)", "slices"], rows.map(([key, s]) => [key, fmt(s.edge_time, 3), String(s.edge_attempts)]));
  }

  function selectorUpTo(k) {
    let view = null;
    for (let i = Math.min(k, slices.length - 1); i >= 0; i--) if (slices[i].selector) { view = slices[i].selector; break; }
    if (!view) return ["Selector", "this selector shows no values"];
    if (view.kind === "mdp") {
      return ["MDP values (" + view.mdp + ")", table(["task vertex", "V(s)", "chosen action"],
        view.vertices.map((v) => [v.vertex, fmt(v.value, 4), v.action || "–"]))];
    }
    return ["Dijkstra costs", table(["task edge", "cheapest option", "cost"],
      view.edges.map((e) => [e.from + " \u2192 " + e.to, e.option, fmt(e.cost, 3)]))];
  }

  function showSlice(k) {
    const s = slices[k];
    drawPlans(k - 1, 2);
    const names = [...new Set(s.proposal.flatMap((e) => [e.from, e.to]))];
    highlightRegions(names, "#1f6fd1");
    highlightTask(s.proposal, "#1f6fd1", 9, "hl-proposal");
    highlightTask([s.edge], "#f28e2b", 5, "hl-edge");
    if (s.outcome.kind === "plan" && s.outcome.base_path.length > 1) {
      polyline(s.outcome.base_path, probColour(s.outcome.probability), 4, { class: "plan current" });
    }
    document.getElementById("proposal-path").textContent = s.proposal.map((e) => e.from).concat([s.proposal.length ? s.proposal[s.proposal.length - 1].to : ""]).join(" \u2192 ");
    const list = document.createElement("dl");
    const item = (dt, dd) => { const a = document.createElement("dt"); a.textContent = dt; const b = document.createElement("dd"); b.textContent = dd; list.append(a, b); };
    item("slice", s.slice + " (selection " + s.selection + (s.retry ? ", SelectEdge retry" : "") + ")");
    item("proposed path P", s.proposal.map(edgeKey).join(", "));
    item("edge planned", edgeKey(s.edge));
    item("outcome", outcomeText(s));
    item("time", "this slice " + fmt(s.spent, 3) + " s, run " + fmt(s.run_time, 3) + " s");
    section("slice", "Slice " + (k + 1) + " of " + slices.length, list);
    section("times", "Time per TMM edge so far", timesUpTo(k));
    const [heading, content] = selectorUpTo(k);
    section("selector", heading, content);
  }

  function showFinal() {
    const sol = data.solution;
    drawPlans(slices.length - 1, 1.5);
    const m = data.metrics;
    const metrics = table(["metric", "value"], [
      ["time", fmt(m.time, 3) + " s"], ["mem", fmt(m.mem, 3) + " MB"], ["pct", fmt(m.pct, 3) + " ms"],
      ["length", m.length === null ? "–" : fmt(m.length, 3) + " m+rad"],
      ["prob (length-weighted)", fmt(m.prob, 3)], ["slices", String(m.slices)],
      ["edges tried", String(m.edges_tried)], ["plans found", String(m.plans_found)],
      ["selections", String(m.selections)]]);
    if (!sol) {
      document.getElementById("proposal-path").textContent = "no solution";
      section("slice", "No solution within MaxT", metrics);
    } else {
      highlightRegions(sol.task_path, "#2ca02c");
      highlightTask(sol.plans, "#2ca02c", 9, "hl-proposal hl-solution");
      for (const plan of sol.plans) {
        if (plan.base_path.length > 1) polyline(plan.base_path, probColour(plan.probability), 4.5, { class: "solution" });
        // The footprint every metre of base travel (and at each plan's end).
        let run = Infinity, prev = null;
        plan.base_path.forEach((q, i) => {
          if (prev) run += Math.hypot(q[0] - prev[0], q[1] - prev[1]);
          if (run >= 1.0 || i === plan.base_path.length - 1) { footprint(q, probColour(plan.probability)); run = 0; }
          prev = q;
        });
      }
      // The arms from above at each task vertex passed (the footprints are drawn above).
      for (const view of sol.top_views) {
        for (const link of view.links) {
          el(mapLayer, "polygon", { points: pts(link.map(px)), fill: "#fff", "fill-opacity": 0.85,
            stroke: "#111", "stroke-width": 0.8, class: "top-view" });
        }
      }
      document.getElementById("proposal-path").textContent = sol.task_path.join(" \u2192 ");
      const box = section("slice", "Solution: " + sol.task_path.join(" \u2192 ") + (m.fallback ? " (best chain found at MaxT)" : ""), metrics);
      box.appendChild(table(["plan", "space", "probability", "length (m+rad)"],
        sol.plans.map((p) => [p.from + " \u2192 " + p.to, p.space, fmt(p.probability, 3), fmt(p.length, 3)])));
    }
    section("times", "Time per TMM edge", slices.length ? timesUpTo(slices.length - 1) : "no slices recorded");
    const [heading, content] = selectorUpTo(slices.length - 1);
    section("selector", heading, content);
  }

  const slider = document.getElementById("slider");
  const counter = document.getElementById("counter");
  slider.max = String(last);
  function show(k) {
    k = Math.max(0, Math.min(last, k));
    slider.value = String(k);
    mapLayer.replaceChildren();
    graphLayer.replaceChildren();
    if (data.start) el(mapLayer, "polygon", { points: pts(data.start.map(px)), fill: "#555", "fill-opacity": 0.5, stroke: "#000", "stroke-width": 1, class: "start" });
    if (k < last) {
      showSlice(k);
      counter.textContent = "slice " + (k + 1) + " / " + slices.length;
    } else {
      showFinal();
      counter.textContent = "final (" + slices.length + " slices)";
    }
    // The explanation of a run without a solution (written into the page) belongs to the final view.
    const explanation = document.getElementById("explanation");
    if (explanation) explanation.hidden = k < last;
    document.body.dataset.position = String(k);
  }
  document.getElementById("first").onclick = () => show(0);
  document.getElementById("prev").onclick = () => show(Number(slider.value) - 1);
  document.getElementById("next").onclick = () => show(Number(slider.value) + 1);
  document.getElementById("last").onclick = () => show(last);
  slider.oninput = () => show(Number(slider.value));
  document.addEventListener("keydown", (e) => {
    if (e.key === "ArrowRight") show(Number(slider.value) + 1);
    if (e.key === "ArrowLeft") show(Number(slider.value) - 1);
  });
  document.getElementById("summary").textContent = "selector " + data.selector + ", seed " + data.seed + ", " +
    slices.length + " slices recorded; plans in their probability's colour (dark: 0, yellow: 1), proposed path in blue, planned edge in orange.";
  show(slices.length ? 0 : last);
})();
