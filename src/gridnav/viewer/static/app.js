// The viewer page: edit a map, choose what the registry offers, run plans and play their traces.
import { decodeMap, decodeMask, encodeMap, decodePlan, b64ToBytes, bytesToB64, pathOrientations } from "./wire.js";
import { MapView, Player } from "./render.js";

const $ = (sel, root = document) => root.querySelector(sel);

const viewer = {
  map: null, described: null, camera: { scale: 4, x: 0, y: 0 }, panels: [], tool: "wall",
  start: null, goal: null, embedded: null, playing: false, stats: { frames: 0, ms: 0, fps: 0 },
  ready: false, runs: 0,
};
window.gridnavViewer = viewer;  // for the page's tests and for curious users at the console

function say(text, ok = false) {
  const box = $("#message");
  box.textContent = text;
  box.className = ok ? "ok" : "";
}

// --------------------------------------------------------------------- panels
class Panel {
  constructor(root, config) {
    this.root = root;
    this.config = config;     // the options section of this configuration (null on the static page)
    this.view = new MapView($(".stage", root), viewer.camera);
    this.player = null;
    this.header = null;
    this.values = {};
  }

  setMap(map) {
    this.view.setMap(map);
    this.player = null;
    this.header = null;
    this.showMetrics();
  }

  showMetrics() {
    const table = $(".metrics", this.root);
    const h = this.header;
    if (!h) { table.innerHTML = ""; return; }
    const r = h.result;
    const o = h.options;
    const num = (v, d = 6) => (v === null || v === undefined ? "-" : Number(v).toPrecision(d).replace(/\.?0+$/, ""));
    const rows = [
      ["configuration", `${o.algorithm}, ${h.effective_heuristic}, ${o.neighborhood} neighbours, corners ${o.corner_cutting}` +
        (o.weight !== 1 ? `, weight ${o.weight}` : "")],
      ["status", r.status], ["length", num(r.length), r.length], ["cost", num(r.cost), r.cost],
      ["expanded", r.expanded, r.expanded], ["visited", r.visited, r.visited],
      ["path nodes", r.path_nodes, r.path_nodes], ["turns", r.turns, r.turns],
      ["time", `${(r.time_s * 1e3).toFixed(3)} ms (${r.backend})`, r.time_s],
      ...(r.setup_s > 0 ? [["setup", `${(r.setup_s * 1e3).toFixed(3)} ms (once per process: ${h.setup_detail})`, r.setup_s]] : []),
      ["trace", `${h.events} events` + (this.player ? `, ${this.player.expanded} of ${h.expansions ?? 0} expansions shown` : ""),
        this.player ? this.player.expanded : 0],
    ];
    const m = viewer.map;
    if (m && m.resolution) {
      if (r.length !== null) rows.splice(3, 0, ["length (m)", num(r.length * m.resolution), r.length * m.resolution]);
      const xy = (cell) => worldOf(m, cell).map((v) => v.toFixed(3)).join(", ");
      rows.splice(1, 0, ["start (m)", xy(h.start)], ["goal (m)", xy(h.goal)],
                  ["robot radius", h.robot_radius_m === null ? "none (a point)" : `${h.robot_radius_m} m`]);
    }
    table.innerHTML = "";
    for (const [k, v, raw] of rows) {
      const tr = table.insertRow();
      tr.insertCell().textContent = k;
      const td = tr.insertCell();
      td.textContent = String(v);
      td.dataset.metric = k.replace(/[^a-z]+/g, "-").replace(/-$/, "");
      if (raw !== undefined && raw !== null) td.dataset.value = String(raw);
    }
  }

  showPlan(header, columns) {
    this.header = header;
    const m = viewer.map;
    this.view.inflated = header.inflated ? decodeMask(header.inflated, m.rows * m.cols) : null;
    this.view.drawMap();
    this.view.path = null;
    this.player = header.events ? new Player(this.view, columns, header.events) : null;
    this.showMetrics();
  }

  showPath() {
    if (this.header && this.header.result.path.length) this.view.path = this.header.result.path;
    this.view.drawOverlay();
  }
}

