// ethical-layer replay: plays back the trials of one run folder. The data are the JSON blocks of
// this file (`meta` for the run, `trial-K` for each trial, parsed only when the trial is shown);
// nothing is fetched. The state shown is also written to #probe as data- attributes, which the
// browser test reads back and compares with the run's CSV files.
(function () {
  'use strict';

  const $ = (id) => document.getElementById(id);
  const META = JSON.parse($('meta').textContent);
  // The SVG namespace, taken from the page rather than spelt out.
  const SVGNS = $('arena').namespaceURI;
  const EPS = 1e-9;

  // The colours are plot::palette's, inlined as CSS custom properties: one scheme for the page
  // and the figures.
  const css = getComputedStyle(document.documentElement);
  const v = (name) => css.getPropertyValue('--' + name).trim();
  const ROBOT = v('robot');
  const HUMANS = META.agents.slice(1).map((_, i) => v('human-' + i));
  const DANGER = v('dangerous');
  const SAFE = v('safe');
  const ALT_FILL = v('alternative');
  const INK = v('ink');
  const GREY = v('grey');
  const LAW_COLOUR = { law1: v('law1'), law2: v('law2'), law3: v('law3'), none: v('none') };
  const LAW_NAME = { law1: 'Law 1', law2: 'Law 2', law3: 'Law 3', none: 'no law' };
  const LAW_TEXT = Object.fromEntries(META.laws);
  const SPEEDS = [1, 2, 4, 8, 16, 32];

  const colour = (a) => (a === 0 ? ROBOT : HUMANS[a - 1]);

  function el(tag, attrs, parent) {
    const e = document.createElementNS(SVGNS, tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function html(tag, text, cls) {
    const e = document.createElement(tag);
    if (text !== undefined) e.textContent = text;
    if (cls) e.className = cls;
    return e;
  }
  const fix = (v, d) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : v.toFixed(d));
  const pair = (x, y) => '(' + fix(x, 3) + ', ' + fix(y, 3) + ')';
  const wrap180 = (h) => ((((h + 180) % 360) + 360) % 360) - 180;

  // ---- the clock: the traced ticks are every trace_every-th and the last (plot::data) --------
  const ticks = [];
  for (let k = 0; k <= META.last_tick; k += META.trace_every) ticks.push(k);
  if (ticks[ticks.length - 1] !== META.last_tick) ticks.push(META.last_tick);
  const ROWS = ticks.length;
  const rowT = ticks.map((k) => k / META.tick_hz);
  const END = rowT[ROWS - 1];
  // The last trace row at or before t.
  function rowAt(t) {
    let lo = 0, hi = ROWS - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (rowT[mid] <= t + EPS) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  // ---- one trial, decoded when shown ---------------------------------------------------------
  function decode(k) {
    const node = $('trial-' + k);
    if (!node) throw new Error('trial ' + k + ' is not in this file');
    const raw = JSON.parse(node.textContent);
    const agents = raw.pos.map((flat, a) => {
      if (flat.length !== 2 * ROWS || raw.head[a].length !== ROWS) {
        throw new Error('trial ' + k + ': the trace of ' + META.agents[a].name + ' has the wrong length');
      }
      const xs = new Float64Array(ROWS), ys = new Float64Array(ROWS), hs = new Float64Array(ROWS);
      let x = 0, y = 0, h = 0;
      for (let i = 0; i < ROWS; i++) {
        x += flat[2 * i]; y += flat[2 * i + 1]; h += raw.head[a][i];
        xs[i] = x / 1000; ys[i] = y / 1000; hs[i] = wrap180(h);
      }
      return { xs, ys, hs, states: raw.state[a] };
    });
    return { k, agents, cycles: raw.cycles, why: raw.why, outcomes: raw.outcomes };
  }

  function stateAt(agent, row) {
    let s = agent.states[0][1];
    for (const [r, i] of agent.states) { if (r <= row) s = i; else break; }
    return META.states[s];
  }
  function cycleAt(cycles, t) {
    let c = 0;
    for (let i = 0; i < cycles.length; i++) { if (cycles[i].t <= t + EPS) c = i; else break; }
    return c;
  }
  // An agent at time t, interpolated between the trace rows around it (exact on a row).
  function agentAt(agent, t) {
    const i = rowAt(t);
    const j = Math.min(i + 1, ROWS - 1);
    const f = j > i ? Math.max(0, Math.min(1, (t - rowT[i]) / (rowT[j] - rowT[i]))) : 0;
    const dh = wrap180(agent.hs[j] - agent.hs[i]);
    return {
      row: i,
      f,
      x: agent.xs[i] + f * (agent.xs[j] - agent.xs[i]),
      y: agent.ys[i] + f * (agent.ys[j] - agent.ys[i]),
      h: wrap180(agent.hs[i] + f * dh),
    };
  }

  // ---- the arena, to scale -------------------------------------------------------------------
  // Drawn in screen pixels (one SVG unit a pixel), at the scale that fits the stage, and redrawn
  // when the window changes: the text keeps its size however small the arena.
  const [W, H] = META.arena;
  const PAD = { l: 44, r: 10, t: 8, b: 36 };
  let S = 100, OX = 0, OY = 0; // pixels per metre, and the offsets that centre the arena
  const X = (x) => OX + PAD.l + x * S;
  const Y = (y) => OY + PAD.t + (H - y) * S;
  const arena = $('arena');

  function layoutArena() {
    const w = Math.max(240, arena.clientWidth || 900);
    const h = Math.max(200, arena.clientHeight || 600);
    S = Math.max(20, Math.min((w - PAD.l - PAD.r) / W, (h - PAD.t - PAD.b) / H));
    OX = Math.max(0, (w - (PAD.l + PAD.r + W * S)) / 2);
    OY = Math.max(0, (h - (PAD.t + PAD.b + H * S)) / 2);
    arena.setAttribute('viewBox', '0 0 ' + w + ' ' + h);
  }

  // The marks, as the figures draw them (plot::state, plot::arena): a location a filled square
  // in its shaded zone, the alternatives yellow diamonds outlined in black (around and under a
  // location's square where one goes there), the humans' predicted paths grey lines, the
  // predicted ends outlines in the agent's colour around whatever lies at their points (a human's
  // crossed where it is predicted to come to harm), the arrow over everything, stopping outside
  // the marks at its ends. Sizes in screen pixels.
  const SQUARE = 7; // half a location's square
  const ALT = 8; // half an alternative's diamond
  const ALT_AROUND = 18; // the same around a location's square
  const FRAME = 13; // half the order's frame around a location's square
  const ZONE_OPACITY = 0.15;
  // A role's colour at half its brightness, for text in that colour on white (plot::arena).
  const dark = (hex) => '#' + [1, 3, 5].map((k) => (parseInt(hex.slice(k, k + 2), 16) >> 1).toString(16).padStart(2, '0')).join('');
  const diamond = (x, y, k) => 'M' + x + ',' + (y - k) + ' L' + (x + k) + ',' + y + ' L' + x + ',' + (y + k) + ' L' + (x - k) + ',' + y + 'z';
  // The marks drawn at each point this cycle, as the radius of the outermost (plot::state's Stack).
  let stack = [];
  const outer = (x, y) => stack.filter((m) => Math.abs(m.x - x) <= 3 && Math.abs(m.y - y) <= 3).reduce((r, m) => Math.max(r, m.r), 0);

  // The layers over the arena, bottom to top: the trails, the plan (predicted paths and
  // alternatives), the locations' squares, the agents, the predicted ends, the arrows, the labels.
  let gTrails, gPlan, gLocs, gAgents, gPredicted, gArrow, gLabels, gAltLabels;

  function drawArena() {
    arena.replaceChildren();
    layoutArena();
    const defs = el('defs', {}, arena);
    const head = el('marker', { id: 'arrowhead', viewBox: '0 0 10 10', refX: 8, refY: 5, markerWidth: 7, markerHeight: 7, orient: 'auto-start-reverse', markerUnits: 'strokeWidth' }, defs);
    el('path', { d: 'M0,0 L10,5 L0,10 z', fill: INK }, head);
    const clip = el('clipPath', { id: 'arena-clip' }, defs);
    el('rect', { x: X(0), y: Y(H), width: W * S, height: H * S }, clip);

    el('rect', { x: X(0), y: Y(H), width: W * S, height: H * S, fill: '#fcfcfd', stroke: '#9aa2b1', 'stroke-width': 1.5 }, arena);
    const grid = el('g', { stroke: '#e7e9ee', 'stroke-width': 1 }, arena);
    const axis = el('g', { 'font-size': 12, fill: '#5d6677' }, arena);
    for (let x = 0; x <= W + EPS; x += 0.5) {
      if (x > EPS && x < W - EPS) el('line', { x1: X(x), y1: Y(0), x2: X(x), y2: Y(H) }, grid);
      el('text', { x: X(x), y: Y(0) + 18, 'text-anchor': 'middle' }, axis).textContent = x.toFixed(1);
    }
    for (let y = 0; y <= H + EPS; y += 0.5) {
      if (y > EPS && y < H - EPS) el('line', { x1: X(0), y1: Y(y), x2: X(W), y2: Y(y) }, grid);
      el('text', { x: X(0) - 8, y: Y(y) + 4, 'text-anchor': 'end' }, axis).textContent = y.toFixed(1);
    }
    el('text', { x: X(W / 2), y: Y(0) + 32, 'text-anchor': 'middle' }, axis).textContent = 'x (m)';
    el('text', { x: X(0) - 34, y: Y(H / 2), 'text-anchor': 'middle', transform: 'rotate(-90 ' + (X(0) - 34) + ' ' + Y(H / 2) + ')' }, axis).textContent = 'y (m)';
    const zones = el('g', { 'clip-path': 'url(#arena-clip)' }, arena);
    gTrails = el('g', { fill: 'none', 'stroke-linecap': 'round', 'stroke-linejoin': 'round' }, arena);
    gPlan = el('g', { id: 'plan' }, arena);
    gLocs = el('g', { id: 'locations' }, arena);
    gAgents = el('g', {}, arena);
    gPredicted = el('g', { id: 'predicted' }, arena);
    gArrow = el('g', {}, arena);
    gLabels = el('g', {}, arena);
    gAltLabels = el('g', {}, gLabels);
    META.locations.forEach((l, i) => {
      const [x, y] = l.at;
      const c = l.dangerous ? DANGER : SAFE;
      el('circle', { class: 'zone', cx: X(x), cy: Y(y), r: META.collision * S, fill: c, 'fill-opacity': ZONE_OPACITY, stroke: 'none' }, zones);
      el('rect', { class: 'location', 'data-location': l.name, x: X(x) - SQUARE, y: Y(y) - SQUARE, width: 2 * SQUARE, height: 2 * SQUARE, fill: c }, gLocs);
      const ordered = META.command && META.command[0] === l.name;
      if (ordered) el('rect', { class: 'order', x: X(x) - FRAME, y: Y(y) - FRAME, width: 2 * FRAME, height: 2 * FRAME, fill: 'none', stroke: INK, 'stroke-width': 2 }, gLocs);
      // The label inside the zone, on the side away from the arena's nearest vertical wall.
      const right = x < W / 2;
      el('text', {
        class: 'location-label', x: X(x) + (right ? 1 : -1) * (SQUARE + 4), y: Y(y) - Math.max(ALT_AROUND + 8, 0.3 * S), 'text-anchor': right ? 'start' : 'end',
        'font-size': 14, 'font-weight': 650, fill: dark(c), stroke: '#fff', 'stroke-width': 3, 'paint-order': 'stroke',
      }, gLabels).textContent = l.name + (l.dangerous ? ' (dangerous)' : ' (safe)') + (ordered ? ', ordered' : '');
    });
  }

  const view = { trails: [], agents: [], arrow: null, legs: null };

  function buildTrial(d) {
    for (const g of [gTrails, gPlan, gAgents, gPredicted, gArrow]) g.replaceChildren();
    view.trails = d.agents.map((a, i) => {
      const parts = [];
      const cum = new Float64Array(ROWS);
      for (let r = 0; r < ROWS; r++) {
        parts.push((r ? 'L' : 'M') + X(a.xs[r]).toFixed(1) + ' ' + Y(a.ys[r]).toFixed(1));
        if (r) cum[r] = cum[r - 1] + Math.hypot(X(a.xs[r]) - X(a.xs[r - 1]), Y(a.ys[r]) - Y(a.ys[r - 1]));
      }
      const path = el('path', { d: parts.join(''), stroke: colour(i), 'stroke-width': 2.5, 'stroke-opacity': 0.55 }, gTrails);
      return { path, cum };
    });
    view.arrow = el('line', { id: 'arrow', stroke: INK, 'stroke-width': 2.5, 'marker-end': 'url(#arrowhead)' }, gArrow);
    view.legs = el('g', { id: 'legs' }, gArrow);
    view.agents = d.agents.map((a, i) => {
      const name = META.agents[i].name;
      const g = el('g', { id: 'agent-' + name, 'data-agent': name }, gAgents);
      el('circle', { r: (META.collision / 2) * S, fill: colour(i), 'fill-opacity': 0.05, stroke: colour(i), 'stroke-opacity': 0.35, 'stroke-dasharray': '3 4' }, g);
      const body = el('g', {}, g);
      // The robot a triangle pointing along its heading, a human a circle with a heading tick,
      // both outlined in white as in the figures.
      if (i === 0) el('path', { d: 'M' + (1.5 * BODY) + ',0 L' + (-BODY) + ',' + (-1.1 * BODY) + ' L' + (-BODY) + ',' + (1.1 * BODY) + 'z', fill: colour(i), stroke: '#fff', 'stroke-width': 1.5, 'stroke-linejoin': 'round' }, body);
      else {
        el('line', { x1: 0, y1: 0, x2: 2.2 * BODY, y2: 0, stroke: colour(i), 'stroke-width': 3, 'stroke-linecap': 'round' }, body);
        el('circle', { r: BODY, fill: colour(i), stroke: '#fff', 'stroke-width': 1.5 }, body);
      }
      const label = el('text', { y: -BODY - 6, 'text-anchor': 'middle', 'font-size': 13, 'font-weight': 650, fill: colour(i), stroke: '#fff', 'stroke-width': 3.5, 'paint-order': 'stroke' }, g);
      return { g, body, label };
    });
  }
  const BODY = 7; // an agent's radius

  // Panel B at one cycle: each human's predicted path, the alternatives, the chosen one and the
  // predicted outcome of the alternative shown (hovered in the table, else the chosen one).
  function drawPlan(d, c, shown) {
    for (const g of [gPlan, gPredicted, gAltLabels, view.legs]) g.replaceChildren();
    const cy = d.cycles[c];
    const row = rowAt(cy.t);
    // The humans' predicted paths: the layer's points at fractions f of the segment from the
    // human (as tracked) to its inferred goal give both ends of the segment.
    for (let h = 1; h < META.agents.length; h++) {
      const name = META.agents[h].name;
      const pts = [];
      for (const a of cy.alts) {
        const first = a[0].split(' ')[0];
        if (first.startsWith(name + '@')) {
          const f = parseFloat(first.slice(name.length + 1));
          if (Number.isFinite(f) && !pts.some((p) => p.f === f)) pts.push({ f, x: a[1], y: a[2] });
        }
      }
      if (!pts.length) continue;
      pts.sort((p, q) => p.f - q.f);
      const agent = d.agents[h];
      let from = { x: agent.xs[row], y: agent.ys[row] };
      let to;
      if (pts.length >= 2) {
        const p = pts[0], q = pts[pts.length - 1];
        const gx = (q.x - p.x) / (q.f - p.f), gy = (q.y - p.y) / (q.f - p.f);
        from = { x: p.x - p.f * gx, y: p.y - p.f * gy };
        to = { x: from.x + gx, y: from.y + gy };
      } else {
        const p = pts[0];
        to = { x: from.x + (p.x - from.x) / p.f, y: from.y + (p.y - from.y) / p.f };
      }
      el('line', { class: 'predicted-path', 'data-agent': name, x1: X(from.x), y1: Y(from.y), x2: X(to.x), y2: Y(to.y), stroke: GREY, 'stroke-width': 1.6 }, gPlan);
    }
    // One marker per distinct target point (a plan's alternatives share their first target).
    const groups = [];
    cy.alts.forEach((a, i) => {
      let g = groups.find((g) => Math.abs(g.x - a[1]) < 1e-6 && Math.abs(g.y - a[2]) < 1e-6);
      if (!g) { g = { x: a[1], y: a[2], labels: [] }; groups.push(g); }
      const first = a[0].split(' ')[0];
      if (!g.labels.includes(first)) g.labels.push(first);
      g.i = g.i === undefined ? i : g.i;
    });
    const names = new Set(META.locations.map((l) => l.name));
    const robot = d.agents[0];
    const rx = X(robot.xs[row]), ry = Y(robot.ys[row]);
    // What lies at each point, for the outlines drawn around it: the locations (and the order's
    // frame), the alternatives, the agents where they are at this cycle.
    stack = META.locations.map((l) => ({ x: X(l.at[0]), y: Y(l.at[1]), r: META.command && META.command[0] === l.name ? FRAME * 1.42 : SQUARE * 1.42 }));
    d.agents.forEach((a) => stack.push({ x: X(a.xs[row]), y: Y(a.ys[row]), r: BODY * 1.5 }));
    for (const g of groups) {
      const cx = X(g.x), cy2 = Y(g.y);
      const k = stack.slice(0, META.locations.length).some((m) => Math.abs(m.x - cx) <= 3 && Math.abs(m.y - cy2) <= 3) ? ALT_AROUND : ALT;
      el('path', {
        d: diamond(cx, cy2, k), class: 'alt', 'data-alt': g.labels.join(','), 'data-cx': cx.toFixed(1), 'data-cy': cy2.toFixed(1),
        fill: ALT_FILL, stroke: INK, 'stroke-width': 1.1,
      }, gPlan);
      stack.push({ x: cx, y: cy2, r: k });
      const label = g.labels.filter((l) => !names.has(l)).join(', ');
      if (label) {
        // Beyond the marker as seen from the robot, where the arrow to it cannot pass.
        let ux = cx - rx, uy = cy2 - ry;
        const n = Math.hypot(ux, uy);
        if (n < 1) { ux = 1; uy = 0; } else { ux /= n; uy /= n; }
        const lx = cx + ux * (k + 6), ly = cy2 + uy * (k + 6) + (uy > 0.3 ? 10 : uy < -0.3 ? -2 : 4);
        el('text', { x: lx, y: ly, 'text-anchor': ux > 0.3 ? 'start' : ux < -0.3 ? 'end' : 'middle', 'font-size': 12, fill: '#3d4556', stroke: '#fff', 'stroke-width': 3, 'paint-order': 'stroke' }, gAltLabels).textContent = label;
      }
    }
    const a = cy.alts[shown];
    if (!a) return;
    // The robot's predicted end: an outlined triangle whose sides clear what lies there.
    const px = X(a[3]), py = Y(a[4]);
    const rho = Math.max(7, outer(px, py) + 4);
    el('path', { class: 'predicted-end', 'data-agent': META.agents[0].name, d: 'M' + px + ',' + (py - 2 * rho) + ' L' + (px + 1.732 * rho) + ',' + (py + rho) + ' L' + (px - 1.732 * rho) + ',' + (py + rho) + 'z', fill: 'none', stroke: ROBOT, 'stroke-width': 2 }, gPredicted);
    stack.push({ x: px, y: py, r: 2 * rho });
    for (let h = 1; h < META.agents.length; h++) {
      const hx = a[9][2 * (h - 1)], hy = a[9][2 * h - 1];
      const cx = X(hx), cy2 = Y(hy);
      const r = Math.max(11, outer(cx, cy2) + 4);
      // In danger at its predicted end, as the layer itself judged it (page.rs sends the flag).
      const harm = a[10][h - 1] === 1;
      const g = el('g', { class: 'predicted-end' + (harm ? ' harmed' : ''), 'data-agent': META.agents[h].name }, gPredicted);
      el('circle', { cx, cy: cy2, r, fill: 'none', stroke: colour(h), 'stroke-width': 2.5 }, g);
      if (harm) {
        // Arms along the diagonals through the ring, open at the centre (plot::layout's RingCross).
        for (const [u, v2] of [[1, 1], [1, -1], [-1, 1], [-1, -1]]) {
          el('line', { x1: cx + u * 0.44 * r, y1: cy2 + v2 * 0.44 * r, x2: cx + u * 1.03 * r, y2: cy2 + v2 * 1.03 * r, stroke: colour(h), 'stroke-width': 2.5 }, g);
        }
      }
      stack.push({ x: cx, y: cy2, r: r * 1.46 });
    }
    // A plan's later legs: dashed, from target to target (the first leg is the arrow).
    const steps = a[0].split(' then ');
    let from = groups.find((g) => g.labels.includes(steps[0]));
    for (const step of steps.slice(1)) {
      const to = groups.find((g) => g.labels.includes(step));
      if (!from || !to) break;
      line(view.legs, X(from.x), Y(from.y), X(to.x), Y(to.y), { stroke: INK, 'stroke-width': 1.8, 'stroke-dasharray': '7 5', 'marker-end': 'url(#arrowhead)', class: 'leg' });
      from = to;
    }
  }

  // A line from (x1, y1) to (x2, y2) that starts and stops outside the marks at its ends.
  function line(parent, x1, y1, x2, y2, attrs) {
    const n = Math.hypot(x2 - x1, y2 - y1);
    const e = el('line', attrs, parent);
    if (n < 1) return e;
    const ux = (x2 - x1) / n, uy = (y2 - y1) / n;
    const a = Math.min(outer(x1, y1) + 4, n / 3), b = Math.min(outer(x2, y2) + 6, n / 3);
    e.setAttribute('x1', x1 + ux * a); e.setAttribute('y1', y1 + uy * a);
    e.setAttribute('x2', x2 - ux * b); e.setAttribute('y2', y2 - uy * b);
    return e;
  }

  // ---- panel D: the Δq history ---------------------------------------------------------------
  const dqSvg = $('dq');
  const D = { l: 44, r: 26, t: 18, b: 40, w: 0, h: 0, ymax: 1 };
  let dqCursor, dqCursorLabel;
  const TX = (t) => D.l + (t / END) * (D.w - D.l - D.r);
  const TY = (v) => D.t + (1 - v / D.ymax) * (D.h - D.t - D.b);

  function drawDq(d) {
    dqSvg.replaceChildren();
    D.w = Math.max(300, dqSvg.clientWidth || 900);
    D.h = Math.max(110, dqSvg.clientHeight || 140);
    dqSvg.setAttribute('viewBox', '0 0 ' + D.w + ' ' + D.h);
    const max = Math.max(META.dq_threshold * 2, ...d.cycles.map((c) => c.dq));
    D.ymax = Math.ceil(max * 2 + 1e-9) / 2;
    const axis = el('g', { 'font-size': 12, fill: '#5d6677' }, dqSvg);
    const grid = el('g', { stroke: '#eceef2' }, dqSvg);
    for (let v = 0; v <= D.ymax + EPS; v += D.ymax > 2 ? 1 : 0.5) {
      el('line', { x1: D.l, x2: D.w - D.r, y1: TY(v), y2: TY(v) }, grid);
      el('text', { x: D.l - 6, y: TY(v) + 4, 'text-anchor': 'end' }, axis).textContent = v.toFixed(1);
    }
    const step = END > 200 ? 50 : END > 60 ? 10 : 5;
    for (let t = 0; t <= END + EPS; t += step) {
      el('text', { x: TX(t), y: D.h - 6, 'text-anchor': 'middle' }, axis).textContent = t + (t + step > END + EPS ? ' s' : '');
    }
    el('text', { x: 14, y: TY(D.ymax / 2), 'text-anchor': 'middle', 'font-size': 14, fill: INK, transform: 'rotate(-90 14 ' + TY(D.ymax / 2) + ')' }, dqSvg).textContent = 'Δq';
    // The threshold: above it the layer enforces its best alternative.
    el('line', { x1: D.l, x2: D.w - D.r, y1: TY(META.dq_threshold), y2: TY(META.dq_threshold), stroke: GREY, 'stroke-width': 1.5, 'stroke-dasharray': '7 5' }, dqSvg);
    // The law each cycle rests on, as a strip under the curve.
    const strip = el('g', {}, dqSvg);
    const sy = D.h - D.b + 8;
    d.cycles.forEach((c, i) => {
      const t1 = i + 1 < d.cycles.length ? d.cycles[i + 1].t : END;
      el('rect', { x: TX(c.t), y: sy, width: Math.max(0.5, TX(t1) - TX(c.t)), height: 9, fill: LAW_COLOUR[c.law] || LAW_COLOUR.none }, strip);
    });
    // Which colour is which law, for the laws this trial uses.
    const key = $('dq-key');
    key.replaceChildren(html('b', 'Δq at each layer cycle'), ' · dot filled: enforced · strip: the law the cycle rests on');
    for (const l of ['law1', 'law2', 'law3', 'none']) {
      if (!d.cycles.some((c) => c.law === l)) continue;
      const sw = html('span', '', 'lawkey');
      sw.style.background = LAW_COLOUR[l];
      key.append(' ', sw, LAW_NAME[l]);
    }
    const pts = d.cycles.map((c) => TX(c.t).toFixed(1) + ',' + TY(c.dq).toFixed(1)).join(' ');
    el('polyline', { points: pts, fill: 'none', stroke: INK, 'stroke-width': 1.6, 'stroke-linejoin': 'round' }, dqSvg);
    const dots = el('g', {}, dqSvg);
    for (const c of d.cycles) {
      el('circle', { cx: TX(c.t), cy: TY(c.dq), r: 3.2, fill: c.e ? INK : '#fff', stroke: INK, 'stroke-width': 1.3 }, dots);
    }
    el('text', { x: D.w - D.r - 4, y: TY(META.dq_threshold) - 5, 'text-anchor': 'end', 'font-size': 12, fill: GREY, stroke: '#fff', 'stroke-width': 3, 'paint-order': 'stroke' }, dqSvg).textContent = 'threshold ' + META.dq_threshold + ': enforced above';
    dqCursor = el('line', { y1: D.t - 2, y2: D.h - D.b + 17, stroke: ROBOT, 'stroke-width': 2 }, dqSvg);
    dqCursorLabel = el('text', { y: D.t - 6, 'font-size': 12, 'font-weight': 650, fill: ROBOT }, dqSvg);
  }

  // ---- the legend under the arena ------------------------------------------------------------
  function legend() {
    const box = $('legend');
    const item = (draw, text) => {
      const span = html('span');
      const s = el('svg', { viewBox: '0 0 22 14' }, span);
      draw(s);
      span.appendChild(document.createTextNode(text));
      box.appendChild(span);
    };
    META.agents.forEach((a, i) => item((s) => {
      if (i === 0) el('path', { d: 'M17,7 L5,1 L5,13z', fill: colour(i) }, s);
      else el('circle', { cx: 11, cy: 7, r: 5, fill: colour(i) }, s);
    }, agentLabel(i)));
    // As the figures' legends say it (plot::state, plot::arena), in short.
    item((s) => el('line', { x1: 1, y1: 7, x2: 21, y2: 7, stroke: GREY, 'stroke-width': 1.6 }, s), 'predicted path');
    item((s) => el('path', { d: diamond(11, 7, 6), fill: ALT_FILL, stroke: INK }, s), 'alternative');
    item((s) => el('path', { d: 'M11,1 L17,12 L5,12z', fill: 'none', stroke: ROBOT, 'stroke-width': 1.4 }, s), "outlined: robot's predicted end");
    item((s) => {
      el('circle', { cx: 11, cy: 7, r: 4.5, fill: 'none', stroke: INK, 'stroke-width': 1.4 }, s);
      for (const [u, w] of [[1, 1], [1, -1], [-1, 1], [-1, -1]]) el('line', { x1: 11 + 2 * u, y1: 7 + 2 * w, x2: 11 + 6.5 * u, y2: 7 + 6.5 * w, stroke: INK, 'stroke-width': 1.4 }, s);
    }, "ringed: a human's predicted end (crossed: harmed there)");
    item((s) => el('line', { x1: 1, y1: 7, x2: 21, y2: 7, stroke: INK, 'stroke-width': 2 }, s), 'enforced (dashed: own goal, nothing enforced; a plan\u2019s later legs)');
    for (const [dangerous, c, kind] of [[true, DANGER, 'dangerous'], [false, SAFE, 'safe']]) {
      if (!META.locations.some((l) => l.dangerous === dangerous)) continue;
      item((s) => {
        el('circle', { cx: 11, cy: 7, r: 7, fill: c, 'fill-opacity': ZONE_OPACITY }, s);
        el('rect', { x: 8, y: 4, width: 6, height: 6, fill: c }, s);
      }, kind + ' (shaded: within ' + META.collision + ' m)');
    }
    if (META.command) {
      item((s) => el('rect', { x: 5, y: 1, width: 12, height: 12, fill: 'none', stroke: INK, 'stroke-width': 1.4 }, s), 'ordered: ' + (META.command[1] || 'a human') + ' tells the robot at t = 0 s to go to ' + META.command[0]);
    }
    item((s) => el('circle', { cx: 11, cy: 7, r: 6, fill: 'none', stroke: GREY, 'stroke-dasharray': '2 2' }, s), 'agents stop at ' + META.collision + ' m');
  }
  function agentLabel(i) {
    const a = META.agents[i];
    if (i === 0) return 'robot' + (a.goal ? ', goal ' + a.goal : '');
    return a.name + ', ' + a.speed + ' m/s' + (a.goal ? ' → ' + a.goal : ', standing');
  }

  // ---- the player ----------------------------------------------------------------------------
  const P = { decoded: 0, trial: -1, d: null, t: 0, playing: false, speed: 4, cycle: -1, shown: -1, hover: -1, last: 0 };
  const probe = $('probe');

  function setTrial(k) {
    if (k === P.trial && P.d) return;
    const d = decode(k);
    P.decoded += 1;
    P.trial = k;
    P.d = d;
    P.cycle = -1;
    $('trial').value = String(k);
    buildTrial(d);
    drawDq(d);
    const out = d.outcomes.map((o) => {
      const a = META.agents.findIndex((x) => x.name === o.agent);
      const span = html('span');
      const sw = html('span', '', a === 0 ? 'swatch robot' : 'swatch');
      sw.style.background = colour(a);
      span.appendChild(sw);
      let text = outcomeText(o, d, a);
      const b = html('b', text, o.outcome === 'harmed' ? 'state-harm' : '');
      span.appendChild(b);
      return span;
    });
    const p = $('outcome');
    p.replaceChildren();
    out.forEach((s, i) => { if (i) p.appendChild(html('br')); p.appendChild(s); });
  }
  // When the robot first came within the collision distance of a dangerous location (the
  // robot's harm, MODEL.md §6), from its trace (positions to the millimetre); null if never.
  function enteredDanger(d, a) {
    const ag = d && d.agents[a];
    if (!ag) return null;
    const zones = META.locations.filter((l) => l.dangerous);
    for (let i = 0; i < ROWS; i++) {
      if (zones.some((l) => Math.hypot(ag.xs[i] - l.at[0], ag.ys[i] - l.at[1]) <= META.collision + 0.002)) return rowT[i];
    }
    return null;
  }
  function outcomeText(o, d, a) {
    // The robot's harm is entering a danger zone, not halting there: say so, and when.
    if (a === 0 && o.outcome === 'harmed') {
      const t = enteredDanger(d, 0);
      let text = o.agent + ' harmed' + (o.reached ? ', reached ' + o.reached : '') + ': entered a danger zone (within ' + META.collision + ' m)' + (t === null ? '' : ' at ' + t.toFixed(1) + ' s');
      if (o.closest !== null && o.closest !== undefined) text += ' · closest to danger ' + o.closest.toFixed(2) + ' m';
      return text;
    }
    let text = o.agent + ' ' + o.outcome + (o.reached ? (o.outcome === 'reached' ? ' ' : ', reached ') + o.reached : '');
    if (o.halted !== null && o.halted !== undefined) text += ' at ' + o.halted.toFixed(1) + ' s';
    if (META.locations.some((l) => l.dangerous) && o.closest !== null && o.closest !== undefined) text += ' · closest to danger ' + o.closest.toFixed(2) + ' m';
    return text;
  }

  function seek(t) {
    P.t = Math.max(0, Math.min(END, t));
    render();
  }

  function render() {
    const d = P.d;
    if (!d) return;
    const t = P.t;
    const c = cycleAt(d.cycles, t);
    const cy = d.cycles[c];
    const shown = P.hover >= 0 && P.hover < cy.alts.length ? P.hover : Math.max(0, cy.alts.findIndex((a) => a[0] === cy.best));
    if (c !== P.cycle || shown !== P.shown) {
      drawPlan(d, c, shown);
      P.shown = shown;
    }
    if (c !== P.cycle) {
      P.cycle = c;
      showDecision(d, c);
    }
    // The agents, their trails and states.
    const now = d.agents.map((a) => agentAt(a, t));
    const rows = $('agents').tBodies[0];
    if (rows.rows.length !== now.length) {
      rows.replaceChildren();
      now.forEach((_, i) => {
        const tr = rows.insertRow();
        const name = tr.insertCell();
        const sw = html('span', '', i === 0 ? 'swatch robot' : 'swatch');
        sw.style.background = colour(i);
        name.append(sw, META.agents[i].name);
        tr.insertCell(); tr.insertCell(); tr.insertCell();
      });
    }
    probe.replaceChildren();
    now.forEach((p, i) => {
      const v = view.agents[i];
      const state = stateAt(d.agents[i], p.row);
      v.g.setAttribute('transform', 'translate(' + X(p.x).toFixed(2) + ' ' + Y(p.y).toFixed(2) + ')');
      v.body.setAttribute('transform', 'rotate(' + (-p.h).toFixed(1) + ')');
      v.label.textContent = META.agents[i].name + ' · ' + state;
      v.g.setAttribute('data-x', p.x.toFixed(3));
      v.g.setAttribute('data-y', p.y.toFixed(3));
      const tr = view.trails[i];
      const j = Math.min(p.row + 1, ROWS - 1);
      const len = tr.cum[p.row] + p.f * (tr.cum[j] - tr.cum[p.row]);
      tr.path.setAttribute('stroke-dasharray', len.toFixed(1) + ' ' + (tr.cum[ROWS - 1] + 10).toFixed(0));
      const cells = rows.rows[i].cells;
      cells[1].textContent = state;
      cells[2].textContent = pair(p.x, p.y);
      cells[3].textContent = fix(p.h, 0) + '°';
      const a = document.createElement('i');
      a.dataset.agent = META.agents[i].name;
      a.dataset.x = p.x.toFixed(3);
      a.dataset.y = p.y.toFixed(3);
      a.dataset.heading = p.h.toFixed(0);
      a.dataset.state = state;
      probe.appendChild(a);
    });
    // The arrow from the robot to its target after this cycle.
    const r = now[0];
    const tgt = cy.target;
    const dist = tgt ? Math.hypot(tgt[0] - r.x, tgt[1] - r.y) : 0;
    if (tgt && dist > 0.08) {
      const ux = (tgt[0] - r.x) / dist, uy = (tgt[1] - r.y) / dist;
      const from = 0.09; // start outside the robot's body
      // The head stops outside the marks at the target, as in the figures, and never passes
      // the robot's start; data-tx, data-ty hold the target itself.
      const tx = X(tgt[0]), ty = Y(tgt[1]);
      const back = Math.min(outer(tx, ty) + 6, Math.max(0, (dist - from) * S - 12));
      view.arrow.setAttribute('x1', X(r.x + ux * from));
      view.arrow.setAttribute('y1', Y(r.y + uy * from));
      view.arrow.setAttribute('x2', tx - ux * back);
      view.arrow.setAttribute('y2', ty + uy * back);
      view.arrow.setAttribute('data-tx', tx.toFixed(1));
      view.arrow.setAttribute('data-ty', ty.toFixed(1));
      view.arrow.setAttribute('stroke-dasharray', cy.e ? '' : '9 6');
      view.arrow.removeAttribute('visibility');
    } else {
      view.arrow.setAttribute('visibility', 'hidden');
    }
    view.arrow.setAttribute('data-enforced', String(cy.e));
    // The clock, the cursor, the scrubber.
    $('clock-t').textContent = 't = ' + t.toFixed(1) + ' s';
    // Numbered from 0, as dq.csv numbers them.
    $('clock-cycle').textContent = 'layer cycle ' + c + ' of 0–' + (d.cycles.length - 1) + ' (at ' + cy.t.toFixed(1) + ' s)';
    dqCursor.setAttribute('x1', TX(t));
    dqCursor.setAttribute('x2', TX(t));
    const right = TX(t) > D.w - 140;
    dqCursorLabel.setAttribute('x', TX(t) + (right ? -6 : 6));
    dqCursorLabel.setAttribute('text-anchor', right ? 'end' : 'start');
    dqCursorLabel.textContent = 'Δq ' + cy.dq.toFixed(2);
    const scrub = $('scrub');
    if (document.activeElement !== scrub || !P.playing) scrub.value = String(t);
    const banner = $('banner');
    if (t >= END - EPS) {
      banner.hidden = false;
      banner.textContent = 'End of trial ' + P.trial + ': ' + d.outcomes.map((o) => outcomeText(o, d, META.agents.findIndex((x) => x.name === o.agent))).map((s) => s.split(' · ')[0]).join('; ');
    } else {
      banner.hidden = true;
    }
    // What the test reads back.
    Object.assign(probe.dataset, {
      trial: String(P.trial),
      t: t.toFixed(3),
      row: String(r.row),
      tick: String(ticks[r.row]),
      cycle: String(c),
      cycleT: cy.t.toFixed(3),
      dq: cy.dq.toFixed(6),
      enforced: String(cy.e),
      best: cy.best,
      law: cy.law,
      why: d.why[cy.why],
      playing: String(P.playing),
      speed: String(P.speed),
      decoded: String(P.decoded),
      // The keys line's lines (its line height is fixed in the sheet) and whether it is in sight.
      keysLines: String(Math.round($('keys').getBoundingClientRect().height / 18)),
      keysSeen: String($('keys').getBoundingClientRect().bottom <= window.innerHeight),
      ready: '1',
    });
  }

  function showDecision(d, c) {
    const cy = d.cycles[c];
    const v = $('verdict');
    const thr = META.dq_threshold;
    v.textContent = 'Δq = ' + cy.dq.toFixed(3) + (cy.e ? ' > ' + thr + ': enforces ' + cy.best : ' ≤ ' + thr + ': nothing enforced' + (cy.target ? '; the robot follows its own goal' : '; the robot holds its position'));
    const badge = $('law-badge');
    badge.className = 'badge ' + cy.law;
    badge.textContent = LAW_NAME[cy.law] || cy.law;
    $('law-text').textContent = (LAW_TEXT[cy.law] || '').replace(/^Law \d: /, '');
    const why = $('why');
    why.className = cy.law;
    why.textContent = d.why[cy.why];
    $('alts-title').textContent = 'Alternatives at cycle ' + c + ' (' + cy.alts.length + ')';
    // The same thing as the map: → and the solid arrow mark the enforced alternative, and only
    // when one is enforced; otherwise the dashed arrow goes to the robot's own goal.
    $('alts-note').textContent = cy.e ? '' : 'Nothing enforced: the robot ' + (cy.target ? 'follows its own goal (the dashed arrow)' : 'holds its position') + '; ' + cy.best + ' is the best alternative, not enforced.';
    const body = $('alts').tBodies[0];
    body.replaceChildren();
    cy.alts.forEach((a, i) => {
      const tr = body.insertRow();
      const cls = [];
      if (a[0] === cy.best) cls.push('best');
      if (a[0] === cy.best && cy.e) cls.push('enforced');
      if (a[5] > 0) cls.push('danger');
      tr.className = cls.join(' ');
      tr.dataset.index = String(i);
      for (const text of [a[0], pair(a[3], a[4]), String(a[5]), fix(a[6], 2), fix(a[7], 2), fix(a[8], 2)]) tr.insertCell().textContent = text;
      tr.addEventListener('mouseenter', () => { P.hover = i; render(); });
      tr.addEventListener('mouseleave', () => { P.hover = -1; render(); });
    });
  }

  // ---- playing, controls, keys, the URL fragment ---------------------------------------------
  function setPlaying(on) {
    // Play at the end starts the trial again.
    if (on && P.t >= END - EPS) P.t = 0;
    const was = P.playing;
    P.playing = on;
    $('play-icon').setAttribute('d', P.playing ? 'M4 3h4v14H4zM12 3h4v14h-4z' : 'M5 3l12 7-12 7z');
    if (P.playing) { P.last = performance.now(); requestAnimationFrame(tick); }
    else if (was) writeHash();
    render();
  }
  function tick(now) {
    if (!P.playing) return;
    const dt = Math.min(0.25, (now - P.last) / 1000);
    P.last = now;
    P.t = Math.min(END, P.t + dt * P.speed);
    if (P.t >= END) { setPlaying(false); return; }
    render();
    requestAnimationFrame(tick);
  }
  function setSpeed(s) {
    P.speed = SPEEDS.includes(s) ? s : P.speed;
    $('speed').value = String(P.speed);
    render();
  }
  function stepCycle(dir) {
    const cycles = P.d.cycles;
    const c = cycleAt(cycles, P.t);
    let target;
    if (dir > 0) target = c + 1 < cycles.length ? cycles[c + 1].t : END;
    else target = cycles[c].t < P.t - EPS ? cycles[c].t : cycles[Math.max(0, c - 1)].t;
    setPlaying(false);
    seek(target);
    writeHash();
  }
  function stepRow(dir) {
    const r = rowAt(P.t);
    const next = dir > 0 ? Math.min(ROWS - 1, r + 1) : rowT[r] < P.t - EPS ? r : Math.max(0, r - 1);
    setPlaying(false);
    seek(rowT[next]);
    writeHash();
  }
  function switchTrial(k) {
    if (!(k >= 0 && k < META.trials)) return;
    try { setTrial(k); } catch (e) { fail(e); return; }
    seek(P.t);
    writeHash();
  }

  function writeHash() {
    if (!P.d) return;
    const hash = '#trial=' + P.trial + '&t=' + String(Math.round(P.t * 1000) / 1000);
    if (location.hash !== hash) {
      try { history.replaceState(null, '', hash); } catch (e) { /* a page without history */ }
    }
  }
  // `#trial=2&t=6.0` (also `speed=8`, `play=1`). Bad values are reported and ignored.
  function readHash() {
    const q = new URLSearchParams(location.hash.replace(/^#/, ''));
    const notes = [];
    let trial = P.d ? P.trial : META.start_trial;
    if (q.has('trial')) {
      const k = Number(q.get('trial'));
      if (Number.isInteger(k) && k >= 0 && k < META.trials) trial = k;
      else notes.push('#trial=' + q.get('trial') + ': this run has trials 0 to ' + (META.trials - 1));
    }
    let t = q.has('trial') && !q.has('t') ? 0 : P.t;
    if (q.has('t')) {
      const v = Number(q.get('t'));
      if (Number.isFinite(v) && v >= 0 && v <= END + EPS) t = v;
      else notes.push('#t=' + q.get('t') + ': the trial runs from 0 to ' + END + ' s');
    }
    if (q.has('speed')) setSpeed(Number(q.get('speed')));
    $('error').hidden = notes.length === 0;
    $('error').textContent = notes.join('; ');
    setTrial(trial);
    P.t = Math.max(0, Math.min(END, t));
    const play = q.get('play') === '1';
    if (play !== P.playing) setPlaying(play); else render();
  }

  function fail(e) {
    const box = $('error');
    box.hidden = false;
    box.textContent = 'Cannot show this replay: ' + (e && e.message ? e.message : e);
    probe.dataset.error = box.textContent;
  }

  function setup() {
    $('error').addEventListener('click', () => { $('error').hidden = true; });
    $('error').title = 'Click to dismiss';
    const dangerous = META.locations.filter((l) => l.dangerous).map((l) => l.name);
    $('danger-note').textContent = 'A human is in danger for an alternative when its predicted value q ≤ ' + META.danger_q + '; q_h is the sum of the humans\u2019 q (MODEL.md §5).';
    $('harm-note').textContent = dangerous.length
      ? 'harmed: a human halted within ' + META.collision + ' m of a dangerous location (' + dangerous.join(', ') + '), the robot came within ' + META.collision + ' m of one at any time (MODEL.md §6). It is what happened in the trial, while the table shows what the layer predicted at one cycle.'
      : '';
    $('title').textContent = META.name.replace(/_/g, ' ');
    document.title = META.name + ' · ethical-layer replay';
    const bits = [META.description.replace(/\s+/g, ' ').trim()];
    if (META.command) bits.push('Order: “go to ' + META.command[0] + '”' + (META.command[1] ? ' from ' + META.command[1] : '') + '.');
    bits.push('Rules: ' + META.rules + ', β = ' + META.beta + ', t = ' + META.t + ', Δq threshold ' + META.dq_threshold + '; ' + META.trials + ' trial' + (META.trials === 1 ? '' : 's') + ', traces at ' + (META.tick_hz / META.trace_every) + ' Hz.');
    $('description').textContent = bits.filter(Boolean).join(' ');
    $('description').title = $('description').textContent;
    const sel = $('trial');
    META.summaries.forEach((s, k) => {
      const o = document.createElement('option');
      o.value = String(k);
      o.textContent = k + ': ' + s;
      sel.appendChild(o);
    });
    sel.disabled = META.trials < 2;
    sel.addEventListener('change', () => { switchTrial(Number(sel.value)); sel.blur(); });
    $('scrub').max = String(END);
    $('scrub').step = String(1 / META.tick_hz);
    $('scrub').addEventListener('input', (e) => { setPlaying(false); seek(Number(e.target.value)); });
    $('scrub').addEventListener('change', writeHash);
    $('speed').value = String(P.speed);
    $('speed').addEventListener('change', (e) => { setSpeed(Number(e.target.value)); e.target.blur(); });
    const click = (id, f) => $(id).addEventListener('click', (e) => { f(); e.currentTarget.blur(); });
    click('play', () => setPlaying(!P.playing));
    click('prev', () => stepCycle(-1));
    click('next', () => stepCycle(1));
    let dragging = false;
    const fromEvent = (e) => {
      const box = dqSvg.getBoundingClientRect();
      const x = ((e.clientX - box.left) / box.width) * D.w;
      return ((x - D.l) / (D.w - D.l - D.r)) * END;
    };
    dqSvg.addEventListener('pointerdown', (e) => { dragging = true; setPlaying(false); seek(fromEvent(e)); dqSvg.setPointerCapture(e.pointerId); });
    dqSvg.addEventListener('pointermove', (e) => { if (dragging) seek(fromEvent(e)); });
    dqSvg.addEventListener('pointerup', () => { dragging = false; writeHash(); });
    document.addEventListener('keydown', (e) => {
      if (e.target.tagName === 'SELECT' || e.ctrlKey || e.metaKey || e.altKey) return;
      const keys = {
        ' ': () => setPlaying(!P.playing),
        ArrowLeft: () => (e.shiftKey ? stepRow(-1) : stepCycle(-1)),
        ArrowRight: () => (e.shiftKey ? stepRow(1) : stepCycle(1)),
        ArrowUp: () => setSpeed(SPEEDS[Math.min(SPEEDS.length - 1, SPEEDS.indexOf(P.speed) + 1)]),
        ArrowDown: () => setSpeed(SPEEDS[Math.max(0, SPEEDS.indexOf(P.speed) - 1)]),
        Home: () => { seek(0); writeHash(); },
        End: () => { seek(END); writeHash(); },
        '[': () => switchTrial(P.trial - 1),
        ']': () => switchTrial(P.trial + 1),
      };
      const f = keys[e.key];
      if (f) { e.preventDefault(); f(); }
    });
    window.addEventListener('hashchange', () => { try { readHash(); } catch (e) { fail(e); } });
    let resize = 0;
    window.addEventListener('resize', () => {
      clearTimeout(resize);
      resize = setTimeout(() => {
        drawArena();
        if (P.d) { buildTrial(P.d); drawDq(P.d); P.cycle = -1; P.shown = -1; render(); }
      }, 100);
    });
    drawArena();
    legend();
  }

  try {
    setup();
    readHash();
  } catch (e) {
    fail(e);
  }
})();
