// PathFinding.js's jump point search on the queries bench/jps.py writes; prints one JSON record.
//
//   node pathfinding_bench.js queries.json
//
// Semantics: 8 neighbours, diagonal moves only when both side cells are free
// (DiagonalMovement.OnlyWhenNoObstacles, its JPFMoveDiagonallyIfNoObstacles finder), octile
// heuristic (its default, Manhattan, overestimates diagonals). findPath marks the grid's nodes, so
// every run gets a fresh grid.clone(): the clone is timed on its own (`clone_ms`), not in the search
// time. Each query runs once untimed first (V8 compiles the hot code); a query under
// `repeat_below_ms` is then timed `repeats` times and the fastest run counts, as in bench/jps.py.
"use strict";

const fs = require("fs");
const PF = require("pathfinding");

const SQRT2 = Math.sqrt(2);

function pathLength(path) {
  let orthogonal = 0;
  let diagonal = 0;
  for (let i = 1; i < path.length; i++) {
    const dx = Math.abs(path[i][0] - path[i - 1][0]);
    const dy = Math.abs(path[i][1] - path[i - 1][1]);
    if (dx > 1 || dy > 1 || dx + dy === 0) throw new Error("not a chain of king moves");
    if (dx && dy) diagonal++;
    else orthogonal++;
  }
  return orthogonal + diagonal * SQRT2; // gridnav.geometry.king_length
}

function counts(grid) {
  let opened = 0;
  let closed = 0;
  for (const row of grid.nodes) {
    for (const node of row) {
      if (node.opened) opened++;
      if (node.closed) closed++;
    }
  }
  return { opened, closed };
}

function nowMs() {
  return Number(process.hrtime.bigint()) / 1e6;
}

function main() {
  const input = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
  const out = { node: process.version, pathfinding: require("pathfinding/package.json").version, maps: [] };
  for (const map of input.maps) {
    const matrix = map.rows.map((line) => Array.from(line, (ch) => (ch === "#" ? 1 : 0)));
    const grid = new PF.Grid(matrix[0].length, matrix.length, matrix);
    const finder = new PF.JumpPointFinder({
      diagonalMovement: PF.DiagonalMovement.OnlyWhenNoObstacles,
      heuristic: PF.Heuristic.octile,
    });
    const run = ([sr, sc, gr, gc]) => {
      const fresh = grid.clone();
      const began = nowMs();
      const path = finder.findPath(sc, sr, gc, gr, fresh); // PathFinding.js takes (x, y) = (col, row)
      return { ms: nowMs() - began, path, fresh };
    };
    for (const q of map.queries) run(q); // warm-up
    const queries = [];
    for (const q of map.queries) {
      let best = Infinity;
      let last = null;
      for (let attempt = 0; attempt < input.repeats; attempt++) {
        last = run(q);
        best = Math.min(best, last.ms);
        if (best > input.repeat_below_ms) break;
      }
      const c = counts(last.fresh);
      queries.push({
        ms: best,
        path: last.path.map(([x, y]) => [y, x]), // (row, col), for bench/jps.py's move-by-move check
        length: last.path.length ? pathLength(last.path) : null,
        expanded: c.closed,
        visited: c.opened,
      });
    }
    const cloneTimes = [];
    for (let i = 0; i < 5; i++) {
      const began = nowMs();
      grid.clone();
      cloneTimes.push(nowMs() - began);
    }
    cloneTimes.sort((a, b) => a - b);
    out.maps.push({ map: map.name, queries, clone_ms: cloneTimes[2] });
  }
  process.stdout.write(JSON.stringify(out) + "\n");
}

main();