// ------------------------------------------------------------------- options
function optionValue(option, text) {
  if (option.choices) {
    const found = option.choices.find((c) => String(c) === text);
    return found === undefined ? text : found;
  }
  if (text === "") return null;
  return option.kind === "int" ? parseInt(text, 10) : parseFloat(text);
}

function buildConfig(section, described, preset) {
  const fields = $(".fields", section);
  fields.innerHTML = "";
  for (const option of described.options) {
    const row = document.createElement("div");
    row.className = "field";
    row.dataset.option = option.name;
    const label = document.createElement("label");
    label.textContent = option.name.replace(/_/g, " ");
    label.title = option.help;
    let input;
    if (option.choices) {
      input = document.createElement("select");
      for (const c of option.choices) input.add(new Option(String(c), String(c)));
    } else {
      input = document.createElement("input");
      input.type = "number";
      if (option.minimum !== null) input.min = option.minimum;
      input.step = option.kind === "int" ? "1" : "any";
      input.placeholder = option.default === null ? "no limit" : "";
    }
    input.name = option.name;
    input.title = option.help;
    const initial = option.name in preset ? preset[option.name] : option.default;
    input.value = initial === null ? "" : String(initial);
    input.addEventListener("change", () => refreshConfig(section));
    label.htmlFor = input.id = `${section.id}-${option.name}`;
    row.append(label, input);
    fields.append(row);
  }
  refreshConfig(section);
}

// What the chosen algorithm supports, from its declared capabilities: other values are not offered.
function refreshConfig(section) {
  const described = viewer.described;
  const get = (name) => $(`[name=${name}]`, section);
  const algorithms = described.algorithms;
  const hasCosts = !!(viewer.map && viewer.map.cost);
  for (const opt of get("algorithm").options) {
    const spec = algorithms[opt.value];
    opt.disabled = hasCosts && !spec.cell_costs;
    opt.title = opt.disabled ? `${opt.value} plans on uniform-cost grids only, and this map has cell costs` : spec.summary;
  }
  const notes = [];
  const chosen = get("algorithm");
  if (chosen.selectedOptions[0] && chosen.selectedOptions[0].disabled) {
    const was = chosen.value;
    chosen.value = [...chosen.options].find((o) => !o.disabled).value;
    notes.push(`${was} plans on uniform-cost grids only, and this map has cell costs: switched to ${chosen.value}.`);
  }
  const spec = algorithms[chosen.value];
  notes.push(spec.summary + ".");
  if (spec.notes) notes.push(spec.notes + ".");
  for (const [name, allowed] of [["neighborhood", spec.neighborhoods], ["corner_cutting", spec.corner_rules]]) {
    const select = get(name);
    let moved = false;
    for (const opt of select.options) {
      opt.disabled = !allowed.map(String).includes(opt.value);
      opt.title = opt.disabled ? `${get("algorithm").value} supports ${allowed.join(", ")} only` : "";
      if (opt.disabled && opt.selected) moved = true;
    }
    if (moved) {
      select.value = String(allowed[0]);
      notes.push(`${get("algorithm").value} supports ${name.replace("_", " ")} ${allowed.join(", ")} only: set to ${allowed[0]}.`);
    }
  }
  // An option of a family the algorithm does not read is not sent (the library would refuse it).
  const ignored = {};
  for (const option of described.options) {
    if (option.family !== "search") ignored[option.name] = !spec.reads.includes(option.family);
  }
  for (const [name, off] of Object.entries(ignored)) {
    get(name).disabled = off;
    get(name).closest(".field").classList.toggle("ignored", off);
    const option = described.options.find((o) => o.name === name);
    const changed = get(name).value !== (option.default === null ? "" : String(option.default));
    if (off && (changed || ["heuristic", "weight"].includes(name))) notes.push(`${get("algorithm").value} does not use ${name}.`);
  }
  if (spec.uses_heuristic) {
    const h = described.heuristics[get("heuristic").value];
    const n = get("neighborhood").value;
    if (h && !h.admissible[n]) notes.push(`${get("heuristic").value} is not admissible with ${n} neighbours: the path may be longer than the shortest.`);
  }
  $(".notes", section).textContent = notes.join(" ");
}

