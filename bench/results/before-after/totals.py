import sys, time, numpy as np, gridnav
from gridnav import Planner
from gridnav.io import load_map
name = sys.argv[1]; nb = int(sys.argv[2])
g = load_map(f"/work/shared/data/movingai/{name}.map")
sc = gridnav.load_scenarios(f"/work/shared/data/movingai/{name}.map.scen")[::20]
p = Planner(g, neighborhood=nb, heuristic="manhattan" if nb == 4 else "octile")
for s in sc[:5]: p.plan(s.start, s.goal)
best = 1e9
for rep in range(5):
    a = time.perf_counter()
    for s in sc: p.plan(s.start, s.goal)
    best = min(best, time.perf_counter() - a)
print(f"{name} {nb}: {len(sc)} queries, best total {best*1e3:.1f} ms")
