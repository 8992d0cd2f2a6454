// report.html of `seapkm design`: tables from the embedded data, sortable columns, a filter.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("design-data").textContent);
  const fmt = (x, d) => (x === null || x === undefined) ? "–" : (typeof x === "number" ? Number(x.toPrecision(d || 4)).toString() : String(x));
  const pct = (m) => (m === null || m === undefined) ? "–" : (100 * m).toFixed(1) + " %";
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({"&": "&amp;", "<": "&lt;", ">": "&gt;", "\"": "&quot;"}[c]));
  const el = (id) => document.getElementById(id);

  const m = data.meta;
  el("meta").textContent = `${m.designs} designs × ${m.motions} motions, ${m.actuators} actuators; ` +
    `${m.feasible} feasible, ${m.pareto} on the Pareto front; ${m.solves} solves (${m.solves_run} in this run, ` +
    `${m.seconds} s${m.workers ? ", " + m.workers + " workers" : ""}); ${m.generated}`;

  // recommended design and its margins
  const rec = data.recommended;
  if (!rec) {
    el("rec-body").innerHTML = "<p class='low'>No design is feasible: relax a limit or widen the ranges. " +
      "The table of infeasible designs below shows what limits each one.</p>";
  } else {
    let h = `<p class="hint">Rule: ${esc(m.recommend_rule)}.</p><div class="kv">`;
    data.variables.forEach((v, i) => { h += `<b>${esc(v.name)}</b><span>${fmt(rec.values[i], 5)} (${esc(v.parameter)}, actuators ${esc(v.actuators)})</span>`; });
    h += "</div>";
    if (rec.margins.length) {
      h += "<table id='margin-table'><tr><th class='text'>limited figure</th><th>worst value</th><th>limit</th><th>margin</th><th class='text'>where</th></tr>";
      rec.margins.forEach((r) => {
        h += `<tr><td class="text">${esc(r.figure)}</td><td>${fmt(r.value)} ${esc(r.unit)}</td><td>${fmt(r.limit)} ${esc(r.unit)}</td>` +
          `<td class="${r.margin < 0.1 ? "low" : "ok"}">${pct(r.margin)}</td><td class="text">${esc(r.motion)}, actuator ${r.actuator}</td></tr>`;
      });
      h += "</table>";
    } else {
      h += "<table id='worst-table'><tr><th class='text'>figure</th><th>worst value</th><th class='text'>where</th></tr>";
      rec.worst.forEach((r) => {
        h += `<tr><td class="text">${esc(r.figure)}</td><td>${fmt(r.value)} ${esc(r.unit)}</td><td class="text">${esc(r.motion)}, actuator ${r.actuator}</td></tr>`;
      });
      h += "</table>";
    }
    el("rec-body").innerHTML = h;
  }

  // the study: variables, limits, objectives
  let s = "<table><tr><th class='text'>variable</th><th class='text'>parameter</th><th class='text'>actuators</th><th>min</th><th>max</th><th>values</th></tr>";
  data.variables.forEach((v) => { s += `<tr><td class="text">${esc(v.name)}</td><td class="text">${esc(v.parameter)}</td><td class="text">${esc(v.actuators)}</td><td>${fmt(v.min)}</td><td>${fmt(v.max)}</td><td>${v.count}</td></tr>`; });
  s += "</table><div class='kv' style='margin-top:10px'>";
  data.limits.forEach((l) => { s += `<b>limit ${esc(l.figure)}</b><span>${l.values.map((x) => fmt(x)).join(", ")} ${esc(l.unit)}</span>`; });
  s += `<b>objectives</b><span>${data.objectives.map((o) => esc(o.name) + " (" + o.sense + ")").join(", ")}</span>`;
  s += `<b>motions</b><span>${data.motions.map(esc).join(", ")}</span></div>`;
  el("study-body").innerHTML = s;

  // figures
  const grid = el("figure-grid");
  data.figures.forEach((f) => {
    const fig = document.createElement("figure");
    fig.innerHTML = `<img alt="${esc(f.title)}" src="${f.src}"><figcaption><b>${esc(f.title)}</b> (${esc(f.file)}): ${esc(f.caption)}</figcaption>`;
    grid.appendChild(fig);
  });
  if (!data.figures.length) grid.innerHTML = "<p class='hint'>No figures (written without PNGs).</p>";

  // tables
  const varCols = data.variables.map((v, i) => ({ name: v.name, get: (r) => r.values[i] }));
  const objCols = data.objectives.map((o, i) => ({ name: o.name + " (" + o.sense + ")", get: (r) => r.objectives[i] }));
  const common = [{ name: "smallest margin", get: (r) => r.margin, show: pct }];
  function table(id, rows, cols) {
    const t = el(id);
    t.dataset.sortCol = ""; t.dataset.sortDir = "";
    t._rows = rows; t._cols = cols;
    draw(t);  // draw() binds the header clicks of every rendering
  }
  function draw(t) {
    const cols = t._cols;
    let h = "<thead><tr>" + cols.map((c, k) => `<th class="${c.text ? "text" : ""}${t.dataset.sortCol === String(k) ? " sorted-" + t.dataset.sortDir : ""}">${esc(c.name)}</th>`).join("") + "</tr></thead><tbody>";
    t._rows.forEach((r) => { h += "<tr>" + cols.map((c) => `<td class="${c.text ? "text" : ""}">${esc((c.show || fmt)(c.get(r)))}</td>`).join("") + "</tr>"; });
    t.innerHTML = h + "</tbody>";
    t.querySelectorAll("th").forEach((th, k) => th.addEventListener("click", () => sortTable(t.id, k)));
  }
  function sortTable(id, k) {
    const t = el(id);
    const dir = (t.dataset.sortCol === String(k) && t.dataset.sortDir === "asc") ? "desc" : "asc";
    const get = t._cols[k].get;
    const sign = dir === "asc" ? 1 : -1;
    t._rows = t._rows.slice().sort((a, b) => {
      const x = get(a), y = get(b);
      if (x === y) return 0;
      if (x === null || x === undefined) return 1;
      if (y === null || y === undefined) return -1;
      return (x < y ? -1 : 1) * sign;
    });
    t.dataset.sortCol = String(k); t.dataset.sortDir = dir;
    draw(t);
  }
  table("pareto-table", data.pareto, varCols.concat(objCols, common));
  const badCols = varCols.concat([
    { name: "limiting figure", get: (r) => r.limiting, text: true },
    { name: "limiting motion", get: (r) => r.motion, text: true },
    { name: "actuator", get: (r) => r.actuator },
  ], common);
  const allBad = data.infeasible;
  table("infeasible-table", allBad, badCols);
  el("infeasible-hint").textContent = `${data.infeasible_total} infeasible designs` +
    (data.infeasible_total > allBad.length ? ` (the ${allBad.length} with the largest utilisation shown; designs.csv has all)` : "") +
    ". By limiting figure: " + Object.entries(data.limit_counts).map(([k, v]) => `${k} ${v}`).join(", ") +
    ". A negative margin is the excess over the limit.";
  const filter = el("limit-filter");
  Object.keys(data.limit_counts).forEach((k) => { const o = document.createElement("option"); o.value = k; o.textContent = k; filter.appendChild(o); });
  filter.addEventListener("change", () => {
    const t = el("infeasible-table");
    t._rows = filter.value ? allBad.filter((r) => r.limiting === filter.value) : allBad;
    draw(t);
  });
  // closed-loop runs of the best candidates
  const cl = data.closed_loop_settings;
  if (cl && data.closed_loop.length) {
    el("closed-loop").hidden = false;
    el("closed-loop-hint").textContent = `Controller ${cl.controller}, plant masses × ${cl.mass_scale} (the model error), ` +
      `${cl.duration} s simulated per run${cl.max_error ? ", stable also requires errors within " + cl.max_error[0] + " m and " + cl.max_error[1] + " rad" : ""}. ` +
      "Stable: tracking not lost (errors below 0.05 m and 0.5 rad) over the run.";
    const clCols = [{ name: "rank", get: (r) => r.rank }].concat(varCols, [
      { name: "motion", get: (r) => r.motion, text: true },
      { name: "max position error [mm]", get: (r) => r.max_pos_err === null ? null : 1e3 * r.max_pos_err },
      { name: "max orientation error [mrad]", get: (r) => r.max_rot_err === null ? null : 1e3 * r.max_rot_err },
      { name: "stable", get: (r) => r.stable ? "yes" : (r.error ? "failed: " + r.error : (r.lost_at !== null ? "lost at " + fmt(r.lost_at) + " s" : "no")), text: true },
    ]);
    table("closed-loop-table", data.closed_loop, clCols);
  }
  window.seapkmDesign = { data: data, sortTable: sortTable };
})();