function readConfig(section) {
  const values = {};
  for (const option of viewer.described.options) {
    const input = $(`[name=${option.name}]`, section);
    if (input.disabled) continue;  // an option the algorithm ignores keeps its default
    values[option.name] = optionValue(option, input.value);
  }
  return values;
}

// ---------------------------------------------------------------------- map
function fitCamera() {
  const stage = viewer.panels[0].view.stage.getBoundingClientRect();
  const m = viewer.map;
  const scale = Math.max(0.05, Math.min(stage.width / m.cols, stage.height / m.rows, 32));
  Object.assign(viewer.camera, { scale, x: (stage.width - m.cols * scale) / 2, y: (stage.height - m.rows * scale) / 2 });
}

function nearestFree(map, [row, col]) {
  let best = null, bestD = Infinity;
  for (let r = 0; r < map.rows; r++) {
    for (let c = 0; c < map.cols; c++) {
      if (map.blocked[r * map.cols + c]) continue;
      const d = (r - row) ** 2 + (c - col) ** 2;
      if (d < bestD) { bestD = d; best = [r, c]; }
    }
  }
  return best;
}

function setMap(map) {
  viewer.map = map;
  const free = (cell) => cell && !map.blocked[cell[0] * map.cols + cell[1]];
  // A map opened without a start or goal gets them on free cells (the hint says to drag them): the free
  // cells nearest a quarter and three quarters of the way across its middle row.
  viewer.start = map.start && free(map.start) ? map.start : nearestFree(map, [map.rows / 2, map.cols / 4]);
  viewer.goal = map.goal && free(map.goal) ? map.goal : nearestFree(map, [map.rows / 2, (3 * map.cols) / 4]);
  if (viewer.goal && viewer.start && viewer.goal[0] === viewer.start[0] && viewer.goal[1] === viewer.start[1]) viewer.goal = null;
  $("#map-name").textContent = `${map.name ?? "untitled"}: ${map.rows} x ${map.cols}` +
    (map.resolution ? `, ${map.resolution} m/cell` : "") + (map.cost ? ", cell costs" : "");
  $("#robot-row").hidden = !map.resolution;
  fitCamera();
  for (const p of viewer.panels) { p.setMap(map); p.view.ends = endsOf(); p.view.place(); }
  for (const p of viewer.panels) if (p.config && viewer.described) refreshConfig(p.config);
}

// The centre of a cell in map metres (Grid.cell_to_world: y grows up, towards row 0).
// A cell's centre in metres, rounded as gridnav.robot.postprocess.path_to_world rounds it (to the
// decimals of the origin and of half a cell, at most 9), so -1.975 is -1.975 and not -1.9749999999999996.
function worldOf(m, cell) {
  const [ox, oy] = m.origin ?? [0, 0];
  const d = worldDecimals(ox, oy, m.resolution);
  return [roundHalfEven(ox + (cell[1] + 0.5) * m.resolution, d), roundHalfEven(oy + (m.rows - cell[0] - 0.5) * m.resolution, d)];
}

// Decimals of a number written as its shortest round-trip text (String in JavaScript, repr in Python).
function decimalsOf(v) {
  const match = String(Math.abs(v)).match(/^\d+(?:\.(\d+))?(?:e([+-]\d+))?$/);
  return match ? (match[1] ?? "").replace(/0+$/, "").length - Number(match[2] ?? 0) : 0;
}

function worldDecimals(ox, oy, resolution) {
  return Math.min(9, Math.max(0, ...[ox, oy, resolution / 2].map(decimalsOf)));
}

// NumPy's round: scale, round half to even, scale back.
function roundHalfEven(v, d) {
  const p = 10 ** d;
  const y = v * p;
  const f = Math.floor(y);
  const r = y - f === 0.5 ? (f % 2 === 0 ? f : f + 1) : Math.round(y);
  return r / p;
}

function endsOf() { return { start: viewer.start, goal: viewer.goal }; }

// What the page says when the viewer was started without a map.
const NO_MAP = "no map was opened: draw walls on this empty map and press Run, or open a map file";

