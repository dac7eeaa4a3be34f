// spacearm view: animates one run's arm and draws its linked plots from the data embedded in
// this page (the <script id="spacearm-data"> element, written by the CLI's view/scene.rs). The
// geometry arrives computed by spacearm's kinematics; this script decodes, lays out and draws.
// docs/viewer.md describes the page, its data and its element ids.
"use strict";
(() => {
  const scene = JSON.parse(document.getElementById("spacearm-data").textContent);
  const col = decode(scene);
  const T = decodeTimes(scene);
  const last = scene.frames - 1;
  const n = scene.n_links;
  const reach = scene.link_lengths.reduce((a, b) => a + b, 0);
  const px = [], py = [];
  for (let i = 1; i <= n; i++) { px.push(col[`point${i}_x`]); py.push(col[`point${i}_y`]); }
  const $ = (id) => document.getElementById(id);
  const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];
  const TRAIL_S = 1.0;

  const state = { frame: 0, t: T[0], playing: false, speed: 1, k: scene.exaggeration,
                  trail: true, wall: 0 };

  // ---- data ----------------------------------------------------------------------------

  function bytesOf(base64) {
    const bin = atob(base64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new DataView(bytes.buffer);
  }

  // The frames' times: base64 of little-endian f64.
  function decodeTimes(s) {
    const view = bytesOf(s.times), t = new Float64Array(s.frames);
    for (let j = 0; j < s.frames; j++) t[j] = view.getFloat64(8 * j, true);
    return t;
  }

  // The columns of `data`: base64 of little-endian f32, one column after the other.
  function decode(s) {
    const view = bytesOf(s.data);
    const out = {};
    s.columns.forEach((name, c) => {
      const a = new Float32Array(s.frames);
      for (let j = 0; j < s.frames; j++) a[j] = view.getFloat32(4 * (c * s.frames + j), true);
      out[name] = a;
    });
    return out;
  }

  // The frame shown at time t: the last frame at or before t.
  function frameAt(t) {
    if (t >= T[last]) return last;
    let lo = 0, hi = last;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (T[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  // ---- geometry (relative to O, world axes, m) -----------------------------------------

  const rot = (a, [x, y]) => [Math.cos(a) * x - Math.sin(a) * y, Math.sin(a) * x + Math.cos(a) * y];

  // O and the end of each link at frame j: rest + k·(deflection) in the base frame, turned by θ₀;
  // with `cap`, no point is put farther than cap from its rest position (for fitting the view).
  function armPoints(j, k, cap = Infinity) {
    const pts = [[0, 0]];
    for (let i = 0; i < n; i++) {
      const r = scene.rest_points[i];
      let dx = k * (px[i][j] - r[0]), dy = k * (py[i][j] - r[1]);
      const d = Math.hypot(dx, dy);
      if (d > cap) { dx *= cap / d; dy *= cap / d; }
      pts.push(rot(col.base_angle[j], [r[0] + dx, r[1] + dy]));
    }
    return pts;
  }

  // The base body: a block behind O, in the base frame.
  const BODY = [[-0.42, -0.22], [0, -0.22], [0, 0.22], [-0.42, 0.22]]
    .map(([x, y]) => [x * reach, y * reach]);

  // Targets captured by frame j: centre on the extension of the last link, radius of a uniform
  // disc of the target's inertia (a point target gets a small fixed disc).
  function targets(j, pts) {
    const e = pts[n], b = pts[n - 1];
    const len = Math.hypot(e[0] - b[0], e[1] - b[1]) || 1;
    return scene.captures.filter((c) => c.time <= T[j]).map((c) => {
      const r = c.inertia > 0 ? Math.sqrt(2 * c.inertia / c.mass) : 0.04 * reach;
      return { c, x: e[0] + c.offset * (e[0] - b[0]) / len, y: e[1] + c.offset * (e[1] - b[1]) / len,
               r: Math.min(Math.max(r, 0.02 * reach), 0.2 * reach) };
    });
  }

  let fMax = 0, mMax = 0;
  for (let j = 0; j <= last; j++) {
    fMax = Math.max(fMax, Math.hypot(col.load_fx[j], col.load_fy[j]));
    mMax = Math.max(mMax, Math.abs(col.load_mz[j]));
  }
  const arrowLength = (f) => reach * (0.06 + 0.22 * f / fMax);

  // ---- the arm view ----------------------------------------------------------------------

  const arm = $("arm");
  const view = { w: 0, h: 0, s: 1, ox: 0, oy: 0, inset: null };
  const toPx = ([x, y]) => [view.ox + view.s * x, view.oy - view.s * y];
  const MARGIN = { top: 58, bottom: 46, side: 16 };

  // The tail of the load arrow at frame j (it points at the ender), or null without a force.
  function arrowTail(j, ender) {
    const fx = col.load_fx[j], fy = col.load_fy[j], f = Math.hypot(fx, fy);
    if (f === 0) return null;
    const len = arrowLength(f);
    return [ender[0] - len * fx / f, ender[1] - len * fy / f];
  }

  // The box (m, relative to O) of everything drawn at any frame. An exaggerated deflection
  // counts up to half the reach, so a large k enlarges the late small motion rather than
  // shrinking the whole drawing to fit the early large one (which then runs off the canvas).
  function drawnBox() {
    const box = [Infinity, Infinity, -Infinity, -Infinity];
    const add = ([x, y], r = 0) => {
      box[0] = Math.min(box[0], x - r); box[1] = Math.min(box[1], y - r);
      box[2] = Math.max(box[2], x + r); box[3] = Math.max(box[3], y + r);
    };
    for (let j = 0; j <= last; j++) {
      const pts = armPoints(j, state.k, 0.5 * reach);
      pts.forEach((p) => add(p));
      BODY.forEach((c) => add(rot(col.base_angle[j], c)));
      targets(j, pts).forEach((g) => add([g.x, g.y], g.r));
      const tail = arrowTail(j, pts[n]);
      if (tail) add(tail);
      if (col.load_mz[j] !== 0) add(pts[n], 0.09 * reach);
    }
    return box;
  }

  // Size the canvas, then scale and place the drawing so that it fits and leaves a corner free
  // for the inset of O's world path (bottom right, else top right, else beside the drawing).
  function layoutArm() {
    const dpr = window.devicePixelRatio || 1;
    view.w = arm.clientWidth;
    view.h = Math.round(Math.min(Math.max(view.w * 0.55, 300), 560));
    arm.style.height = view.h + "px";
    arm.width = Math.round(view.w * dpr);
    arm.height = Math.round(view.h * dpr);
    arm.getContext("2d").setTransform(dpr, 0, 0, dpr, 0, 0);

    const iw = Math.round(Math.min(Math.max(0.22 * view.w, 110), 180));
    const INSET = { w: iw, h: Math.round(iw * 2 / 3) };
    const box = drawnBox();
    const fit = (x0, y0, x1, y1) => {
      const s = Math.min((x1 - x0) / (box[2] - box[0]), (y1 - y0) / (box[3] - box[1]));
      return { s, ox: (x0 + x1) / 2 - s * (box[0] + box[2]) / 2,
               oy: (y0 + y1) / 2 + s * (box[1] + box[3]) / 2 };
    };
    const overlaps = (v, r) => {
      const x0 = v.ox + v.s * box[0], x1 = v.ox + v.s * box[2];
      const y0 = v.oy - v.s * box[3], y1 = v.oy - v.s * box[1];
      return x0 < r.x + r.w && r.x < x1 && y0 < r.y + r.h && r.y < y1;
    };
    const right = view.w - INSET.w - 8;
    const corners = [{ x: right, y: view.h - INSET.h - 8 }, { x: right, y: MARGIN.top }];
    const whole = fit(MARGIN.side, MARGIN.top, view.w - MARGIN.side, view.h - MARGIN.bottom);
    const free = corners.find((c) => !overlaps(whole, { ...c, ...INSET }));
    if (free) {
      Object.assign(view, whole);
      view.inset = { ...free, ...INSET };
    } else {
      Object.assign(view, fit(MARGIN.side, MARGIN.top, right - 16, view.h - MARGIN.bottom));
      view.inset = { ...corners[0], ...INSET };
    }
  }

  function line(ctx, pts) {
    ctx.beginPath();
    pts.forEach((p, i) => (i ? ctx.lineTo(...toPx(p)) : ctx.moveTo(...toPx(p))));
  }

  // A filled arrowhead with its tip at (x, y) pointing along the canvas angle a.
  function head(ctx, x, y, a, h = 9) {
    ctx.beginPath(); ctx.moveTo(x, y);
    ctx.lineTo(x - h * Math.cos(a - 0.4), y - h * Math.sin(a - 0.4));
    ctx.lineTo(x - h * Math.cos(a + 0.4), y - h * Math.sin(a + 0.4));
    ctx.fill();
  }

  function arrow(ctx, from, to, color, width) {
    const [x0, y0] = toPx(from), [x1, y1] = toPx(to);
    const a = Math.atan2(y1 - y0, x1 - x0);
    ctx.strokeStyle = ctx.fillStyle = color;
    ctx.lineWidth = width;
    ctx.beginPath(); ctx.moveTo(x0, y0);
    ctx.lineTo(x1 - 7 * Math.cos(a), y1 - 7 * Math.sin(a)); ctx.stroke();
    head(ctx, x1, y1, a);
  }

  // A label at (x, y) (its baseline), moved left if it would run past the canvas's right edge,
  // and to the left of its anchor if it would run into the inset.
  function text(ctx, s, x, y, color = "#5b6472", font = "12px system-ui, sans-serif", free = true) {
    ctx.fillStyle = color; ctx.font = font;
    const w = ctx.measureText(s).width, r = view.inset;
    x = Math.min(x, view.w - 4 - w);
    if (free && r && x < r.x + r.w && r.x < x + w && y - 12 < r.y + r.h && r.y < y + 3) {
      x = Math.min(x - w - 12, r.x - w - 4);
    }
    ctx.fillText(s, Math.max(2, x), y);
  }

  // The frame drawn in order: base, rest pose, trail, arm, targets, loads, labels, scale, inset.
  function drawArm() {
    const ctx = arm.getContext("2d"), j = state.frame;
    const pts = armPoints(j, state.k);
    ctx.clearRect(0, 0, view.w, view.h);
    drawBase(ctx, col.base_angle[j]);
    ctx.setLineDash([6, 5]); ctx.strokeStyle = "#9aa3b0"; ctx.lineWidth = 2;
    line(ctx, armPoints(j, 0)); ctx.stroke(); ctx.setLineDash([]);
    if (state.trail) drawTrail(ctx, j);
    drawLinks(ctx, pts);
    drawTargets(ctx, j, pts);
    drawLoad(ctx, j, pts[n]);
    drawLabels(ctx, j);
    drawScaleBars(ctx);
    drawInset(ctx);
  }

  // The base body and its axes x_B (red), y_B (green), turned by θ₀.
  function drawBase(ctx, theta0) {
    const at = (p) => rot(theta0, [p[0] * reach, p[1] * reach]);
    ctx.fillStyle = "#dde1e8"; ctx.strokeStyle = "#8a93a3"; ctx.lineWidth = 1.5;
    line(ctx, BODY.map((c) => rot(theta0, c))); ctx.closePath(); ctx.fill(); ctx.stroke();
    arrow(ctx, at([-0.21, 0]), at([-0.09, 0]), "#c0392b", 1.5);
    arrow(ctx, at([-0.21, 0]), at([-0.21, 0.12]), "#27ae60", 1.5);
    const [xx, xy] = toPx(at([-0.09, -0.05])), [yx, yy] = toPx(at([-0.19, 0.12]));
    text(ctx, "x_B", xx - 8, xy + 6);
    text(ctx, "y_B", yx + 2, yy);
    const [bx, by] = toPx(at([-0.4, -0.19]));
    text(ctx, "base", bx, by);
  }

  // The ender's path over the last TRAIL_S seconds, relative to the base, fading out.
  function drawTrail(ctx, j) {
    const j0 = frameAt(T[j] - TRAIL_S), theta0 = col.base_angle[j];
    const at = (i) => rot(theta0 - col.base_angle[i], armPoints(i, state.k)[n]);
    let prev = at(j0);
    ctx.lineWidth = 2;
    for (let i = j0 + 1; i <= j; i++) {
      const p = at(i), alpha = 0.15 + 0.85 * (i - j0) / (j - j0 + 1);
      ctx.strokeStyle = `rgba(230, 126, 34, ${alpha.toFixed(3)})`;
      line(ctx, [prev, p]); ctx.stroke();
      prev = p;
    }
  }

  // Links (blue), joints (white discs) and the ender (orange).
  function drawLinks(ctx, pts) {
    ctx.strokeStyle = "#1f4e79"; ctx.lineWidth = 7; ctx.lineCap = "round"; ctx.lineJoin = "round";
    line(ctx, pts); ctx.stroke(); ctx.lineCap = "butt";
    for (const p of pts.slice(0, n)) {
      const [x, y] = toPx(p);
      ctx.beginPath(); ctx.arc(x, y, 6, 0, 2 * Math.PI);
      ctx.fillStyle = "#fff"; ctx.fill();
      ctx.strokeStyle = "#1d2430"; ctx.lineWidth = 2; ctx.stroke();
    }
    const [ex, ey] = toPx(pts[n]);
    ctx.beginPath(); ctx.arc(ex, ey, 4.5, 0, 2 * Math.PI); ctx.fillStyle = "#e67e22"; ctx.fill();
  }

  function drawTargets(ctx, j, pts) {
    for (const g of targets(j, pts)) {
      const [x, y] = toPx([g.x, g.y]), r = g.r * view.s;
      ctx.beginPath(); ctx.arc(x, y, r, 0, 2 * Math.PI);
      ctx.fillStyle = "rgba(39, 174, 96, 0.35)"; ctx.fill();
      ctx.strokeStyle = "#1e8449"; ctx.lineWidth = 1.5; ctx.stroke();
      text(ctx, `target ${g.c.mass} kg (t ≥ ${g.c.time} s)`, x + r + 4, y + 14, "#1e8449");
    }
  }

  // The ender load while a pulse acts: F pushing on the ender (red), M_z as a turning arrow.
  function drawLoad(ctx, j, ender) {
    const bold = "bold 12px system-ui, sans-serif";
    const tail = arrowTail(j, ender);
    if (tail) {
      arrow(ctx, tail, ender, "#c0392b", 3);
      const [tx, ty] = toPx(tail), f = Math.hypot(col.load_fx[j], col.load_fy[j]);
      text(ctx, `F = ${fmtSig(f)} N`, tx + 6, ty - 4, "#c0392b", bold);
    }
    const m = col.load_mz[j];
    if (m !== 0) {
      // three quarters of a turn, counter-clockwise on the screen for M_z > 0 (canvas angles
      // grow clockwise), with the head at its end along the direction of travel
      const [ex, ey] = toPx(ender), r = 0.07 * reach * view.s, a0 = 0.25 * Math.PI, ccw = m > 0;
      const a1 = ccw ? a0 - 1.5 * Math.PI : a0 + 1.5 * Math.PI;
      ctx.strokeStyle = ctx.fillStyle = "#8e44ad"; ctx.lineWidth = 2.5;
      ctx.beginPath(); ctx.arc(ex, ey, r, a0, a1, ccw); ctx.stroke();
      const along = a1 + (ccw ? -Math.PI / 2 : Math.PI / 2);
      head(ctx, ex + r * Math.cos(a1), ey + r * Math.sin(a1), along);
      text(ctx, `M = ${fmtSig(m)} N·m`, ex + r + 4, ey - r, "#8e44ad", bold);
    }
  }

  // The time, the base angle and what the drawing shows.
  function drawLabels(ctx, j) {
    const k = state.k;
    text(ctx, `t = ${timeText(j)}`, 12, 20, "#1d2430", "bold 14px system-ui, sans-serif");
    const theta0 = fixed(col.base_angle[j] * 180 / Math.PI, 2);
    text(ctx, `θ₀ = ${theta0}°`, 130, 20, "#1d2430", "13px system-ui, sans-serif");
    text(ctx, k === 1 ? "deflection at true scale · dashed: rest pose"
                      : `deflection ×${k} about the rest pose (dashed) · lengths at true scale`,
         12, 38, k === 1 ? "#5b6472" : "#d35400", "13px system-ui, sans-serif");
    if (state.trail) {
      text(ctx, `orange: ender path over the last ${TRAIL_S} s, relative to the base`, 12, 54,
           "#5b6472", "13px system-ui, sans-serif");
    }
  }

  // A bar for lengths and, when exaggerated, one for deflections.
  function drawScaleBars(ctx) {
    const y = view.h - 16;
    const bar = (x, len, label) => {
      ctx.strokeStyle = "#1d2430"; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(x, y - 4); ctx.lineTo(x, y);
      ctx.lineTo(x + len, y); ctx.lineTo(x + len, y - 4); ctx.stroke();
      text(ctx, label, x + len + 6, y + 4, "#1d2430");
      return x + len + 16 + ctx.measureText(label).width;
    };
    const metres = niceBelow(0.25 * view.w / view.s);
    const x = bar(14, metres * view.s, metresText(metres));
    if (state.k !== 1) {
      const d = niceBelow(0.12 * view.w / (view.s * state.k));
      bar(x, d * state.k * view.s, `${metresText(d)} of deflection (×${state.k})`);
    }
  }

  // O's path in the world on its own scale, O now, and the direction of the base's x axis.
  const pathBox = (() => {
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (let i = 0; i <= last; i++) {
      x0 = Math.min(x0, col.base_x[i]); x1 = Math.max(x1, col.base_x[i]);
      y0 = Math.min(y0, col.base_y[i]); y1 = Math.max(y1, col.base_y[i]);
    }
    return { cx: (x0 + x1) / 2, cy: (y0 + y1) / 2, ext: Math.max(x1 - x0, y1 - y0) };
  })();

  function drawInset(ctx) {
    const r = view.inset, j = state.frame, b = pathBox;
    ctx.fillStyle = "rgba(255, 255, 255, 0.92)"; ctx.strokeStyle = "#c5ccd6"; ctx.lineWidth = 1;
    ctx.fillRect(r.x, r.y, r.w, r.h); ctx.strokeRect(r.x, r.y, r.w, r.h);
    const small = "11px system-ui, sans-serif";
    const title = r.w < 170 ? "O in the world" : "O in the world (x_W →, y_W ↑)";
    text(ctx, title, r.x + 6, r.y + 13, "#5b6472", small, false);
    const cx = r.x + r.w / 2, cy = r.y + 18 + (r.h - 34) / 2;
    const s = b.ext > 1e-9 ? Math.min(r.w - 24, r.h - 40) / b.ext : 0;
    const map = (i) => [cx + s * (col.base_x[i] - b.cx), cy - s * (col.base_y[i] - b.cy)];
    if (s > 0) {
      ctx.strokeStyle = "#8a93a3"; ctx.lineWidth = 1.5; ctx.beginPath();
      for (let i = 0; i <= last; i++) ctx[i ? "lineTo" : "moveTo"](...map(i));
      ctx.stroke();
      const len = niceBelow(b.ext / 2), x = r.x + 8, y = r.y + r.h - 8;
      ctx.strokeStyle = "#5b6472"; ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.moveTo(x, y - 3); ctx.lineTo(x, y);
      ctx.lineTo(x + len * s, y); ctx.lineTo(x + len * s, y - 3); ctx.stroke();
      text(ctx, metresText(len), x + len * s + 5, y + 3, "#5b6472", small, false);
    } else {
      text(ctx, "O does not move", r.x + 6, r.y + r.h - 6, "#5b6472", small, false);
    }
    const [x, y] = s > 0 ? map(j) : [cx, cy], a = col.base_angle[j];
    ctx.strokeStyle = "#c0392b"; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(x, y);
    ctx.lineTo(x + 14 * Math.cos(a), y - 14 * Math.sin(a)); ctx.stroke();
    ctx.beginPath(); ctx.arc(x, y, 4, 0, 2 * Math.PI); ctx.fillStyle = "#1f4e79"; ctx.fill();
  }

  // ---- numbers ---------------------------------------------------------------------------

  function niceStep(x) {
    const e = Math.pow(10, Math.floor(Math.log10(x))), m = x / e;
    return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 5 ? 5 : 10) * e;
  }
  function niceBelow(x) {
    const e = Math.pow(10, Math.floor(Math.log10(x))), m = x / e;
    return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * e;
  }
  const fmtSig = (v) => String(Number(v.toPrecision(4)));
  const fixed = (v, d) => (Math.abs(v) < 0.5 * Math.pow(10, -d) ? 0 : v).toFixed(d);
  function metresText(m) {
    if (m >= 1) return `${fmtSig(m)} m`;
    if (m >= 1e-3) return `${fmtSig(m * 1e3)} mm`;
    return `${fmtSig(m * 1e6)} µm`;
  }
  const frameDt = scene.stride / scene.output_rate;
  const timeDigits = Math.min(6, Math.max(0, Math.ceil(-Math.log10(frameDt) - 1e-9)));
  const timeText = (j) => `${T[j].toFixed(timeDigits)} s`;

  // ---- plots -----------------------------------------------------------------------------

  const plotsDiv = $("plots"), plots = [];
  const M = { left: 62, right: 12, top: 8, bottom: 22 };

  function makePlot(group) {
    const div = document.createElement("div");
    div.className = "plot"; div.dataset.plot = group.id;
    const head = document.createElement("div");
    head.className = "plot-head";
    const title = document.createElement("span");
    title.className = "plot-title"; title.textContent = `${group.title} (${group.unit})`;
    head.append(title);
    const p = { group, div, on: group.series.map(() => true), spans: [],
                canvas: document.createElement("canvas") };
    group.series.forEach((s, i) => {
      const span = document.createElement("span");
      span.className = "series"; span.title = "Show or hide this line";
      span.innerHTML = `<span class="swatch" style="background:${COLORS[i % COLORS.length]}"></span>`;
      span.append(document.createTextNode(s.label + " "));
      const value = document.createElement("b");
      span.append(value);
      span.addEventListener("click", () => {
        p.on[i] = !p.on[i];
        span.classList.toggle("off", !p.on[i]);
        layoutPlot(p); drawCursor(p);
      });
      head.append(span); p.spans.push(value);
    });
    div.append(head, p.canvas);
    const timeAt = (e) => {
      const rect = p.canvas.getBoundingClientRect();
      const u = (e.clientX - rect.left - M.left) / (rect.width - M.left - M.right);
      return T[0] + Math.min(1, Math.max(0, u)) * (T[last] - T[0]);
    };
    p.canvas.addEventListener("mousemove", (e) => { if (!state.playing) seek(timeAt(e)); });
    p.canvas.addEventListener("click", (e) => seek(timeAt(e)));
    return p;
  }

  // Size the canvas, find the y range of the visible lines and draw the still part once.
  function layoutPlot(p) {
    const dpr = window.devicePixelRatio || 1, c = p.canvas;
    p.w = c.clientWidth; p.h = c.clientHeight;
    c.width = Math.round(p.w * dpr); c.height = Math.round(p.h * dpr);
    p.off = document.createElement("canvas");
    p.off.width = c.width; p.off.height = c.height;
    const ctx = p.off.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const g = p.group;
    let lo = Infinity, hi = -Infinity;
    g.series.forEach((s, i) => {
      if (!p.on[i]) return;
      for (const v of col[s.column]) { lo = Math.min(lo, v * g.scale); hi = Math.max(hi, v * g.scale); }
    });
    if (!(hi > lo)) {
      // a constant line (or none shown): a range of ±|value| (±1 about zero) around it
      const v = isFinite(lo) ? lo : 0, m = Math.abs(v) || 1;
      lo = v - m; hi = v + m;
    }
    const pad = 0.05 * (hi - lo);
    p.lo = lo - pad; p.hi = hi + pad;
    p.x = (t) => M.left + (t - T[0]) / (T[last] - T[0] || 1) * (p.w - M.left - M.right);
    p.y = (v) => M.top + (p.hi - v) / (p.hi - p.lo) * (p.h - M.top - M.bottom);

    // grid, ticks and labels
    ctx.font = "11px system-ui, sans-serif"; ctx.lineWidth = 1;
    const yt = niceStep((p.hi - p.lo) / 4), xt = niceStep((T[last] - T[0]) / 8 || 1);
    ctx.strokeStyle = "#e6e9ee"; ctx.fillStyle = "#5b6472"; ctx.textAlign = "right";
    for (let v = Math.ceil(p.lo / yt) * yt; v <= p.hi; v += yt) {
      ctx.beginPath(); ctx.moveTo(M.left, p.y(v)); ctx.lineTo(p.w - M.right, p.y(v)); ctx.stroke();
      ctx.fillText(tickText(v, yt), M.left - 5, p.y(v) + 4);
    }
    for (let t = Math.ceil(T[0] / xt) * xt; t <= T[last] + 1e-9; t += xt) {
      ctx.beginPath(); ctx.moveTo(p.x(t), M.top); ctx.lineTo(p.x(t), p.h - M.bottom); ctx.stroke();
      // the unit after the last tick, kept inside the canvas
      const end = t + xt > T[last] + 1e-9, label = tickText(t, xt) + (end ? " s" : "");
      ctx.textAlign = end && p.x(t) + ctx.measureText(label).width / 2 > p.w ? "right" : "center";
      ctx.fillText(label, ctx.textAlign === "right" ? p.w - 1 : p.x(t), p.h - 7);
    }
    ctx.textAlign = "left";
    ctx.strokeStyle = "#9aa3b0";
    ctx.strokeRect(M.left, M.top, p.w - M.left - M.right, p.h - M.top - M.bottom);

    // the lines
    ctx.lineWidth = 1.3;
    g.series.forEach((s, i) => {
      if (!p.on[i]) return;
      const a = col[s.column];
      ctx.strokeStyle = COLORS[i % COLORS.length];
      ctx.beginPath();
      for (let j = 0; j <= last; j++) {
        const x = p.x(T[j]), y = p.y(a[j] * g.scale);
        j ? ctx.lineTo(x, y) : ctx.moveTo(x, y);
      }
      ctx.stroke();
    });
  }

  function tickText(v, step) {
    const d = Math.max(0, Math.min(8, -Math.floor(Math.log10(step) + 1e-9)));
    return (Math.abs(v) < step * 1e-6 ? 0 : v).toFixed(d);
  }

  // The still part, then the cursor at the current time and the current values.
  function drawCursor(p) {
    const ctx = p.canvas.getContext("2d"), j = state.frame, g = p.group;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, p.canvas.width, p.canvas.height);
    // a plot laid out before the page had its size has an empty still part: nothing to draw
    // (drawImage of a 0-pixel canvas throws) until the next layout
    if (!p.off.width || !p.off.height) return;
    ctx.drawImage(p.off, 0, 0);
    const dpr = window.devicePixelRatio || 1;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const x = p.x(T[j]);
    ctx.strokeStyle = "#c0392b"; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(x, M.top); ctx.lineTo(x, p.h - M.bottom); ctx.stroke();
    g.series.forEach((s, i) => {
      const v = col[s.column][j] * g.scale;
      p.spans[i].textContent = fmtSig(v);
      if (!p.on[i]) return;
      ctx.beginPath(); ctx.arc(x, p.y(v), 3, 0, 2 * Math.PI);
      ctx.fillStyle = COLORS[i % COLORS.length]; ctx.fill();
    });
    p.canvas.dataset.cursorT = String(T[j]);
  }

  function buildPlots() {
    const picker = $("plot-picker");
    for (const g of scene.plots) {
      const p = makePlot(g);
      plots.push(p);
      const label = document.createElement("label"), box = document.createElement("input");
      box.type = "checkbox"; box.value = g.id; box.checked = g.shown;
      box.addEventListener("change", () => showPlot(p, box.checked));
      label.append(box, ` ${g.title}`);
      picker.append(label);
      if (g.shown) showPlot(p, true);
    }
  }

  // Plots appear in the order of the picker.
  function showPlot(p, on) {
    if (!on) { p.div.remove(); return; }
    const after = plots.slice(plots.indexOf(p) + 1).find((q) => q.div.isConnected);
    plotsDiv.insertBefore(p.div, after ? after.div : null);
    layoutPlot(p); drawCursor(p);
  }

  // ---- controls --------------------------------------------------------------------------

  const scrub = $("scrub"), playButton = $("play"), timeLabel = $("time");
  scrub.min = String(T[0]); scrub.max = String(T[last]);

  function draw() {
    drawArm();
    for (const p of plots) if (p.div.isConnected) drawCursor(p);
    timeLabel.textContent = timeText(state.frame);
  }

  function seek(t) {
    state.t = Math.min(Math.max(t, T[0]), T[last]);
    scrub.value = String(state.t);
    const j = frameAt(state.t);
    if (j !== state.frame || !view.w) { state.frame = j; draw(); }
  }
  const step = (d) => { pause(); seek(T[Math.min(Math.max(state.frame + d, 0), last)]); };

  function play() {
    if (state.frame >= last) seek(T[0]);
    state.playing = true; state.wall = performance.now();
    playButton.textContent = "❚❚ Pause";
    requestAnimationFrame(tick);
  }
  function pause() { state.playing = false; playButton.textContent = "▶ Play"; }
  function tick(now) {
    if (!state.playing) return;
    const dt = Math.min(0.1, Math.max(0, (now - state.wall) / 1000));
    state.wall = now;
    const t = state.t + dt * state.speed;
    if (t >= T[last]) { seek(T[last]); pause(); return; }
    seek(t);
    requestAnimationFrame(tick);
  }
  const toggle = () => (state.playing ? pause() : play());

  playButton.addEventListener("click", toggle);
  $("step-back").addEventListener("click", () => step(-1));
  $("step-forward").addEventListener("click", () => step(1));
  scrub.addEventListener("input", () => seek(parseFloat(scrub.value)));
  const speed = $("speed");
  speed.addEventListener("change", () => { state.speed = parseFloat(speed.value); });
  const faster = (d) => {
    speed.selectedIndex = Math.min(Math.max(speed.selectedIndex + d, 0), speed.options.length - 1);
    speed.dispatchEvent(new Event("change"));
  };
  const ex = $("exaggeration");
  const ks = [];
  for (let e = 1; e <= 1e4; e *= 10) for (const m of [1, 2, 5]) if (m * e <= 1e4) ks.push(m * e);
  for (const k of ks) ex.add(new Option(String(k), String(k), false, k === state.k));
  ex.addEventListener("change", () => { state.k = parseFloat(ex.value); layoutArm(); drawArm(); });
  $("trail").addEventListener("change", (e) => { state.trail = e.target.checked; drawArm(); });

  document.addEventListener("keydown", (e) => {
    if (e.altKey || e.ctrlKey || e.metaKey) return;
    if (e.target.tagName === "SELECT" && e.key !== " ") return;
    switch (e.key) {
      case " ": toggle(); break;
      case "ArrowRight": step(e.shiftKey ? 10 : 1); break;
      case "ArrowLeft": step(e.shiftKey ? -10 : -1); break;
      case "Home": pause(); seek(T[0]); break;
      case "End": pause(); seek(T[last]); break;
      case "+": case "=": faster(1); break;
      case "-": faster(-1); break;
      default: return;
    }
    e.preventDefault();
  });
  // a focused button would also take the space as a click
  for (const b of document.querySelectorAll("button")) {
    b.addEventListener("keyup", (e) => { if (e.key === " ") e.preventDefault(); });
  }

  window.addEventListener("resize", () => {
    layoutArm();
    for (const p of plots) if (p.div.isConnected) layoutPlot(p);
    draw();
  });

  // for scripts: window.spacearmView.seek(2.5), .play(), .pause(), .frame, .time
  window.spacearmView = { scene, seek, play, pause,
                          get frame() { return state.frame; }, get time() { return T[state.frame]; } };

  buildPlots();
  layoutArm();
  seek(T[0]);
  draw();
})();
