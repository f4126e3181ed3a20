// samm explorer: one design you can move. The server computes everything at a pose
// (GET /api/design/ID/pose, samm.explorer.pose); this file draws the design over its workspaces
// (GET /api/design/ID/scene), lets the user drag the handle and turn the plate, and asks.
// At most one request is in flight; the latest pose asked for while it runs wins.
"use strict";

window.sammPose = (() => {
  const SVG = "http://www.w3.org/2000/svg";
  const WIDTH = 460; // the view's width in SVG units (about pixels)
  const PAD = 14;
  const FORCE_SIZE = 0.16; // the force polygon's largest radius, as a share of the view
  const STATUS_TEXT = { ok: "inside the workspace", outside: "outside the workspace",
    limit: "beyond the actuator limits", singular: "near a singularity" };

  function el(tag, attrs = {}, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs)) {
      if (v === null || v === undefined || v === false) continue;
      if (k === "text") node.textContent = v;
      else if (k === "class") node.className = v;
      else node.setAttribute(k, v === true ? "" : v);
    }
    for (const c of children) if (c !== null && c !== undefined) node.append(c);
    return node;
  }

  function svgEl(tag, attrs = {}) {
    const node = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
    return node;
  }

  function fmt(v, digits = 4) {
    if (v === null || v === undefined) return "–";
    if (typeof v !== "number") return String(v);
    if (!Number.isFinite(v)) return String(v);
    const a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(digits - 1);
    return String(Number(v.toPrecision(digits)));
  }

  async function getJSON(url) {
    const response = await fetch(url);
    let body = null;
    try { body = await response.json(); } catch (_) { body = null; }
    if (!response.ok) throw new Error(body && body.error ? body.error : `${response.status}`);
    return body;
  }

  // The view's map from study coordinates to SVG units (y up), and back.
  function frame(scene) {
    const [x0, x1, y0, y1] = scene.extent;
    const k = (WIDTH - 2 * PAD) / Math.max(x1 - x0, 1e-12);
    const height = Math.max(120, Math.min(WIDTH * 1.4, Math.round((y1 - y0) * k + 2 * PAD)));
    return {
      x0, y1, k, height,
      sx: (x) => PAD + (x - x0) * k,
      sy: (y) => PAD + (y1 - y) * k,
      ux: (sx) => x0 + (sx - PAD) / k,
      uy: (sy) => y1 - (sy - PAD) / k,
    };
  }

  function workspaceLayer(scene, f) {
    const g = svgEl("g", { class: "pose-workspaces" });
    const h = 0.5 * scene.step * f.k;
    scene.workspaces.forEach((w) => {
      const fill = w.runs.map(([a, b, y]) => `M${f.sx(a).toFixed(2)} ${(f.sy(y) - h).toFixed(2)}`
        + `H${f.sx(b).toFixed(2)}V${(f.sy(y) + h).toFixed(2)}H${f.sx(a).toFixed(2)}Z`).join("");
      const edges = w.edges.map(([a, b, c, d]) => `M${f.sx(a).toFixed(2)} ${f.sy(b).toFixed(2)}`
        + `L${f.sx(c).toFixed(2)} ${f.sy(d).toFixed(2)}`).join("");
      g.append(svgEl("path", { class: `ws-fill ws-${w.workspace === 0 ? "first" : "other"}`,
        d: fill, "data-workspace": w.workspace }));
      g.append(svgEl("path", { class: "ws-edge", d: edges, "data-workspace": w.workspace }));
    });
    return g;
  }

  function actuatorRow(a) {
    const bar = el("span", { class: "act-bar" }, el("span", { class: "act-mark" }));
    const limits = a.min === null ? "no limits" : `[${fmt(a.min)}, ${fmt(a.max)}] ${a.unit}`;
    return el("tr", { "data-actuator": a.name }, el("th", { text: a.name }),
      el("td", { class: "act-value", text: "–" }), el("td", {}, bar),
      el("td", { class: "act-limits", text: limits }));
  }

  function view(id) {
    const section = el("section", { class: "pose-view", "data-design": id, "data-pending": "1" },
      el("h4", { text: "Move the design" }),
      el("p", { class: "hint", text: "Drag the handle, or click a point, to move it; "
        + "the linkage, the actuators, ω and the force follow. Leaving the workspace or "
        + "nearing a singularity turns it red or amber." }));
    const body = el("p", { class: "loading", text: "loading the design's workspaces…" });
    section.append(body);
    getJSON(`/api/design/${id}/scene`).then((scene) => build(section, body, scene))
      .catch((err) => { body.textContent = `could not load the movable view: ${err.message}`; });
    return section;
  }

  function build(section, placeholder, scene) {
    const f = frame(scene);
    const svg = svgEl("svg", { class: "pose-svg", viewBox: `0 0 ${WIDTH} ${f.height}`,
      width: WIDTH, height: f.height, role: "img",
      "aria-label": `design ${scene.design_id} over its workspaces; drag the handle`,
      "data-x-min": f.x0, "data-y-max": f.y1, "data-scale": f.k, "data-pad": PAD });
    const force = svgEl("g", { class: "pose-force" });
    const linkage = svgEl("g", { class: "pose-linkage" });
    const handle = svgEl("circle", { class: "pose-handle", r: 7, cx: -99, cy: -99 });
    const target = svgEl("circle", { class: "pose-target", r: 3, cx: -99, cy: -99 });
    svg.append(svgEl("rect", { class: "pose-bg", x: 0, y: 0, width: WIDTH, height: f.height }),
      workspaceLayer(scene, f), force, linkage, target, handle);

    const status = el("p", { class: "pose-status", role: "status", text: "…" });
    const notes = el("p", { class: "pose-notes" });
    const acts = el("table", { class: "data small pose-actuators" },
      el("caption", { text: "actuators against their limits" }),
      el("tbody", {}, ...scene.actuators.map(actuatorRow)));
    const omega = el("p", { class: "pose-omega" });
    const forceText = scene.force ? el("p", { class: "pose-force-text" }) : null;
    const haptic = scene.haptic.length ? el("p", { class: "pose-haptic" }) : null;
    const where = el("p", { class: "pose-where" });
    let phiInput = null;
    let phiText = null;
    const pose = { ...scene.start };
    const controls = [];
    if (scene.oriented) {
      const [lo, hi] = scene.phi_range;
      phiInput = el("input", { type: "range", class: "pose-phi", step: "0.5",
        min: String(Math.max(-180, Math.floor(lo - 45))), max: String(Math.min(180, Math.ceil(hi + 45))),
        value: String(pose.phi), "aria-label": "plate orientation φ (degrees)" });
      phiText = el("span", { class: "phi-value" });
      controls.push(el("label", { class: "line pose-phi-line" }, "φ ", phiInput, " ", phiText,
        el("span", { class: "hint", text: ` (the study's range ${fmt(lo)}° to ${fmt(hi)}°;`
          + " the mouse wheel over the view turns the plate)" })));
    }
    placeholder.replaceWith(el("div", { class: "pose-body" }, svg, ...controls, status, notes,
      where, el("div", { class: "scroll" }, acts), omega, forceText, haptic));

    // -- asking the server: one request in flight, the latest pose wins
    let inflight = false;
    let next = null;
    function request(p) {
      next = { ...p };
      section.dataset.pending = "1";
      target.setAttribute("cx", f.sx(p.x));
      target.setAttribute("cy", f.sy(p.y));
      if (!inflight) pump();
    }
    async function pump() {
      inflight = true;
      while (next) {
        const p = next;
        next = null;
        const q = new URLSearchParams({ x: String(p.x), y: String(p.y) });
        if (scene.oriented) q.set("phi", String(p.phi));
        try {
          const answer = await getJSON(`${scene.pose_url}?${q}`);
          render(answer); // the latest answer is drawn; a newer pose, if any, is asked next
        } catch (err) {
          section.dataset.status = "error";
          status.className = "pose-status error";
          status.textContent = `the pose could not be computed: ${err.message}`;
        }
      }
      inflight = false;
      section.dataset.pending = "0";
    }

    function drawLinkage(d) {
      const nodes = [];
      if (d.body.length) {
        nodes.push(svgEl("polygon", { class: "pose-body-poly",
          points: d.body.map(([x, y]) => `${f.sx(x)},${f.sy(y)}`).join(" ") }));
      }
      for (const [[xa, ya], [xb, yb]] of d.links) {
        nodes.push(svgEl("line", { class: "pose-link", x1: f.sx(xa), y1: f.sy(ya),
          x2: f.sx(xb), y2: f.sy(yb) }));
      }
      for (const [x, y] of [...d.links.flat(), ...d.body]) {
        nodes.push(svgEl("circle", { class: "pose-joint", r: 2.5, cx: f.sx(x), cy: f.sy(y) }));
      }
      d.bases.forEach(([x, y], i) => {
        const g = svgEl("rect", { class: "pose-base", x: f.sx(x) - 5, y: f.sy(y) - 5,
          width: 10, height: 10 });
        const t = svgEl("title");
        t.textContent = d.base_labels[i] || `base ${i + 1}`;
        g.append(t);
        nodes.push(g);
      });
      linkage.replaceChildren(...nodes);
    }

    function drawForce(fa, hx, hy) {
      if (!fa || !fa.available || !fa.polygon.length) { force.replaceChildren(); return; }
      const rmax = Math.max(...fa.polygon.map(([a, b]) => Math.hypot(a, b)), 1e-300);
      const s = (FORCE_SIZE * WIDTH) / rmax; // SVG units per newton
      const pts = fa.polygon.map(([a, b]) => `${hx + a * s},${hy - b * s}`).join(" ");
      force.replaceChildren(svgEl("polygon", { class: "force-polygon", points: pts }),
        svgEl("circle", { class: "force-iso", cx: hx, cy: hy, r: Math.max(0, fa.isotropic * s) }));
      force.dataset.scale = String(s);
    }

    function render(a) {
      section.dataset.status = a.status;
      section.dataset.pose = [a.pose.x, a.pose.y, a.pose.phi ?? ""].join(" ");
      status.className = `pose-status ${a.status}`;
      status.textContent = `${STATUS_TEXT[a.status] || a.status}${a.reason ? `: ${a.reason}` : ""}`;
      notes.textContent = a.notes.join("; ");
      const phi = scene.oriented ? `, φ = ${fmt(a.pose.phi)}°` : "";
      where.textContent = `handle at (${fmt(a.pose.x, 5)}, ${fmt(a.pose.y, 5)}) ${scene.unit}${phi}`
        + (a.workspace === null ? "" : ` · in workspace ${a.workspace} of the final map`);
      if (phiText) phiText.textContent = `${fmt(a.pose.phi)}°`;
      const hx = f.sx(a.pose.x);
      const hy = f.sy(a.pose.y);
      handle.setAttribute("cx", hx);
      handle.setAttribute("cy", hy);
      handle.setAttribute("class", `pose-handle ${a.status}`);
      if (a.drawing) { drawLinkage(a.drawing); linkage.classList.remove("stale"); }
      else linkage.classList.add("stale"); // out of reach: the last linkage, greyed
      for (const r of a.actuators) {
        const row = acts.querySelector(`tr[data-actuator="${r.name}"]`);
        const value = row.querySelector(".act-value");
        value.textContent = r.value === null ? "no solution" : `${fmt(r.value, 5)} ${r.unit}`;
        value.dataset.value = r.value === null ? "" : String(r.value);
        row.classList.toggle("outside", !r.within);
        const mark = row.querySelector(".act-mark");
        if (r.min !== null && r.value !== null) {
          const t = (r.value - r.min) / (r.max - r.min);
          mark.style.left = `${Math.max(0, Math.min(1, t)) * 100}%`;
          mark.hidden = false;
        } else mark.hidden = true;
      }
      const w = a.omega;
      omega.className = `pose-omega ${w !== null && Math.abs(w) >= a.threshold ? "above" : "below"}`;
      omega.textContent = w === null ? `ω: none at this pose (T = ${fmt(a.threshold)} ${a.omega_unit})`
        : `ω = ${fmt(w, 5)} ${a.omega_unit}; |ω| ${Math.abs(w) >= a.threshold ? "≥" : "<"} T = `
          + `${fmt(a.threshold)} ${a.omega_unit}`;
      omega.dataset.omega = w === null ? "" : String(w);
      if (forceText) {
        const fa = a.force;
        forceText.textContent = fa && fa.available
          ? `isotropic force ${fmt(fa.isotropic)} ${fa.unit}`
            + (fa.isotropic_torque !== undefined ? `, isotropic torque ${fmt(fa.isotropic_torque)}`
              + ` ${fa.torque_unit}` : "") + " (polygon: the forces the actuators hold, at the handle)"
          : `force: ${fa ? fa.reason : "–"}`;
        drawForce(fa, hx, hy);
      }
      if (haptic) {
        const h = a.haptic;
        if (!h || !h.available) haptic.textContent = `haptic figures: ${h ? h.reason : "–"}`;
        else {
          const m = h.apparent_mass;
          haptic.textContent = [
            `position resolution δx = ${fmt(h.position_resolution)} ${h.position_resolution_unit}`,
            `force resolution δF = ${fmt(h.force_resolution)} ${h.force_resolution_unit}`,
            m ? `apparent mass Λ ${fmt(m.min)} to ${fmt(m.max)} ${h.apparent_mass_unit}` : null,
          ].filter(Boolean).join(" · ");
        }
      }
    }

    // -- the user's hand: drag (pointer events), wheel and slider for the orientation
    let dragging = false;
    function pointerPose(e) {
      const box = svg.getBoundingClientRect();
      const s = WIDTH / box.width;
      return { x: f.ux((e.clientX - box.left) * s), y: f.uy((e.clientY - box.top) * s) };
    }
    svg.addEventListener("pointerdown", (e) => {
      if (e.button !== 0) return;
      dragging = true;
      svg.setPointerCapture(e.pointerId);
      Object.assign(pose, pointerPose(e));
      request(pose);
      e.preventDefault();
    });
    svg.addEventListener("pointermove", (e) => {
      if (!dragging) return;
      Object.assign(pose, pointerPose(e));
      request(pose);
    });
    const end = () => { dragging = false; };
    svg.addEventListener("pointerup", end);
    svg.addEventListener("pointercancel", end);
    if (phiInput) {
      phiInput.addEventListener("input", () => { pose.phi = Number(phiInput.value); request(pose); });
      svg.addEventListener("wheel", (e) => {
        e.preventDefault();
        const lo = Number(phiInput.min);
        const hi = Number(phiInput.max);
        pose.phi = Math.max(lo, Math.min(hi, pose.phi + (e.deltaY < 0 ? 1 : -1) * (e.shiftKey ? 5 : 1)));
        phiInput.value = String(pose.phi);
        request(pose);
      }, { passive: false });
    }
    request(pose);
  }

  return { view };
})();