function emptyMap(rows, cols) {
  return { rows, cols, blocked: new Uint8Array(rows * cols), cost: null, resolution: null, origin: null,
           name: "untitled", start: [Math.floor(rows / 2), Math.floor(cols / 4)],
           goal: [Math.floor(rows / 2), Math.floor((3 * cols) / 4)], preset: {} };
}

function redrawAll() {
  for (const p of viewer.panels) {
    p.view.ends = endsOf();
    p.view.place();
  }
}

// A map edit clears the shown searches: they describe the map as it was.
function mapEdited() {
  for (const p of viewer.panels) {
    p.player = null; p.header = null; p.view.path = null; p.view.inflated = null; p.view.drawMap(); p.showMetrics();
    if (p.config && viewer.described) refreshConfig(p.config);  // painted costs rule out uniform-cost algorithms
  }
  viewer.playing = false;
}

// ---------------------------------------------------------------------- run
async function run() {
  if (!viewer.start || !viewer.goal) { say("set a start and a goal first (Start and Goal tools)"); return; }
  const mapRecord = encodeMap(viewer.map);
  const active = viewer.panels.filter((p) => !p.root.hidden);
  say("planning...", true);
  try {
    const answers = await Promise.all(active.map(async (panel) => {
      const body = { map: mapRecord, start: viewer.start, goal: viewer.goal, options: readConfig(panel.config), trace: true };
      const radius = $("#robot-radius").value;
      if (viewer.map.resolution && radius !== "") body.robot_radius_m = parseFloat(radius);
      const response = await fetch("api/plan", { method: "POST", headers: { "Content-Type": "application/json" },
                                                  body: JSON.stringify(body) });
      if (!response.ok) {
        let reason = `${response.status} ${response.statusText}`;
        try { reason = (await response.json()).error; } catch (e) { /* not JSON */ }
        throw new Error(reason);
      }
      return decodePlan(await response.arrayBuffer());
    }));
    active.forEach((panel, k) => panel.showPlan(answers[k].header, answers[k].columns));
    const notes = answers.flatMap((a) => a.header.notes);
    say(notes.length ? notes.join(" ") : answers.map((a) => a.header.result.status).join(" / "), !notes.length);
    viewer.runs++;
    startPlayback($("#animate").checked);
  } catch (err) {
    say(err.message);
  }
}

// ----------------------------------------------------------------- playback
function speed() {
  // The slider is logarithmic: 1 to 100,000 expansions per frame.
  return Math.max(1, Math.round(10 ** ($("#speed").value / 20)));
}

function startPlayback(animate) {
  viewer.stats = { frames: 0, ms: 0, fps: 0 };
  if (!animate) { finishAll(); return; }
  play();
}

function finishAll() {
  viewer.playing = false;
  for (const p of viewer.panels) {
    if (p.player) { p.player.finish(); p.view.flush(); }
    p.showPath();
    p.showMetrics();
  }
  // The static page asked to press Play; once the search is shown to its end, it says so instead.
  if (viewer.embedded) say(`${viewer.embedded.status}: ${viewer.embedded.algorithm}; the search is shown to its end`, true);
}

function play() {
  if (viewer.playing) return;
  viewer.playing = true;
  let previous = null;
  const frame = (now) => {
    if (!viewer.playing) return;
    if (previous !== null) {
      viewer.stats.frames++;
      viewer.stats.ms += now - previous;
      viewer.stats.fps = (1000 * viewer.stats.frames) / viewer.stats.ms;
    }
    previous = now;
    const n = speed();
    let busy = false;
    const began = performance.now();
    for (const p of viewer.panels) {
      if (!p.player || p.root.hidden) continue;
      if (!p.player.done) { p.player.advance(n); p.view.flush(); p.showMetrics(); }
      if (p.player.done) p.showPath(); else busy = true;
    }
    viewer.stats.work_ms = (viewer.stats.work_ms ?? 0) + performance.now() - began;
    if (busy) requestAnimationFrame(frame); else { viewer.playing = false; finishAll(); }
  };
  requestAnimationFrame(frame);
}

