// samm explorer: the page's logic. No library, nothing fetched from elsewhere: the server
// (samm.explorer.server) computes every set and ranking; this file draws and asks.
"use strict";

(() => {
  const SVG = "http://www.w3.org/2000/svg";
  const PLOT = { w: 360, h: 270, l: 58, r: 12, t: 14, b: 42 };
  const HIT_RADIUS = 9; // in SVG units, about pixels
  // The characteristics' labels, units and which to show where come from the server
  // (/api/run: characteristic_info, views; samm.workspaces.characteristics): none are kept here.

  const state = {
    run: null, // /api/run
    cand: null, // /api/candidates columns
    result: null, // last /api/select answer
    plots: [], // {svg, y, px, py, layers}
    plotKey: "",
    selected: [], // candidate rows shown below (at most two)
    seq: 0,
    designs: new Map(), // design id -> Promise of /api/design/{id}
    byPair: new Map(), // "design:workspace" -> row
    membership: null, // Uint8Array: 0 out, 1 post, 2 pareto, 3 smart
    timer: 0,
    axes: null, // [{x, y}] chosen by the user; null: each objective against area
    zoom: [], // per plot: its view [x0, x1, y0, y1] when zoomed, else null
    brush: {}, // parallel coordinates: name -> [lo, hi]
    drag: null, // a pan of a plot or a brush of an axis in progress
    clipSeq: 0,
    ready: false, // the page is set up (from the URL): changes are written to the URL
    baseRequest: null, // the form's request with the run's settings (not written to the URL)
    urlTimer: 0,
    brushFrame: 0,
  };

  // ---------------------------------------------------------------------------- helpers
  const $ = (sel, root = document) => root.querySelector(sel);

  function el(tag, attrs = {}, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs)) {
      if (v === null || v === undefined || v === false) continue;
      if (k === "text") node.textContent = v;
      else if (k === "class") node.className = v;
      else if (k.startsWith("on")) node.addEventListener(k.slice(2), v);
      else node.setAttribute(k, v === true ? "" : v);
    }
    for (const c of children) if (c !== null && c !== undefined) node.append(c);
    return node;
  }

  function svgEl(tag, attrs = {}) {
    const node = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs)) {
      if (k === "text") node.textContent = v;
      else node.setAttribute(k, v);
    }
    return node;
  }

  function fmt(v, digits = 4) {
    if (v === null || v === undefined) return "–";
    if (typeof v !== "number") return String(v);
    if (Number.isInteger(v)) return String(v);
    const a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(digits - 1);
    return String(Number(v.toPrecision(digits)));
  }

  const info = (name) => (state.run && state.run.characteristic_info[name]) || null;
  // A label with its unit, as the server wrote it; a name the server did not describe as is.
  const label = (name) => (info(name) ? info(name).axis_label : name);
  const header = (name) => (info(name) ? info(name).header : name);
  function axisLabel(name, direction) {
    const c = info(name);
    const parts = c && c.unit ? [c.unit] : [];
    if (direction === "max" || direction === "min") {
      parts.push(`${direction === "max" ? "larger" : "smaller"} is better`);
    }
    const words = c ? c.label : name;
    return parts.length ? `${words} (${parts.join("; ")})` : words;
  }
  const view = (name) => state.run.views[name];
  // The registry's explanation of a characteristic (its doc text, reStructuredText roles and
  // literals as plain text), for title attributes: "label (unit): what it is".
  function explain(name) {
    const c = info(name);
    if (!c) return name;
    const doc = (c.doc || "").replace(/:[a-z]+(?::[a-z]+)?:`~?([^`<]*?)(?:\s*<[^>]*>)?`/g, "$1")
      .replace(/``([^`]+)``/g, "$1");
    return doc ? `${c.axis_label}: ${doc}` : c.axis_label;
  }

  async function getJSON(url, options) {
    const response = await fetch(url, options);
    let body = null;
    try {
      body = await response.json();
    } catch (_) {
      body = null;
    }
    if (!response.ok) {
      const message = body && body.error ? body.error : `${response.status} ${response.statusText}`;
      throw new Error(message);
    }
    return body;
  }

  function showError(message) {
    const box = $("#error");
    box.textContent = message ? `${message} (the sets below are from the last valid settings)` : "";
    box.hidden = !message;
    $("main").classList.toggle("stale", Boolean(message));
  }

  function niceTicks(lo, hi, n = 5) {
    if (!Number.isFinite(lo) || !Number.isFinite(hi)) return [];
    if (hi <= lo) { hi = lo + 1; }
    const raw = (hi - lo) / n;
    const mag = 10 ** Math.floor(Math.log10(raw));
    const f = raw / mag;
    const step = (f >= 7.5 ? 10 : f >= 3.5 ? 5 : f >= 1.5 ? 2 : 1) * mag;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
      out.push(Number(v.toFixed(12)));
    }
    return out;
  }

  function range(values) { // [smallest, largest] finite value; null if none
    let lo = Infinity;
    let hi = -Infinity;
    for (const v of values) {
      if (v === null || !Number.isFinite(v)) continue;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
    return lo === Infinity ? null : [lo, hi];
  }

  function extent(values) { // the range padded by 4 % each side, for a plot's axis
    const r = range(values);
    if (!r) return [0, 1];
    const [lo, hi] = r;
    if (hi === lo) return [lo - 0.5, hi + 0.5];
    const pad = 0.04 * (hi - lo);
    return [lo - pad, hi + pad];
  }

  // --------------------------------------------------------------------------- controls
  function numberInput(value, cls, title) {
    return el("input", {
      type: "number", step: "any", class: cls, title,
      value: value === null || value === undefined ? "" : String(value),
    });
  }

  function objectiveRow(obj) {
    const names = state.run.characteristics;
    const name = el("select", { class: "obj-name", "aria-label": "objective characteristic" },
      ...names.map((n) => el("option", { value: n, text: header(n), title: label(n),
        selected: n === obj.name })));
    name.title = explain(obj.name);
    name.addEventListener("change", () => { name.title = explain(name.value); });
    const dir = el("select", { class: "obj-dir", "aria-label": "better when" },
      el("option", { value: "max", text: "max", title: "larger is better",
        selected: obj.direction === "max" }),
      el("option", { value: "min", text: "min", title: "smaller is better",
        selected: obj.direction === "min" }));
    const up = el("button", { type: "button", class: "icon", title: "move up", text: "↑" });
    const del = el("button", { type: "button", class: "icon", title: "remove", text: "✕" });
    const row = el("tr", {},
      el("td", {}, name), el("td", {}, dir),
      el("td", {}, numberInput(obj.delta_t, "obj-dt", "Δt")),
      el("td", {}, numberInput(obj.delta_r, "obj-dr", "Δr")),
      el("td", {}, numberInput(obj.weight ?? 1, "obj-w", "weight")),
      el("td", { class: "nowrap" }, up, del));
    up.addEventListener("click", () => {
      const prev = row.previousElementSibling;
      if (prev) { row.parentNode.insertBefore(row, prev); schedule(0); }
    });
    del.addEventListener("click", () => {
      if (row.parentNode.children.length > 1) { row.remove(); schedule(0); }
    });
    return row;
  }

  function thresholdRow(name) {
    const [lo, hi] = state.run.ranges[name] || [null, null];
    return el("tr", { "data-name": name },
      el("td", { text: label(name), title: explain(name) }),
      el("td", {}, el("input", { type: "number", step: "any", class: "thr-min", "data-name": name,
        placeholder: fmt(lo, 3), "aria-label": `${name} min` })),
      el("td", {}, el("input", { type: "number", step: "any", class: "thr-max", "data-name": name,
        placeholder: fmt(hi, 3), "aria-label": `${name} max` })));
  }

  function applySettings(req) {
    for (const radio of document.querySelectorAll("input[name=candidates]")) {
      radio.checked = radio.value === req.candidates;
    }
    const body = $("#objectives tbody");
    body.replaceChildren(...req.objectives.map(objectiveRow));
    $("#method").value = req.method;
    $("#normalize").checked = req.normalize;
    $("#eps").value = Array.isArray(req.eps) ? req.eps[0] : req.eps;
    $("#k").value = req.k;
    for (const input of document.querySelectorAll("#thresholds input")) {
      const t = req.thresholds[input.dataset.name] || {};
      const v = input.classList.contains("thr-min") ? t.min : t.max;
      input.value = v === null || v === undefined ? "" : String(v);
    }
    methodOptions();
  }

  function methodOptions() {
    const method = $("#method").value;
    for (const node of document.querySelectorAll(".opt-eps")) node.hidden = method !== "epsilon_box";
    for (const node of document.querySelectorAll(".opt-k")) node.hidden = method !== "farthest_point";
    for (const node of document.querySelectorAll(".opt-smart")) node.hidden = method !== "smart";
    for (const node of document.querySelectorAll(".obj-dt, .obj-dr")) {
      node.disabled = method !== "smart";
    }
  }

  function readNumber(input) {
    const text = input.value.trim();
    if (text === "") return null;
    const v = Number(text);
    return Number.isFinite(v) ? v : text; // the server says what is wrong with the text
  }

  function readRequest() {
    const thresholds = {};
    for (const row of document.querySelectorAll("#thresholds tbody tr")) {
      const min = readNumber($(".thr-min", row));
      const max = readNumber($(".thr-max", row));
      if (min !== null || max !== null) thresholds[row.dataset.name] = { min, max };
    }
    const objectives = [...document.querySelectorAll("#objectives tbody tr")].map((row) => ({
      name: $(".obj-name", row).value,
      direction: $(".obj-dir", row).value,
      delta_t: readNumber($(".obj-dt", row)),
      delta_r: readNumber($(".obj-dr", row)),
      weight: readNumber($(".obj-w", row)),
    }));
    const k = readNumber($("#k"));
    return {
      candidates: $("input[name=candidates]:checked").value,
      thresholds,
      objectives,
      method: $("#method").value,
      normalize: $("#normalize").checked,
      eps: readNumber($("#eps")) ?? state.run.defaults.eps,
      k: k ?? state.run.defaults.k,
    };
  }

  function schedule(delay = 180) {
    clearTimeout(state.timer);
    state.timer = setTimeout(runSelect, delay);
  }

  // -------------------------------------------------------------------------- selection
  async function runSelect() {
    const seq = ++state.seq;
    const t0 = performance.now();
    document.body.classList.add("busy");
    try {
      const result = await getJSON("/api/select", {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        body: JSON.stringify(readRequest()),
      });
      if (seq !== state.seq) return; // a newer request is on its way
      showError("");
      state.result = result;
      const n = state.cand.n;
      const m = new Uint8Array(n);
      for (const r of result.post) m[r] = 1;
      for (const r of result.pareto) m[r] = 2;
      for (const r of result.smart) m[r] = 3;
      state.membership = m;
      const answered = performance.now() - t0;
      renderPlots();
      renderParallel();
      renderRanking();
      if (state.selected.length === 2) renderCompare();
      renderStatus(result, answered, performance.now() - t0);
      writeUrl();
    } catch (err) {
      if (seq === state.seq) showError(err.message);
    } finally {
      if (seq === state.seq) document.body.classList.remove("busy");
    }
  }

  function renderStatus(result, roundTrip, shown) {
    const c = result.counts;
    const method = { smart: "smart", epsilon_box: "ε-box", farthest_point: "farthest point" };
    const status = $("#status");
    status.replaceChildren(
      el("span", { class: "count", text: `${c.candidates} candidates` }), " → ",
      el("span", { class: "count", id: "count-post", text: `${c.post_threshold} after thresholds` }),
      " → ",
      el("span", { class: "count", id: "count-pareto", text: `${c.pareto} Pareto-optimal` }),
      " → ",
      el("span", { class: "count", id: "count-smart",
        text: `${c.smart} kept (${method[result.settings.method] || result.settings.method})` }),
      el("span", { class: "timing",
        title: "server: the recomputation; answer: the request's round trip; shown: "
          + "answer and drawing",
        text: `server ${result.elapsed_ms.toFixed(1)} ms · answer ${roundTrip.toFixed(0)} ms`
          + ` · shown ${shown.toFixed(0)} ms` }));
  }

  // ------------------------------------------------------------------------------ plots
  // Each scatter plot has two axes (any two characteristics: state.axes, or each objective
  // against area by default), a view (zoomed with the wheel, panned by dragging, reset by its
  // button) and a clip path, so that points and markers outside the view are not drawn.
  const ZOOM_MIN = 1e-6; // the narrowest view, as a fraction of the data's range
  const ZOOM_MAX = 4; // the widest
  const DRAG_PX = 4; // a press that moves less than this is a click

  const direction = (name) => ((state.result && state.result.objectives.find(
    (o) => o.name === name)) || {}).direction;

  function plotSpecs() {
    if (state.axes) return state.axes;
    const names = state.result.objectives.map((o) => o.name).filter((n) => n !== "area");
    return (names.length ? names : ["compactness"]).map((y) => ({ x: "area", y }));
  }

  function axisSelect(plot, which) {
    const value = plot[which];
    const select = el("select", { class: `axis-${which}`, "aria-label": `${which} axis`,
      title: explain(value) },
    ...state.run.characteristics.map((n) => el("option", { value: n, text: header(n),
      title: explain(n), selected: n === value })));
    select.addEventListener("change", () => {
      const specs = plotSpecs().map((s) => ({ ...s }));
      specs[plot.index][which] = select.value;
      state.axes = specs;
      renderPlots();
      writeUrl();
    });
    return select;
  }

  function buildPlot(spec, i, old) {
    const { w, h, l, r, t, b } = PLOT;
    if (old && (old.x !== spec.x || old.y !== spec.y)) state.zoom[i] = null;
    const xs = state.cand.columns[spec.x];
    const ys = state.cand.columns[spec.y];
    const base = [...extent(xs), ...extent(ys)];
    const view = validView(state.zoom[i]) ? state.zoom[i].slice() : base.slice();
    const svg = svgEl("svg", { viewBox: `0 0 ${w} ${h}`, class: "plot", role: "img",
      "aria-label": `${spec.y} against ${spec.x}`, "data-x": spec.x, "data-y": spec.y });
    const clipId = `plot-clip-${++state.clipSeq}`;
    const defs = svgEl("defs");
    const clip = svgEl("clipPath", { id: clipId });
    clip.append(svgEl("rect", { x: l, y: t, width: w - l - r, height: h - t - b }));
    defs.append(clip);
    const axis = svgEl("g", { class: "axis" });
    const pts = svgEl("g", { "clip-path": `url(#${clipId})`, class: "points" });
    const all = svgEl("path", { class: "pts pts-all" });
    const layers = {
      post: svgEl("path", { class: "pts pts-post" }),
      pareto: svgEl("g", { class: "pareto" }),
      smart: svgEl("g", { class: "smart" }),
      sel: svgEl("g", { class: "sel" }),
    };
    pts.append(all, layers.post, layers.pareto, layers.smart);
    svg.append(defs, svgEl("rect", { x: l, y: t, width: w - l - r, height: h - t - b,
      class: "frame" }), axis, pts, layers.sel);
    const n = xs.length;
    const plot = { index: i, x: spec.x, y: spec.y, xs, ys, base, view, svg, axis, all, layers,
      px: new Float32Array(n), py: new Float32Array(n), suppressClick: false };
    const reset = el("button", { type: "button", class: "icon reset-zoom",
      title: "reset the zoom (wheel: zoom, drag: pan)", text: "⤢ reset" });
    reset.addEventListener("click", () => { setView(plot, plot.base.slice()); writeUrl(); });
    const remove = el("button", { type: "button", class: "icon remove-plot",
      title: "remove this plot", text: "✕" });
    remove.addEventListener("click", () => {
      const specs = plotSpecs().filter((_, k) => k !== plot.index);
      if (!specs.length) return;
      state.axes = specs.map((s) => ({ ...s }));
      state.zoom.splice(plot.index, 1); // the others keep their views
      state.plots.splice(plot.index, 1);
      state.plotKey = ""; // the indices moved: build anew
      renderPlots();
      writeUrl();
    });
    const head = el("div", { class: "plot-head" },
      el("label", { class: "axis-choice" }, "y ", axisSelect(plot, "y")),
      el("label", { class: "axis-choice" }, "x ", axisSelect(plot, "x")),
      el("span", { class: "spacer" }), reset, remove);
    plot.reset = reset;
    plot.fig = el("figure", { class: "plot-box", "data-plot": i }, head, svg);
    svg.addEventListener("mousemove", (e) => { if (!state.drag) hover(plot, e); });
    svg.addEventListener("mouseleave", () => { $("#tooltip").hidden = true; });
    svg.addEventListener("mousedown", (e) => {
      e.preventDefault(); // neither a shift-click nor a drag selects text
      if (e.button !== 0) return;
      state.drag = { plot, x: e.clientX, y: e.clientY, p: svgPoint(svg, e),
        view: plot.view.slice(), moved: false };
    });
    svg.addEventListener("click", (e) => {
      if (plot.suppressClick) { plot.suppressClick = false; return; }
      const row = nearest(plot, e);
      if (row >= 0) selectRow(row, e.shiftKey);
    });
    svg.addEventListener("wheel", (e) => {
      e.preventDefault();
      const dy = Math.max(-300, Math.min(300, e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY));
      zoomAt(plot, svgPoint(svg, e), Math.exp(dy * 0.002));
    }, { passive: false });
    return plot;
  }

  function validView(v) {
    return Array.isArray(v) && v.length === 4 && v.every(Number.isFinite)
      && v[0] < v[1] && v[2] < v[3];
  }

  function clampView(plot, v) { // keep a view between ZOOM_MIN and ZOOM_MAX of the data's range
    const out = v.slice();
    for (const k of [0, 2]) {
      const full = plot.base[k + 1] - plot.base[k];
      const span = out[k + 1] - out[k];
      const want = Math.min(full * ZOOM_MAX, Math.max(full * ZOOM_MIN, span));
      if (want !== span) {
        const mid = (out[k] + out[k + 1]) / 2;
        out[k] = mid - want / 2;
        out[k + 1] = mid + want / 2;
      }
    }
    return out;
  }

  function setView(plot, v) {
    plot.view = clampView(plot, v);
    const zoomed = plot.view.some((x, k) => x !== plot.base[k]);
    state.zoom[plot.index] = zoomed ? plot.view.slice() : null;
    layoutPlot(plot);
    drawSets(plot);
  }

  function dataPoint(plot, p) { // an SVG point in the plot's data coordinates
    const { w, h, l, r, t, b } = PLOT;
    const [x0, x1, y0, y1] = plot.view;
    return [x0 + ((p.x - l) / (w - l - r)) * (x1 - x0),
      y0 + ((h - b - p.y) / (h - t - b)) * (y1 - y0)];
  }

  function zoomAt(plot, p, f) {
    const { w, h, l, r, t, b } = PLOT;
    const inside = p.x >= l && p.x <= w - r && p.y >= t && p.y <= h - b;
    const [x0, x1, y0, y1] = plot.view;
    const [cx, cy] = inside ? dataPoint(plot, p) : [(x0 + x1) / 2, (y0 + y1) / 2];
    setView(plot, [cx - (cx - x0) * f, cx + (x1 - cx) * f, cy - (cy - y0) * f,
      cy + (y1 - cy) * f]);
    clearTimeout(state.urlTimer);
    state.urlTimer = setTimeout(writeUrl, 250);
  }

  function onDragMove(e) {
    const d = state.drag;
    if (!d) return;
    if (!d.moved && Math.hypot(e.clientX - d.x, e.clientY - d.y) < DRAG_PX) return;
    if (d.axis) { brushMove(d, e); return; }
    d.moved = true;
    $("#tooltip").hidden = true;
    const { w, h, l, r, t, b } = PLOT;
    const p = svgPoint(d.plot.svg, e);
    const [x0, x1, y0, y1] = d.view;
    const dx = ((p.x - d.p.x) / (w - l - r)) * (x1 - x0);
    const dy = ((p.y - d.p.y) / (h - t - b)) * (y1 - y0);
    setView(d.plot, [x0 - dx, x1 - dx, y0 + dy, y1 + dy]);
  }

  function onDragEnd() {
    const d = state.drag;
    state.drag = null;
    if (!d) return;
    if (d.axis) { brushEnd(d); return; }
    if (d.moved) { d.plot.suppressClick = true; writeUrl(); }
  }

  function fitText(node, max, full) { // shrink, then shorten, a label that does not fit
    let size = parseFloat(getComputedStyle(node).fontSize) || 11;
    while (node.getComputedTextLength() > max && size > 8) {
      size -= 0.5;
      node.style.fontSize = `${size}px`;
    }
    let text = full;
    while (node.getComputedTextLength() > max && text.length > 4) {
      text = text.slice(0, -2);
      node.textContent = `${text}…`;
    }
  }

  function axisLabelNode(attrs, text, tip) {
    const g = svgEl("g", { class: "label-g" });
    g.append(svgEl("title", { text: tip }));
    const node = svgEl("text", { ...attrs, class: "label", text });
    g.append(node);
    return [g, node];
  }

  function layoutPlot(plot) {
    const { w, h, l, r, t, b } = PLOT;
    const [x0, x1, y0, y1] = plot.view;
    const sx = (v) => l + ((v - x0) / (x1 - x0)) * (w - l - r);
    const sy = (v) => h - b - ((v - y0) / (y1 - y0)) * (h - t - b);
    const axis = plot.axis;
    axis.replaceChildren();
    for (const v of niceTicks(x0, x1, 5)) {
      const x = sx(v);
      axis.append(svgEl("line", { x1: x, x2: x, y1: t, y2: h - b, class: "grid" }));
      axis.append(svgEl("text", { x, y: h - b + 14, "text-anchor": "middle", text: fmt(v, 3) }));
    }
    for (const v of niceTicks(y0, y1, 5)) {
      const y = sy(v);
      axis.append(svgEl("line", { x1: l, x2: w - r, y1: y, y2: y, class: "grid" }));
      axis.append(svgEl("text", { x: l - 5, y: y + 3.5, "text-anchor": "end", text: fmt(v, 3) }));
    }
    const xText = axisLabel(plot.x, direction(plot.x)) + (direction(plot.x) ? " →" : "");
    const [gx, nx] = axisLabelNode({ x: (l + w - r) / 2, y: h - 8, "text-anchor": "middle",
      "data-axis": "x" }, xText, explain(plot.x));
    const yText = axisLabel(plot.y, direction(plot.y));
    const [gy, ny] = axisLabelNode({ x: 14, y: (t + h - b) / 2, "text-anchor": "middle",
      transform: `rotate(-90 14 ${(t + h - b) / 2})`, "data-axis": "y" }, yText,
    explain(plot.y));
    axis.append(gx, gy);
    if (plot.svg.isConnected) {
      fitText(nx, w - l - r + 30, xText);
      fitText(ny, h - t - b + 20, yText);
    }
    const { xs, ys, px, py } = plot;
    let d = "";
    for (let i = 0; i < xs.length; i++) {
      const xv = xs[i];
      const yv = ys[i];
      if (xv === null || yv === null || !Number.isFinite(xv) || !Number.isFinite(yv)
          || xv < x0 || xv > x1 || yv < y0 || yv > y1) {
        px[i] = NaN; py[i] = NaN; continue; // not drawn, never hit
      }
      px[i] = sx(xv); py[i] = sy(yv);
      d += `M${px[i].toFixed(1)} ${py[i].toFixed(1)}h0`;
    }
    plot.all.setAttribute("d", d);
    const zoomed = plot.view.some((x, k) => x !== plot.base[k]);
    plot.reset.disabled = !zoomed;
    plot.svg.classList.toggle("zoomed", zoomed);
  }

  function renderPlots() {
    const specs = plotSpecs();
    const key = specs.map((s) => `${s.x}:${direction(s.x)}/${s.y}:${direction(s.y)}`).join(",");
    if (key !== state.plotKey) {
      const old = state.plots;
      state.plotKey = key;
      state.zoom.length = specs.length;
      state.plots = specs.map((s, i) => buildPlot(s, i, old[i]));
      $("#plots").replaceChildren(...state.plots.map((p) => p.fig));
      for (const plot of state.plots) {
        plot.fig.querySelector(".remove-plot").hidden = state.plots.length < 2;
        layoutPlot(plot); // in the page: the labels are measured
      }
      $("#reset-axes").hidden = !state.axes;
    }
    for (const plot of state.plots) drawSets(plot);
  }

  function drawSets(plot) {
    const { px, py, layers } = plot;
    const res = state.result;
    let d = "";
    for (const r of res.post) {
      if (Number.isFinite(px[r])) d += `M${px[r].toFixed(1)} ${py[r].toFixed(1)}h0`;
    }
    layers.post.setAttribute("d", d);
    const smart = new Set(res.smart);
    const circles = [];
    for (const r of res.pareto) {
      if (smart.has(r) || !Number.isFinite(px[r])) continue;
      circles.push(svgEl("circle", { cx: px[r], cy: py[r], r: 3.4, "data-row": r }));
    }
    layers.pareto.replaceChildren(...circles);
    const diamonds = [];
    for (const r of res.smart) {
      if (!Number.isFinite(px[r])) continue;
      const x = px[r];
      const y = py[r];
      diamonds.push(svgEl("path", {
        d: `M${x} ${y - 6}L${x + 6} ${y}L${x} ${y + 6}L${x - 6} ${y}Z`, "data-row": r,
        class: inBrush(r) ? "smart-pt" : "smart-pt dim",
      }));
    }
    layers.smart.replaceChildren(...diamonds);
    drawSelection(plot);
  }

  function drawSelection(plot) {
    const { px, py, layers } = plot;
    const marks = [];
    state.selected.forEach((r, k) => {
      if (!Number.isFinite(px[r])) return;
      marks.push(svgEl("circle", { cx: px[r], cy: py[r], r: 9 }));
      const left = px[r] + 20 > PLOT.w - PLOT.r;
      marks.push(svgEl("text", { x: left ? px[r] - 10 : px[r] + 10, y: py[r] - 8,
        "text-anchor": left ? "end" : "start", text: "AB"[k] }));
    });
    layers.sel.replaceChildren(...marks);
  }

  function svgPoint(svg, e) {
    const pt = svg.createSVGPoint();
    pt.x = e.clientX;
    pt.y = e.clientY;
    return pt.matrixTransform(svg.getScreenCTM().inverse());
  }

  function nearest(plot, e) {
    const p = svgPoint(plot.svg, e);
    const m = state.membership;
    let best = -1;
    let bestD = HIT_RADIUS * HIT_RADIUS;
    let bestRank = -1;
    const { px, py } = plot;
    for (let i = 0; i < px.length; i++) {
      const dx = px[i] - p.x;
      const dy = py[i] - p.y;
      const dd = dx * dx + dy * dy;
      if (!(dd <= HIT_RADIUS * HIT_RADIUS)) continue;
      const rank = m ? m[i] : 0; // prefer the reduced set, then the Pareto set, ...
      if (rank > bestRank || (rank === bestRank && dd < bestD)) {
        best = i; bestD = dd; bestRank = rank;
      }
    }
    return best;
  }

  function hover(plot, e) {
    const tip = $("#tooltip");
    const row = nearest(plot, e);
    if (row < 0) { tip.hidden = true; return; }
    tip.replaceChildren(...tooltipContent(row));
    tip.hidden = false;
    const x = Math.min(e.clientX + 14, window.innerWidth - tip.offsetWidth - 8);
    const y = Math.min(e.clientY + 14, window.innerHeight - tip.offsetHeight - 8);
    tip.style.left = `${Math.max(4, x)}px`;
    tip.style.top = `${Math.max(4, y)}px`;
  }

  // -------------------------------------------------------------- parallel coordinates
  // One vertical axis per objective, the better end on top; each candidate after the
  // thresholds is a line across them. Dragging along an axis brushes a range of it
  // (state.brush): the reduced set's designs outside a brush are dimmed here and in the
  // scatter plots; a click on the axis clears its brush.
  const PAR = { h: 300, t: 40, b: 20, side: 64, gap: 150 };

  function inBrush(row) {
    const c = state.cand.columns;
    for (const [name, [lo, hi]] of Object.entries(state.brush)) {
      const v = c[name] ? c[name][row] : null;
      if (v === null || !(v >= lo && v <= hi)) return false;
    }
    return true;
  }

  function parallelAxes() {
    const objectives = state.result.objectives;
    const m = objectives.length;
    const w = Math.max(420, PAR.side * 2 + PAR.gap * Math.max(1, m - 1));
    const gap = m > 1 ? (w - 2 * PAR.side) / (m - 1) : 0;
    return { w, gap, axes: objectives.map((o, j) => {
      const r = range(state.cand.columns[o.name]) || [0, 1]; // unpadded: the ends are values
      const [lo, hi] = r[1] > r[0] ? r : [r[0] - 0.5, r[1] + 0.5];
      const top = PAR.t;
      const bottom = PAR.h - PAR.b;
      const y = o.direction === "min" ? (v) => top + ((v - lo) / (hi - lo)) * (bottom - top)
        : (v) => top + ((hi - v) / (hi - lo)) * (bottom - top);
      const value = (py) => { // the inverse of y
        const f = (py - top) / (bottom - top);
        return o.direction === "min" ? lo + f * (hi - lo) : hi - f * (hi - lo);
      };
      return { name: o.name, direction: o.direction, x: m > 1 ? PAR.side + j * gap : w / 2,
        lo, hi, y, value };
    }) };
  }

  function renderParallel() {
    const res = state.result;
    if (!res) return; // no valid selection yet
    const names = new Set(res.objectives.map((o) => o.name));
    for (const name of Object.keys(state.brush)) if (!names.has(name)) delete state.brush[name];
    const { w, gap, axes } = parallelAxes();
    const c = state.cand.columns;
    const line = (r) => {
      let d = "";
      for (const a of axes) {
        const v = c[a.name][r];
        if (v === null || !Number.isFinite(v)) return "";
        d += `${d ? "L" : "M"}${a.x.toFixed(1)} ${a.y(v).toFixed(1)}`;
      }
      return d;
    };
    const pareto = new Set(res.pareto);
    const smart = new Set(res.smart);
    const paths = { post: "", pareto: "", smart: "", dim: "" };
    for (const r of res.post) if (!pareto.has(r)) paths.post += line(r);
    for (const r of res.pareto) {
      if (smart.has(r)) continue;
      paths[inBrush(r) ? "pareto" : "dim"] += line(r);
    }
    let within = 0;
    for (const r of res.smart) {
      const inside = inBrush(r);
      within += inside ? 1 : 0;
      paths[inside ? "smart" : "dim"] += line(r);
    }
    let sel = "";
    for (const r of state.selected) sel += line(r);
    const svg = svgEl("svg", { viewBox: `0 0 ${w} ${PAR.h}`, class: "parallel", role: "img",
      "aria-label": "parallel coordinates of the objectives" });
    for (const [k, d] of Object.entries(paths)) {
      svg.append(svgEl("path", { d, class: `par-lines par-${k}` }));
    }
    svg.append(svgEl("path", { d: sel, class: "par-lines par-sel" }));
    const labelMax = axes.length > 1 ? gap - 8 : w - 16;
    const fits = [];
    for (const a of axes) {
      const g = svgEl("g", { class: "par-axis", "data-name": a.name });
      g.append(svgEl("line", { x1: a.x, x2: a.x, y1: PAR.t, y2: PAR.h - PAR.b }));
      const b = state.brush[a.name];
      if (b) {
        const clamp = (v) => Math.max(a.lo, Math.min(a.hi, v)); // drawn within the axis
        const y0 = a.y(clamp(b[0]));
        const y1 = a.y(clamp(b[1]));
        g.append(svgEl("rect", { x: a.x - 9, width: 18, y: Math.min(y0, y1),
          height: Math.max(1, Math.abs(y1 - y0)), class: "brush" }));
      }
      const top = a.direction === "min" ? a.lo : a.hi;
      const bottom = a.direction === "min" ? a.hi : a.lo;
      g.append(svgEl("text", { x: a.x + 12, y: PAR.t + 4, class: "tick", text: fmt(top, 3) }));
      g.append(svgEl("text", { x: a.x + 12, y: PAR.h - PAR.b, class: "tick",
        text: fmt(bottom, 3) }));
      const text = header(a.name);
      const [lg, ln] = axisLabelNode({ x: a.x, y: 14, "text-anchor": "middle" }, text,
        explain(a.name));
      g.append(lg);
      fits.push([ln, text]);
      g.append(svgEl("text", { x: a.x, y: 28, "text-anchor": "middle", class: "better",
        text: `↑ ${a.direction === "min" ? "smaller" : "larger"}` }));
      const hit = svgEl("rect", { x: a.x - 14, width: 28, y: PAR.t - 4,
        height: PAR.h - PAR.b - PAR.t + 8, class: "brush-hit", "data-name": a.name });
      hit.addEventListener("mousedown", (e) => {
        e.preventDefault();
        e.stopPropagation();
        const p = svgPoint(svg, e);
        state.drag = { axis: a, y: e.clientY, x: e.clientX, start: p.y, moved: false };
      });
      g.append(hit);
      svg.append(g);
    }
    $("#parallel").replaceChildren(svg);
    for (const [node, text] of fits) fitText(node, labelMax, text);
    const brushed = Object.keys(state.brush).length;
    $("#parallel-note").textContent = brushed
      ? `${within} of the ${res.smart.length} designs of the reduced set are within the brushes`
        + " (the others are dimmed here and in the plots). Click an axis to clear its brush."
      : "Drag along an axis to brush a range of it: the reduced set's designs outside it are"
        + " dimmed here and in the plots.";
    $("#parallel-note").dataset.within = String(within);
  }

  function brushMove(d, e) {
    d.moved = true;
    const p = svgPoint($("#parallel svg"), e); // the one drawn now (each brush redraws it)
    const clampY = (y) => Math.max(PAR.t, Math.min(PAR.h - PAR.b, y));
    const v0 = d.axis.value(clampY(d.start));
    const v1 = d.axis.value(clampY(p.y));
    state.brush[d.axis.name] = [Math.min(v0, v1), Math.max(v0, v1)];
    if (!state.brushFrame) {
      state.brushFrame = requestAnimationFrame(() => {
        state.brushFrame = 0;
        renderBrushed();
      });
    }
  }

  function brushEnd(d) {
    if (!d.moved) delete state.brush[d.axis.name]; // a click clears the axis's brush
    renderBrushed();
    writeUrl();
  }

  function renderBrushed() {
    renderParallel();
    for (const plot of state.plots) drawSets(plot);
  }

  // ----------------------------------------------------------------------- convergence
  // A search's hypervolume of the front per generation (summary.json's "search", written by
  // samm.runs.search_summary), when the run was a search that measured it.
  function renderConvergence() {
    const s = state.run.summary && state.run.summary.search;
    const hv = s && Array.isArray(s.hypervolume) ? s.hypervolume : null;
    const section = $("#convergence-section");
    if (!hv || !hv.length || !hv.every((v) => typeof v === "number" && Number.isFinite(v))) {
      section.hidden = true;
      return;
    }
    section.hidden = false;
    const pop = Number.isInteger(s.population) && s.population > 0 ? s.population : null;
    const xs = hv.map((_, i) => (pop ? (i + 1) * pop : i + 1));
    const base = s.baseline && Number.isFinite(s.baseline.hypervolume)
      ? s.baseline.hypervolume : null;
    const w = 420;
    const h = 220;
    const l = 58;
    const r = 14;
    const t = 12;
    const b = 40;
    const [x0, x1] = extent(xs);
    const [y0, y1] = extent(base === null ? hv : [...hv, base]);
    const sx = (v) => l + ((v - x0) / (x1 - x0)) * (w - l - r);
    const sy = (v) => h - b - ((v - y0) / (y1 - y0)) * (h - t - b);
    const svg = svgEl("svg", { viewBox: `0 0 ${w} ${h}`, class: "convergence", role: "img",
      "aria-label": "hypervolume of the search's front per generation" });
    svg.append(svgEl("rect", { x: l, y: t, width: w - l - r, height: h - t - b, class: "frame" }));
    const axis = svgEl("g", { class: "axis" });
    for (const v of niceTicks(x0, x1, 5)) {
      axis.append(svgEl("text", { x: sx(v), y: h - b + 14, "text-anchor": "middle",
        text: fmt(v, 3) }));
    }
    for (const v of niceTicks(y0, y1, 4)) {
      axis.append(svgEl("line", { x1: l, x2: w - r, y1: sy(v), y2: sy(v), class: "grid" }));
      axis.append(svgEl("text", { x: l - 5, y: sy(v) + 3.5, "text-anchor": "end",
        text: fmt(v, 3) }));
    }
    axis.append(svgEl("text", { x: (l + w - r) / 2, y: h - 8, "text-anchor": "middle",
      class: "label", text: pop ? "evaluations" : "generation" }));
    axis.append(svgEl("text", { x: 14, y: (t + h - b) / 2, "text-anchor": "middle",
      class: "label", transform: `rotate(-90 14 ${(t + h - b) / 2})`,
      text: "hypervolume (normalized)" }));
    svg.append(axis);
    if (base !== null) {
      svg.append(svgEl("line", { x1: l, x2: w - r, y1: sy(base), y2: sy(base),
        class: "hv-baseline" }));
    }
    svg.append(svgEl("polyline", { class: "hv-line",
      points: hv.map((v, i) => `${sx(xs[i]).toFixed(1)},${sy(v).toFixed(1)}`).join(" ") }));
    const dots = svgEl("g", { class: "hv-points" });
    hv.forEach((v, i) => dots.append(svgEl("circle", { cx: sx(xs[i]), cy: sy(v), r: 2.6 })));
    svg.append(dots);
    $("#convergence").replaceChildren(svg);
    $("#convergence-note").textContent = `Hypervolume of the ${s.strategy || "search"}'s front`
      + ` (objectives normalized, reference point (1, …, 1)): ${fmt(hv[0], 4)} after generation`
      + ` 1, ${fmt(hv[hv.length - 1], 4)} after generation ${hv.length}`
      + (base !== null ? `; the grid baseline's front: ${fmt(base, 4)} (dashed).` : ".");
  }

  const SET_NAMES = ["filtered out by the thresholds", "after thresholds", "Pareto-optimal",
    "in the reduced set"];

  function tooltipContent(row) {
    const c = state.cand.columns;
    const m = state.membership ? state.membership[row] : 0;
    const lines = [el("div", { class: "tip-title",
      text: `design ${c.design_id[row]} · workspace ${c.workspace[row]}` }),
    el("div", { class: `tip-set set-${m}`, text: SET_NAMES[m] })];
    const table = el("table");
    for (const name of state.cand.design_variables) {
      table.append(el("tr", { class: "var" }, el("th", { text: name }),
        el("td", { text: fmt(c[name][row]) })));
    }
    for (const name of view("main")) {
      table.append(el("tr", {}, el("th", { text: label(name) }),
        el("td", { text: fmt(c[name][row]) })));
    }
    lines.push(table);
    return lines;
  }

  // ---------------------------------------------------------------------------- ranking
  function renderRanking() {
    const res = state.result;
    const c = state.cand.columns;
    const vars = state.cand.design_variables;
    const table = $("#ranking");
    // the run's layer summaries (force_min, ...) that are not objectives, with their units
    const extra = (state.run.layer_columns || []).filter(
      (n) => !res.objectives.some((o) => o.name === n) && n in c);
    const head = el("tr", {}, el("th", { text: "compare" }), el("th", { text: "rank" }),
      el("th", { text: "score" }), el("th", { text: "design" }), el("th", { text: "ws" }),
      ...vars.map((v) => el("th", { text: v })),
      ...res.objectives.map((o) => el("th", { text: `${label(o.name)} (ratio)`,
        title: `${explain(o.name)} (${o.direction === "max" ? "larger" : "smaller"} is`
          + " better; ratio: to the best value in the set)" })),
      ...extra.map((n) => el("th", { class: "layer", text: header(n), title: explain(n) })));
    const rows = res.ranking.map((item) => {
      const tr = el("tr", { "data-row": item.row, class: "clickable" },
        el("td", { class: "center" }, el("input", { type: "checkbox", class: "cmp",
          "aria-label": "compare", checked: state.selected.includes(item.row) })),
        el("td", { text: String(item.rank) }), el("td", { text: item.score.toFixed(3) }),
        el("td", { text: String(item.design_id) }), el("td", { text: String(item.workspace) }),
        ...vars.map((v) => el("td", { text: fmt(c[v][item.row]) })),
        ...res.objectives.map((o) => el("td", {},
          fmt(c[o.name][item.row]), " ", el("span", { class: "ratio",
            text: `(${item.ratios[o.name].toFixed(3)})` }))),
        ...extra.map((n) => el("td", { text: fmt(c[n][item.row]) })));
      tr.addEventListener("click", (e) => {
        const box = e.target.classList && e.target.classList.contains("cmp");
        selectRow(item.row, e.shiftKey || box);
      });
      noShiftSelect(tr);
      return tr;
    });
    table.replaceChildren(el("thead", {}, head), el("tbody", {}, ...rows));
    if (!res.ranking.length) {
      table.append(el("tbody", {}, el("tr", {}, el("td", { class: "empty",
        colspan: 5 + vars.length + res.objectives.length + extra.length,
        text: res.ranking_note || "no candidate passes the thresholds" }))));
    }
    const step = `${fmt(state.run.sweep_step, 4)} ${state.run.unit}`;
    $("#ranking-note").textContent = `Ranked here by the candidates' characteristics at the sweep `
      + `step (h = ${step}) for speed; "samm optimize" re-maps the reduced set at the final step `
      + `(${fmt(state.run.final_step, 4)} ${state.run.unit}) before ranking, which is the run's `
      + `result below. `
      + `Score: weighted sum of the ratios to the best value in the set, over its largest.`
      + (res.ranking_note ? ` ${res.ranking_note}` : "");
    markSelectedRows();
  }

  function noShiftSelect(node) { // shift-click adds a design to compare: select no text
    node.addEventListener("mousedown", (e) => { if (e.shiftKey) e.preventDefault(); });
  }

  function csvCell(v) {
    const text = v === null || v === undefined ? "" : String(v);
    return /[",\n]/.test(text) ? `"${text.replace(/"/g, '""')}"` : text;
  }

  function reducedSetCsv() { // the ranking shown: ids, variables, objectives (units), ratios
    const res = state.result;
    const c = state.cand.columns;
    const vars = state.cand.design_variables;
    const info = state.run.characteristic_info || {};
    const unitOf = (n) => (info[n] && info[n].unit ? ` (${info[n].unit})` : "");
    const head = ["rank", "score", "design_id", "workspace", ...vars,
      ...res.objectives.map((o) => `${o.name}${unitOf(o.name)}`),
      ...res.objectives.map((o) => `ratio_${o.name}`)];
    const lines = [head.map(csvCell).join(",")];
    for (const item of res.ranking) {
      lines.push([item.rank, item.score, item.design_id, item.workspace,
        ...vars.map((v) => c[v][item.row]), ...res.objectives.map((o) => c[o.name][item.row]),
        ...res.objectives.map((o) => item.ratios[o.name])].map(csvCell).join(","));
    }
    return lines.join("\n") + "\n";
  }

  function downloadCsv() {
    const blob = new Blob([reducedSetCsv()], { type: "text/csv" });
    const a = el("a", { href: URL.createObjectURL(blob),
      download: `${state.run.name || "study"}-reduced-set.csv` });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  }

  function markSelectedRows() {
    for (const tr of document.querySelectorAll("#ranking tbody tr[data-row], #run-result tbody tr")) {
      if (!tr.dataset.row) continue; // a run's result row with no candidate (should not happen)
      const row = Number(tr.dataset.row);
      const k = state.selected.indexOf(row);
      tr.classList.toggle("selected", k >= 0);
      const box = tr.querySelector(".cmp");
      if (box) box.checked = k >= 0;
    }
  }

  function renderRunResult() {
    const run = state.run;
    const rows = run.run_result;
    const table = $("#run-result");
    const keys = ["final_area", "final_compactness", "final_mean", "final_std"];
    // whether each kept design's final workspace is a uniqueness domain (runs since issue 19)
    if (rows.length && "final_uniqueness" in rows[0]) keys.push("final_uniqueness");
    // the run's layer summaries at the final step (final_force_min, ...), where it has them
    for (const n of run.layer_columns || []) {
      if (rows.length && `final_${n}` in rows[0]) keys.push(`final_${n}`);
    }
    const vars = run.design_variables;
    const head = el("tr", {}, el("th", { text: "rank" }), el("th", { text: "score" }),
      el("th", { text: "design" }), el("th", { text: "ws" }),
      ...vars.map((v) => el("th", { text: v })),
      ...keys.map((k) => el("th", { text: label(k.slice(6)), title: explain(k.slice(6)) })));
    const body = rows.map((r) => {
      const row = state.byPair.get(`${r.design_id}:${r.workspace}`);
      const tr = el("tr", { class: "clickable", "data-row": row ?? "" },
        el("td", { text: fmt(r.rank) }), el("td", { text: r.score === null ? "–" : r.score.toFixed(3) }),
        el("td", { text: String(r.design_id) }), el("td", { text: String(r.workspace) }),
        ...vars.map((v) => el("td", { text: fmt(r[v]) })),
        ...keys.map((k) => el("td", { text: fmt(r[k]) })));
      if (row !== undefined) tr.addEventListener("click", (e) => selectRow(row, e.shiftKey));
      if (typeof r.final_uniqueness === "number" && r.final_uniqueness < 1) {
        tr.classList.add("not-unique");
        tr.title = "its workspace is not a uniqueness domain: some leg lengths reach two of its poses";
      }
      noShiftSelect(tr);
      return tr;
    });
    table.replaceChildren(el("thead", {}, head), el("tbody", {}, ...body));
    const sel = run.summary.selection || {};
    $("#result-note").textContent = `From smart.parquet: the run's reduced set `
      + `(${sel.method || "?"}) re-mapped at the final step ${fmt(run.final_step, 4)} ${run.unit} and ranked `
      + `by its final characteristics, with the run's own settings. For reference: the sets above `
      + `follow the settings on the left.`;
  }

  // ---------------------------------------------------------------------------- designs
  function selectRow(row, add) {
    let sel = state.selected.slice();
    if (add) {
      if (sel.includes(row)) sel = sel.filter((r) => r !== row);
      else sel = [...sel, row].slice(-2);
    } else {
      sel = sel.length === 1 && sel[0] === row ? sel : [row];
    }
    state.selected = sel;
    for (const plot of state.plots) drawSelection(plot);
    markSelectedRows();
    renderDetail();
    renderParallel();
    writeUrl();
  }

  function design(id) {
    if (!state.designs.has(id)) {
      const p = getJSON(`/api/design/${id}`);
      p.catch(() => state.designs.delete(id));
      state.designs.set(id, p);
    }
    return state.designs.get(id);
  }

  function characteristicTable(rows, highlight, caption) {
    const head = el("tr", {}, el("th", { text: "ws" }),
      ...view("card").map((k) => el("th", { text: header(k), title: explain(k) })));
    const body = rows.map((w, i) => el("tr", { class: i === highlight ? "selected" : "" },
      el("td", { text: String(w.workspace ?? i) }),
      ...view("card").map((k) => el("td", { text: fmt(w[k]) }))));
    if (!rows.length) {
      body.push(el("tr", {}, el("td", { colspan: view("card").length + 1, class: "empty",
        text: "no usable workspace" })));
    }
    return el("div", { class: "scroll" }, el("table", { class: "data small" },
      el("caption", { text: caption }), el("thead", {}, head), el("tbody", {}, ...body)));
  }

  // samm optimize --certify: the certificate of this kept workspace (of the design's first
  // kept row when the card's workspace is not one), as a badge; none without certificates.
  const BADGE_TEXT = { certified: "certified", counterexample: "counterexample",
    undecided: "undecided", unavailable: "not certified" };
  function certificateBadge(certificates, ws) {
    if (!certificates || !certificates.length) return null;
    const c = certificates.find((x) => x.workspace === ws) || certificates[0];
    let text = BADGE_TEXT[c.status] || c.status;
    let title = `rank ${c.rank}: ${c.boxes} boxes, ${fmt(c.seconds, 3)} s`;
    if (c.status === "undecided") text += ` (${fmt(c.undecided_fraction, 2)} left)`;
    if (c.counterexample) {
      title += "; pose " + Object.entries(c.counterexample.pose)
        .map(([k, v]) => `${k} = ${fmt(v, 5)}`).join(", ")
        + ` breaks ${c.counterexample.violates.join(", ") || "a condition"}`;
    }
    if (c.reason) title += `; ${c.reason}`;
    return el("p", { class: `certified-badge ${c.status}`, text, title });
  }

  function designCard(row, k) {
    const c = state.cand.columns;
    const id = c.design_id[row];
    const ws = c.workspace[row];
    const img = el("img", { class: "figure", alt: `map, workspaces and device of design ${id}`,
      width: 704, height: 616 });
    const loading = el("p", { class: "loading", text: "rendering the map at the final step…" });
    img.addEventListener("load", () => { loading.remove(); img.classList.add("loaded"); });
    img.addEventListener("error", () => { loading.textContent = "the figure could not be drawn"; });
    img.src = `/api/design/${id}/figure.png`;
    const exportLink = el("a", { class: "button export", href: `/api/design/${id}/study.toml`,
      download: "", text: "Export study file (TOML)",
      title: "this design as [mechanism] in the run's study, with the selection set here:"
        + " samm evaluate FILE, samm fk FILE" });
    exportLink.addEventListener("click", () => { // the selection as tuned at this moment
      exportLink.href = `/api/design/${id}/study.toml?selection=`
        + encodeURIComponent(JSON.stringify(readRequest()));
    });
    const drawingLink = el("a", { class: "button export-drawing",
      href: `/api/design/${id}/export.zip`, download: "", text: "Export drawing (zip)",
      title: "design sheet (JSON, CSV: dimensions, joint coordinates, actuator ranges over the"
        + " workspace, efforts) and dimensioned drawing (SVG, DXF), as samm export writes them" });
    const close = el("button", { type: "button", class: "icon", title: "close", text: "✕" });
    close.addEventListener("click", () => {
      state.selected = state.selected.filter((r) => r !== row);
      for (const plot of state.plots) drawSelection(plot);
      markSelectedRows();
      renderDetail();
      renderParallel();
      writeUrl();
    });
    const info = el("div", { class: "info", text: "loading the design…" });
    const card = el("article", { class: "card", "data-design": id, "data-row": row },
      el("header", {}, el("h3", { text: `${"AB"[k]}: design ${id} · workspace ${ws}` }),
        exportLink, drawingLink, close),
      loading, img, info);
    design(id).then((d) => {
      const mech = d.mechanism;
      const mt = el("table", { class: "data small mech" }, el("caption", { text: "[mechanism]" }),
        el("tbody", {}, ...Object.entries(mech).map(([key, v]) => el("tr", {}, el("th", { text: key }),
          el("td", { text: Array.isArray(v) ? `(${v.map((x) => fmt(x)).join(", ")})` : fmt(v) })))));
      const sweepIdx = d.workspaces.findIndex((w) => w.row === row);
      info.replaceChildren(el("p", { class: "design-title", text: d.title }),
        certificateBadge(d.certificates, ws), mt,
        characteristicTable(d.workspaces, sweepIdx,
          `workspaces at the sweep step ${fmt(d.sweep_step, 4)} ${state.run.unit}`),
        characteristicTable(d.final_workspaces.map((w, i) => ({ ...w, workspace: i })), -1,
          `workspaces re-mapped at the final step ${fmt(d.final_step, 4)} ${state.run.unit}`),
        window.sammPose ? window.sammPose.view(id) : null); // pose.js: the design you can move
    }).catch((err) => { info.textContent = `could not load the design: ${err.message}`; });
    return card;
  }

  function renderDetail() {
    const detail = $("#detail");
    const existing = new Map([...detail.querySelectorAll(".card")].map((n) => [Number(n.dataset.row), n]));
    const cards = state.selected.map((row, k) => {
      const old = existing.get(row);
      if (old) {
        old.querySelector("h3").textContent = old.querySelector("h3").textContent.replace(/^[AB]/, "AB"[k]);
        return old;
      }
      return designCard(row, k);
    });
    detail.replaceChildren(...cards);
    detail.classList.toggle("two", cards.length === 2);
    renderCompare();
  }

  function renderCompare() {
    const box = $("#compare");
    if (state.selected.length !== 2) { box.replaceChildren(); return; }
    const [a, b] = state.selected;
    const c = state.cand.columns;
    const objectives = new Map((state.result ? state.result.objectives : []).map((o) => [o.name, o.direction]));
    const rows = [...state.cand.design_variables, ...view("main")].map((name) => {
      const va = c[name][a];
      const vb = c[name][b];
      const dir = objectives.get(name);
      let win = "";
      if (dir && va !== vb && va !== null && vb !== null) {
        win = (dir === "max") === (va > vb) ? "A" : "B";
      }
      return el("tr", {}, el("th", { text: label(name), title: explain(name) }),
        el("td", { class: win === "A" ? "better" : "", text: fmt(va) }),
        el("td", { class: win === "B" ? "better" : "", text: fmt(vb) }),
        el("td", { text: dir ? `${dir === "max" ? "larger" : "smaller"} is better` : "" }));
    });
    box.replaceChildren(el("div", { class: "scroll" }, el("table", { class: "data small compare" },
      el("caption", { text: "A and B at the sweep step (objectives: the better one is marked)" }),
      el("thead", {}, el("tr", {}, el("th"),
        el("th", { text: `A: design ${c.design_id[a]} · ws ${c.workspace[a]}` }),
        el("th", { text: `B: design ${c.design_id[b]} · ws ${c.workspace[b]}` }), el("th"))),
      el("tbody", {}, ...rows))));
  }

  // ------------------------------------------------------------------- state in the URL
  // The page's state lives in the address's fragment (#sel=…&design=…&axes=…&zoom=…&brush=…),
  // rewritten after each change, so that a reload or a shared link shows the same page. A part
  // that does not read is ignored with a note (#url-note), never an error.
  const URL_KEYS = ["sel", "design", "axes", "zoom", "brush"];

  function writeUrl() {
    if (!state.ready) return;
    const p = new URLSearchParams();
    const req = readRequest();
    if (JSON.stringify(req) !== JSON.stringify(state.baseRequest)) {
      p.set("sel", JSON.stringify(req));
    }
    const c = state.cand.columns;
    if (state.selected.length) {
      p.set("design", state.selected.map((r) => `${c.design_id[r]}.${c.workspace[r]}`).join(","));
    }
    if (state.axes) p.set("axes", state.axes.map((s) => `${s.x}:${s.y}`).join(","));
    const zoom = [];
    state.zoom.forEach((v, i) => {
      if (v) zoom.push([i, ...v].join(":")); // in full: a reload shows the same view
    });
    if (zoom.length) p.set("zoom", zoom.join(","));
    const brush = Object.entries(state.brush).map(([n, [lo, hi]]) => `${n}:${lo}:${hi}`);
    if (brush.length) p.set("brush", brush.join(","));
    const text = p.toString();
    const url = `${location.pathname}${location.search}${text ? `#${text}` : ""}`;
    if (url !== `${location.pathname}${location.search}${location.hash}`) {
      history.replaceState(null, "", url);
    }
  }

  const isNumberOrNull = (v) => v === null || (typeof v === "number" && Number.isFinite(v));

  function checkRequest(req) { // the form of a request (the server checks the values): "" if ok
    const names = new Set(state.run.characteristics);
    if (!req || typeof req !== "object" || Array.isArray(req)) return "not a JSON object";
    for (const k of Object.keys(req)) {
      if (!(k in state.baseRequest)) return `unknown setting ${JSON.stringify(k)}`;
    }
    if ("candidates" in req && !["all", "best_per_design"].includes(req.candidates)) {
      return `candidates ${JSON.stringify(req.candidates)}`;
    }
    if ("method" in req && !state.run.methods.includes(req.method)) {
      return `method ${JSON.stringify(req.method)}`;
    }
    if ("normalize" in req && typeof req.normalize !== "boolean") return "normalize";
    if ("k" in req && !Number.isInteger(req.k)) return `k ${JSON.stringify(req.k)}`;
    if ("eps" in req && !(isNumberOrNull(req.eps) || (Array.isArray(req.eps)
        && req.eps.every(isNumberOrNull)))) return "eps";
    if ("objectives" in req) {
      if (!Array.isArray(req.objectives) || !req.objectives.length) {
        return "objectives: not a list of objectives";
      }
      for (const o of req.objectives) {
        if (!o || typeof o !== "object" || !names.has(o.name)
            || !["max", "min"].includes(o.direction)
            || !["delta_t", "delta_r", "weight"].every((k) => isNumberOrNull(o[k] ?? null))) {
          return `objective ${JSON.stringify(o)}`;
        }
      }
    }
    if ("thresholds" in req) {
      const t = req.thresholds;
      if (!t || typeof t !== "object" || Array.isArray(t)) return "thresholds";
      for (const [name, b] of Object.entries(t)) {
        if (!names.has(name) || !b || typeof b !== "object"
            || Object.keys(b).some((k) => k !== "min" && k !== "max")
            || !isNumberOrNull(b.min ?? null) || !isNumberOrNull(b.max ?? null)) {
          return `threshold ${JSON.stringify(name)}`;
        }
      }
    }
    return "";
  }

  function readUrl() { // {sel, design, axes, zoom, brush} of the address, and notes
    const out = { notes: [] };
    const hash = location.hash.replace(/^#/, "");
    if (!hash) return out;
    let p;
    try {
      p = new URLSearchParams(hash);
    } catch (_) {
      out.notes.push("the address's state does not read");
      return out;
    }
    const names = new Set(state.run.characteristics);
    for (const key of p.keys()) {
      if (!URL_KEYS.includes(key)) out.notes.push(`unknown part ${JSON.stringify(key)}`);
    }
    if (p.has("sel")) {
      try {
        const req = JSON.parse(p.get("sel"));
        const problem = checkRequest(req);
        if (problem) out.notes.push(`selection settings (${problem})`);
        else out.sel = req;
      } catch (_) {
        out.notes.push("selection settings (not JSON)");
      }
    }
    if (p.has("axes")) {
      const specs = p.get("axes").split(",").map((s) => s.split(":"));
      if (specs.length && specs.length <= 12
          && specs.every((s) => s.length === 2 && names.has(s[0]) && names.has(s[1]))) {
        out.axes = specs.map(([x, y]) => ({ x, y }));
      } else {
        out.notes.push(`axes ${JSON.stringify(p.get("axes").slice(0, 80))}`);
      }
    }
    if (p.has("zoom")) {
      const zoom = [];
      let bad = false;
      for (const part of p.get("zoom").split(",")) {
        const v = part.split(":").map((x) => (x.trim() === "" ? NaN : Number(x)));
        if (v.length === 5 && Number.isInteger(v[0]) && v[0] >= 0 && v[0] < 12
            && validView(v.slice(1))) zoom[v[0]] = v.slice(1);
        else bad = true;
      }
      if (bad) out.notes.push(`zoom ${JSON.stringify(p.get("zoom").slice(0, 80))}`);
      else out.zoom = zoom;
    }
    if (p.has("brush")) {
      const brush = {};
      let bad = false;
      for (const part of p.get("brush").split(",")) {
        const [name, ...v] = part.split(":");
        const [lo, hi] = v.map((x) => (x.trim() === "" ? NaN : Number(x)));
        if (names.has(name) && v.length === 2 && Number.isFinite(lo) && Number.isFinite(hi)
            && lo <= hi) brush[name] = [lo, hi];
        else bad = true;
      }
      if (bad) out.notes.push(`brush ${JSON.stringify(p.get("brush").slice(0, 80))}`);
      else out.brush = brush;
    }
    if (p.has("design")) {
      const rows = [];
      let bad = false;
      for (const part of p.get("design").split(",").slice(0, 2)) {
        const row = /^\d{1,15}\.\d{1,6}$/.test(part)
          ? state.byPair.get(part.replace(".", ":")) : undefined;
        if (row === undefined) bad = true;
        else if (!rows.includes(row)) rows.push(row);
      }
      if (bad) out.notes.push(`design ${JSON.stringify(p.get("design").slice(0, 80))}`);
      if (rows.length) out.design = rows;
    }
    return out;
  }

  function showUrlNotes(notes) {
    const box = $("#url-note");
    box.textContent = notes.length ? `Ignored from the page's address: ${notes.join("; ")}.`
      + " The rest of it is shown." : "";
    box.hidden = !notes.length;
  }

  async function applyUrl() { // before the first selection
    const url = readUrl();
    const notes = url.notes;
    if (url.sel) {
      const req = { ...state.run.defaults, ...url.sel };
      try {
        await getJSON("/api/select", { method: "POST",
          headers: { "Content-Type": "application/json" }, body: JSON.stringify(req) });
        applySettings(req);
      } catch (err) {
        applySettings(state.run.defaults);
        notes.push(`selection settings (${err.message})`);
      }
    }
    if (url.axes) state.axes = url.axes;
    if (url.zoom) state.zoom = url.zoom.slice(); // checked against the plots once drawn
    if (url.brush) state.brush = { ...url.brush };
    return { url, notes };
  }

  // ------------------------------------------------------------------------------- init
  async function init() {
    try {
      const [run, cand] = await Promise.all([getJSON("/api/run"), getJSON("/api/candidates")]);
      state.run = run;
      state.cand = cand;
      for (let i = 0; i < cand.n; i++) {
        state.byPair.set(`${cand.columns.design_id[i]}:${cand.columns.workspace[i]}`, i);
      }
      $("#run-title").textContent = `${run.name} · ${run.n_designs} designs, ${run.n_candidates} `
        + `candidate workspaces at step ${fmt(run.sweep_step, 4)} ${run.unit} · lengths in `
        + `${run.unit} · ${run.run_directory}`;
      document.title = `samm explorer: ${run.name}`;
      $("#thresholds tbody").replaceChildren(...run.characteristics.map(thresholdRow));
      applySettings(run.defaults);
      renderRunResult();
      const controls = $("#controls");
      controls.addEventListener("input", (e) => {
        if (e.target.matches("input[type=number]")) schedule();
      });
      controls.addEventListener("change", (e) => {
        if (e.target.id === "method") methodOptions();
        schedule(0);
      });
      $("#add-objective").addEventListener("click", () => {
        const used = new Set([...document.querySelectorAll(".obj-name")].map((s) => s.value));
        const name = view("add_order").find((n) => !used.has(n))
          || run.characteristics.find((n) => !used.has(n));
        if (!name) return;
        $("#objectives tbody").append(objectiveRow({ name, direction: "max",
          ...run.objective_defaults }));
        methodOptions();
        schedule(0);
      });
      $("#reset").addEventListener("click", () => { applySettings(run.defaults); schedule(0); });
      $("#export-csv").addEventListener("click", downloadCsv);
      window.addEventListener("mousemove", onDragMove);
      window.addEventListener("mouseup", onDragEnd);
      $("#reset-axes").addEventListener("click", () => {
        state.axes = null;
        state.zoom = [];
        renderPlots();
        writeUrl();
      });
      $("#add-plot").addEventListener("click", () => {
        const specs = plotSpecs().map((s) => ({ ...s }));
        const used = new Set(specs.map((s) => s.y));
        const y = view("add_order").find((n) => !used.has(n)) || run.characteristics[0];
        state.axes = [...specs, { x: specs.length ? specs[0].x : "area", y }];
        renderPlots();
        writeUrl();
      });
      renderConvergence();
      state.baseRequest = readRequest();
      const { url, notes } = await applyUrl();
      await runSelect();
      if (url.brush && state.result) {
        const dropped = Object.keys(url.brush).filter(
          (n) => !state.result.objectives.some((o) => o.name === n));
        if (dropped.length) notes.push(`brush of ${dropped.join(", ")} (not an objective)`);
      }
      if (url.zoom && url.zoom.length > state.plots.length) {
        notes.push("zoom of a plot that is not there");
      }
      if (url.design) selectRow(url.design[0], false);
      if (url.design && url.design.length > 1) selectRow(url.design[1], true);
      showUrlNotes(notes);
      state.ready = true;
      writeUrl();
      // an address edited by hand (or a link followed within the page): show its state
      window.addEventListener("hashchange", () => location.reload());
    } catch (err) {
      showError(`could not load the run: ${err.message}`);
    }
  }

  document.addEventListener("DOMContentLoaded", init);
})();