function step() {
  viewer.playing = false;
  for (const p of viewer.panels) {
    if (!p.player || p.root.hidden || p.player.done) continue;
    p.player.advance(1);
    p.view.flush();
    if (p.player.done) p.showPath();
    p.showMetrics();
  }
}

// ------------------------------------------------------------------ editing
function paint(cell, tool) {
  const m = viewer.map;
  const radius = parseInt($("#brush").value, 10) - 1;
  const costValue = Math.max(1, parseFloat($("#cost-value").value) || 1);
  let changed = false;
  for (let r = cell[0] - radius; r <= cell[0] + radius; r++) {
    for (let c = cell[1] - radius; c <= cell[1] + radius; c++) {
      if (r < 0 || c < 0 || r >= m.rows || c >= m.cols) continue;
      if ((r - cell[0]) ** 2 + (c - cell[1]) ** 2 > radius * radius + radius) continue;
      const i = r * m.cols + c;
      const isEnd = (e) => e && e[0] === r && e[1] === c;
      if (tool === "wall") {
        if (isEnd(viewer.start) || isEnd(viewer.goal) || m.blocked[i]) continue;
        m.blocked[i] = 1;
      } else if (tool === "erase") {
        if (!m.blocked[i] && (!m.cost || m.cost[i] === 1)) continue;
        m.blocked[i] = 0;
        if (m.cost) m.cost[i] = 1;
      } else if (tool === "cost") {
        if (!m.cost) { m.cost = new Float32Array(m.rows * m.cols).fill(1); }
        if (m.cost[i] === costValue && !m.blocked[i]) continue;
        m.cost[i] = costValue;
        m.blocked[i] = 0;
      }
      changed = true;
      for (const p of viewer.panels) p.view.paintCell(i);
    }
  }
  if (changed) for (const p of viewer.panels) p.view.flush();
  return changed;
}

function line(a, b) {
  // Bresenham from a to b: a fast drag still paints a connected stroke.
  const cells = [];
  let [r0, c0] = a;
  const [r1, c1] = b;
  const dr = Math.abs(r1 - r0), dc = Math.abs(c1 - c0), sr = r0 < r1 ? 1 : -1, sc = c0 < c1 ? 1 : -1;
  let err = dc - dr;
  for (;;) {
    cells.push([r0, c0]);
    if (r0 === r1 && c0 === c1) break;
    const e2 = 2 * err;
    if (e2 > -dr) { err -= dr; c0 += sc; }
    if (e2 < dc) { err += dc; r0 += sr; }
  }
  return cells;
}

function near(view, cell, clientX, clientY) {
  if (!cell) return false;
  const box = view.stage.getBoundingClientRect();
  const [px, py] = view.toScreen(cell[0], cell[1]);
  return Math.hypot(clientX - box.left - px, clientY - box.top - py) <= Math.max(8, viewer.camera.scale * 0.6);
}

function attachMouse(panel) {
  const stage = panel.view.stage;
  let drag = null;   // {kind: "start"|"goal"|"paint"|"pan", last}
  stage.addEventListener("contextmenu", (e) => e.preventDefault());
  stage.addEventListener("mousedown", (e) => {
    if (viewer.embedded) {
      if (e.button !== 0) drag = { kind: "pan", x: e.clientX, y: e.clientY };
      return;
    }
    const cell = panel.view.toCell(e.clientX, e.clientY);
    if (e.button !== 0 || e.shiftKey) { drag = { kind: "pan", x: e.clientX, y: e.clientY }; return; }
    if (!cell) return;
    const free = !viewer.map.blocked[cell[0] * viewer.map.cols + cell[1]];
    if (near(panel.view, viewer.start, e.clientX, e.clientY)) drag = { kind: "start" };
    else if (near(panel.view, viewer.goal, e.clientX, e.clientY)) drag = { kind: "goal" };
    else if (viewer.tool === "start" || viewer.tool === "goal") {
      if (!free) { say(`${viewer.tool} must be on a free cell; (${cell}) is blocked`); return; }
      viewer[viewer.tool] = cell;
      mapEdited();
      redrawAll();
      drag = { kind: viewer.tool };
    } else {
      drag = { kind: "paint", last: cell, changed: false };
      if (paint(cell, viewer.tool)) { drag.changed = true; mapEdited(); }
    }
    e.preventDefault();
  });
  window.addEventListener("mousemove", (e) => {
    if (panel.root.hidden) return;
    const cell = panel.view.toCell(e.clientX, e.clientY);
    if (!drag) {
      if (stage.contains(e.target)) hover(panel, cell);  // every panel listens; the one under the mouse answers
      return;
    }
    if (drag.kind === "pan") {
      viewer.camera.x += e.clientX - drag.x;
      viewer.camera.y += e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      for (const p of viewer.panels) p.view.place();
    } else if (!cell) {
      return;
    } else if (drag.kind === "paint") {
      let changed = false;
      for (const c of line(drag.last, cell)) changed = paint(c, viewer.tool) || changed;
      if (changed && !drag.changed) { drag.changed = true; mapEdited(); }
      drag.last = cell;
    } else if (!viewer.map.blocked[cell[0] * viewer.map.cols + cell[1]]) {
      const old = viewer[drag.kind];
      if (!old || old[0] !== cell[0] || old[1] !== cell[1]) {
        viewer[drag.kind] = cell;
        drag.moved = true;
        if (!drag.cleared) { drag.cleared = true; mapEdited(); }
        redrawAll();
      }
    }
  });
  window.addEventListener("mouseup", () => {
    if (!drag) return;
    const edited = drag.kind === "paint" ? drag.changed : drag.kind !== "pan";
    drag = null;
    if (edited && $("#auto").checked && viewer.start && viewer.goal) run();
  });
  stage.addEventListener("wheel", (e) => {
    e.preventDefault();
    const box = stage.getBoundingClientRect();
    const mx = e.clientX - box.left, my = e.clientY - box.top;
    const factor = Math.exp(-e.deltaY * 0.0015);
    const cam = viewer.camera;
    const scale = Math.max(0.05, Math.min(64, cam.scale * factor));
    cam.x = mx - ((mx - cam.x) * scale) / cam.scale;
    cam.y = my - ((my - cam.y) * scale) / cam.scale;
    cam.scale = scale;
    for (const p of viewer.panels) p.view.place();
  }, { passive: false });
}

function hover(panel, cell) {
  for (const p of viewer.panels) { p.view.hover = cell; p.view.drawOverlay(); }
  if (!cell || !viewer.map) return;
  const m = viewer.map;
  const i = cell[0] * m.cols + cell[1];
  const parts = [`cell (${cell[0]}, ${cell[1]})`];
  if (m.resolution) {
    const [x, y] = worldOf(m, cell);
    parts.push(`x ${x.toFixed(3)} m, y ${y.toFixed(3)} m`);
  }
  const inflated = viewer.panels.some((p) => p.view.inflated && p.view.inflated[i]);
  parts.push(m.blocked[i] ? (m.unknown && m.unknown[i] ? "unknown (planned as blocked)" : "blocked") : inflated ? "inside the robot's radius of a wall" : m.cost ? `cost ${m.cost[i]}` : "free");
  for (const p of viewer.panels) {
    if (!p.player || p.root.hidden) continue;
    const v = p.player.valuesAt(i);
    if (v) parts.push(`${p.root.id === "panel-b" ? "B" : "A"}: ${v.closed ? "closed" : "open"} g ${v.g.toFixed(3)} h ${v.h.toFixed(3)} f ${v.f.toFixed(3)}`);
  }
  $("#hover-info").textContent = parts.join("; ");
}

// -------------------------------------------------------------------- saving
function download(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function mapText(m) {
  const lines = [`type octile`, `height ${m.rows}`, `width ${m.cols}`, `map`];
  for (let r = 0; r < m.rows; r++) {
    let row = "";
    for (let c = 0; c < m.cols; c++) row += m.blocked[r * m.cols + c] ? "@" : ".";
    lines.push(row);
  }
  return lines.join("\n") + "\n";
}

function mapPng(m) {
  const canvas = document.createElement("canvas");
  canvas.width = m.cols;
  canvas.height = m.rows;
  const ctx = canvas.getContext("2d");
  const image = ctx.createImageData(m.cols, m.rows);
  for (let i = 0; i < m.rows * m.cols; i++) {
    const v = m.blocked[i] ? 0 : 255;
    image.data.set([v, v, v, 255], i * 4);
  }
  ctx.putImageData(image, 0, 0);
  return new Promise((resolve) => canvas.toBlob(resolve, "image/png"));
}

function shownPlan() {
  const p = viewer.panels.find((q) => q.header && q.header.result.path.length);
  if (!p) { say("run a plan that finds a path first"); return null; }
  return p.header;
}

function pathCsv(h) {
  const m = viewer.map;
  if (m.resolution) return "x,y\n" + h.result.path.map((cell) => worldOf(m, cell).join(",")).join("\n") + "\n";
  return "row,col\n" + h.result.path.map(([r, c]) => `${r},${c}`).join("\n") + "\n";
}

function pathJson(h) {
  const record = { ...h.result, options: h.options, start: h.start, goal: h.goal };
  if (viewer.map.resolution) {
    record.waypoints = h.result.path.map((cell) => worldOf(viewer.map, cell));
    record.length_m = h.result.length === null ? null : h.result.length * viewer.map.resolution;
  }
  return JSON.stringify(record, null, 2) + "\n";
}

// The path as a nav_msgs/Path-shaped YAML document (the layout of gridnav.io.paths.format_path, its heading rule).
function pathYaml(h) {
  const m = viewer.map;
  const lines = ["header:", "  frame_id: map", h.result.path.length ? "poses:" : "poses: []"];
  const points = h.result.path.map((cell) => worldOf(m, cell));
  const number = (v) => (Number.isInteger(v) ? v.toFixed(1) : String(v));
  pathOrientations(points).forEach(([qx, qy, qz, qw], i) => {
    const [x, y] = points[i];
    lines.push("- header:", "    frame_id: map", "  pose:", "    position:", `      x: ${x}`, `      y: ${y}`, "      z: 0.0",
               "    orientation:", `      x: ${number(qx)}`, `      y: ${number(qy)}`, `      z: ${number(qz)}`,
               `      w: ${number(qw)}`);
  });
  lines.push(`status: ${h.result.status}`, `length_m: ${h.result.length === null ? "null" : h.result.length * m.resolution}`);
  return lines.join("\n") + "\n";
}

viewer.exports = { mapText, mapPng, pathCsv, pathJson, pathYaml };

function attachSaving() {
  const base = () => (viewer.map.name ?? "map").replace(/\.[^.]*$/, "");
  $("#save-map").onclick = () => download(`${base()}.map`, new Blob([mapText(viewer.map)], { type: "text/plain" }));
  $("#save-png").onclick = async () => download(`${base()}.png`, await mapPng(viewer.map));
  $("#save-json").onclick = () => {
    const h = shownPlan();
    if (h) download(`${base()}-path.json`, new Blob([pathJson(h)], { type: "application/json" }));
  };
  $("#save-csv").onclick = () => {
    const h = shownPlan();
    if (h) download(`${base()}-path.csv`, new Blob([pathCsv(h)], { type: "text/csv" }));
  };
  $("#save-yaml").onclick = () => {
    const h = shownPlan();
    if (!h) return;
    if (!viewer.map.resolution) { say("a nav_msgs/Path is in metres: this map has no resolution"); return; }
    download(`${base()}-path.yaml`, new Blob([pathYaml(h)], { type: "application/yaml" }));
  };
}

// --------------------------------------------------------------------- start
// The map opened from the command line, or null when none was (the server answers 204, no content).
async function loadServerMap() {
  const response = await fetch("api/map");
  if (response.status === 204) return null;
  if (!response.ok) throw new Error((await response.json()).error);
  return decodeMap(await response.json());
}

// One map file as the raw body; several (a map_server .yaml and its image) as base64 in JSON.
async function upload(files) {
  let response;
  if (files.length === 1) {
    response = await fetch(`api/map?name=${encodeURIComponent(files[0].name)}`, { method: "POST", body: files[0] });
  } else {
    const parts = await Promise.all([...files].map(async (f) => ({ name: f.name, data: bytesToB64(new Uint8Array(await f.arrayBuffer())) })));
    response = await fetch("api/map/files", { method: "POST", headers: { "Content-Type": "application/json" },
                                              body: JSON.stringify({ files: parts }) });
  }
  const answer = await response.json();
  if (!response.ok) { say(answer.error); return; }
  setMap(decodeMap(answer));
  say(`opened ${viewer.map.name}: ${viewer.map.rows} x ${viewer.map.cols}; set a start and a goal`, true);
}

function attachControls() {
  for (const radio of document.querySelectorAll("[name=tool]")) {
    radio.addEventListener("change", () => { viewer.tool = radio.value; });
  }
  $("#brush").addEventListener("input", () => { $("#brush-size").textContent = $("#brush").value; });
  $("#speed").addEventListener("input", () => { $("#speed-value").textContent = speed(); });
  $("#speed-value").textContent = speed();
  $("#run").onclick = run;
  $("#play").onclick = play;
  $("#pause").onclick = () => { viewer.playing = false; };
  $("#step").onclick = step;
  $("#end").onclick = finishAll;
  $("#compare").addEventListener("change", () => {
    const on = $("#compare").checked;
    $("#config-b").hidden = !on;
    $("#panel-b").hidden = !on;
    fitCamera();
    redrawAll();
  });
  $("#upload").addEventListener("change", () => {
    const files = [...$("#upload").files];
    $("#upload").value = "";  // the next choice starts afresh (and the same file may be chosen again)
    if (files.length) upload(files);
  });
  $("#new-map").onclick = () => {
    const rows = parseInt($("#new-rows").value, 10), cols = parseInt($("#new-cols").value, 10);
    if (!(rows > 0 && cols > 0 && rows * cols <= 4096 * 4096)) { say("a new map needs rows and cols >= 1, at most 4096 x 4096 cells"); return; }
    setMap(emptyMap(rows, cols));
  };
  window.addEventListener("resize", () => redrawAll());
  window.addEventListener("keydown", (e) => {
    if (e.target.closest && e.target.closest("input, select, textarea, button")) return;
    if (e.key === " ") { e.preventDefault(); if (viewer.playing) viewer.playing = false; else play(); }
    else if (e.key === "s" || e.key === "ArrowRight") step();
    else if (e.key === "e" || e.key === "End") finishAll();
  });
  attachSaving();
}

async function main() {
  const panelA = new Panel($("#panel-a"), $("#config-a"));
  const panelB = new Panel($("#panel-b"), $("#config-b"));
  viewer.panels = [panelA, panelB];
  for (const p of viewer.panels) attachMouse(p);
  attachControls();
  const embedded = document.getElementById("gridnav-embedded");
  if (embedded) {
    // The static page: the map and one plan inside the file, no server.
    viewer.embedded = JSON.parse(embedded.textContent);
    for (const el of document.querySelectorAll(".server-only")) el.hidden = true;
    const map = decodeMap(viewer.embedded.map);
    const bytes = b64ToBytes(viewer.embedded.plan);
    const { header, columns } = decodePlan(bytes.buffer);
    map.start = header.start;
    map.goal = header.goal;
    setMap(map);
    panelA.showPlan(header, columns);
    Object.assign(viewer.embedded, { status: header.result.status, algorithm: header.options.algorithm });
    say(`${header.result.status}: ${header.options.algorithm}; press Play`, true);
  } else {
    try {
      viewer.described = await (await fetch("api/options")).json();
      const served = await loadServerMap();
      const map = served ?? emptyMap(64, 64);
      buildConfig($("#config-a"), viewer.described, map.preset);
      buildConfig($("#config-b"), viewer.described, {});
      setMap(map);
      if (map.robotRadius !== null && map.resolution) $("#robot-radius").value = String(map.robotRadius);
      if (!served) say(NO_MAP, true);
    } catch (err) {
      say(`could not reach the gridnav server: ${err.message}`);
      return;
    }
  }
  viewer.ready = true;
  document.body.dataset.ready = "1";
}

main();
