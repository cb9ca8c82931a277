"""The viewer's web application: one page, its scripts, and a small JSON/binary API.

Routes (all answers to bad requests are a 4xx with ``{"error": "one line"}``):

``GET /``                 the page;
``GET /static/...``       its JavaScript modules and style sheet (from the package only);
``GET /api/options``      what the registry and :data:`gridnav.options.OPTIONS` declare;
``GET /api/map``          the map opened from the command line; 204 (no content) when none was
                          (the page then starts on an empty map and says so);
``POST /api/map?name=F``  a map file uploaded as the raw body; ``F`` gives only its format (its
                          suffix): the bytes are parsed from a temporary file, no path from the
                          page is ever opened;
``POST /api/map/files``   JSON ``{"files": [{"name": ..., "data": base64}, ...]}``: a map_server
                          ``.yaml`` with the image it names (by a bare file name), or one map;
``POST /api/plan``        JSON ``{"map": grid, "start": [r, c], "goal": [r, c], "options": {...},
                          "trace": true, "robot_radius_m": r}``; answers a binary plan message
                          (:mod:`gridnav.viewer.wire`). With a robot radius (maps with a
                          resolution) the plan is the robot layer's (:class:`gridnav.WorldPlanner`:
                          on :func:`gridnav.inflate` of the map, an any-angle path's segments
                          keeping the radius from every blocked centre) and the answer carries
                          the cells the inflation blocked.
"""

from __future__ import annotations

import json
import math
import tempfile
import time
import warnings
from collections import OrderedDict
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import GridnavError, InvalidRequestError
from ..grid import Grid
from . import wire

__all__ = ["Limits", "create_app", "describe_options", "UPLOAD_SUFFIXES"]

# Formats a page may upload: each is parsed from its bytes alone. A map_server .yaml names an
# image file beside it, which an upload cannot carry (and a path from the page is never opened).
UPLOAD_SUFFIXES = (".map", ".txt", ".ascii", ".png", ".pgm", ".bmp", ".gif", ".jpg", ".jpeg", ".tif", ".tiff")


@dataclass(frozen=True)
class Limits:
    """Size limits of what the server accepts and sends."""

    max_cells: int = 4096 * 4096
    max_upload_bytes: int = 64 * 1024 * 1024
    max_request_bytes: int = 96 * 1024 * 1024
    max_trace_events: int = 4_000_000


class RequestError(Exception):
    """A request the server refuses: its HTTP status and a one-line reason."""

    def __init__(self, status: int, reason: str):
        super().__init__(reason)
        self.status = status
        self.reason = reason


def describe_options() -> dict[str, Any]:
    """What the page offers: every option of :data:`gridnav.options.OPTIONS` and every registered algorithm.

    >>> described = describe_options()
    >>> [o["name"] for o in described["options"]][:3]
    ['algorithm', 'heuristic', 'neighborhood']
    >>> described["algorithms"]["dijkstra"]["uses_heuristic"]
    False
    """
    from ..heuristics import ALIASES, HEURISTICS
    from ..options import OPTIONS
    from ..registry import ALGORITHMS

    # The page plans between cells it is clicked on: the algorithms over cells (and grid corners), and the
    # options of the families they read. Planning over poses (a vehicle) is not on the page yet.
    offered = [name for name, s in ALGORITHMS.items() if "cells" in s.spaces]
    families = {"search"} | {family for name in offered for family in ALGORITHMS[name].reads}
    options = []
    for o in OPTIONS.values():
        if o.family not in families:
            continue
        choices = offered if o.name == "algorithm" else list(o.choices()) if o.choices is not None else None
        if o.name == "heuristic" and choices is not None:
            choices = [c for c in choices if c not in ALIASES]  # aliases are the same heuristic
        options.append({"name": o.name, "family": o.family, "default": o.default, "help": o.help,
                        "choices": choices, "kind": o.kind.__name__, "minimum": o.minimum, "unit": o.unit})
    algorithms = {
        name: {"summary": s.summary, "notes": s.notes, "neighborhoods": list(s.neighborhoods),
               "corner_rules": list(s.corner_rules), "cell_costs": s.cell_costs, "reads": list(s.reads),
               "spaces": list(s.spaces), "uses_heuristic": s.uses_heuristic,
               "uses_weight": s.uses_weight, "path_kind": s.path_kind, "optimality": s.optimality,
               "trace": s.trace or s.kernel_trace, "kernel": s.kernel is not None,
               "several_ends": s.several_ends}
        for name, s in ALGORITHMS.items() if name in offered
    }
    heuristics = {name: {"admissible": {str(k): v for k, v in h.admissible.items()},
                         "consistent": {str(k): v for k, v in h.consistent.items()}}
                  for name, h in HEURISTICS.items()}
    return {"options": options, "algorithms": algorithms, "heuristics": heuristics}


def _cell(value: object, name: str) -> tuple[int, int]:
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
        raise InvalidRequestError(f"{name} must be [row, col] of whole numbers, got {value!r}")
    return int(value[0]), int(value[1])


class PlannerCache:
    """The last few planners, by map and options: a page that runs again on the same map reuses
    the planner's prepared map and workspace instead of building them anew."""

    def __init__(self, size: int = 2):
        self.size = size
        self._planners: OrderedDict[tuple, Any] = OrderedDict()

    def get(self, record: dict[str, Any], options: dict[str, Any], limits: Limits, robot_radius_m: float | None = None):
        from ..planner import Planner

        key = (json.dumps([record.get(k) for k in ("shape", "blocked", "cost", "resolution", "origin")]),
               json.dumps(options, sort_keys=True), robot_radius_m)
        planner = self._planners.get(key)
        if planner is None:
            grid = wire.decode_grid(record, max_cells=limits.max_cells)
            if robot_radius_m is not None:  # the robot layer's planner: the inflated grid, segments that keep the radius
                from ..robot import WorldPlanner

                planner = WorldPlanner(grid, robot_radius_m=robot_radius_m, **options).planner
            else:
                planner = Planner(grid, **options)
            self._planners[key] = planner
        self._planners.move_to_end(key)
        while len(self._planners) > self.size:
            self._planners.popitem(last=False)
        return planner


def plan_request(body: dict[str, Any], limits: Limits, cache: PlannerCache | None = None) -> tuple[bytes, float]:
    """Plan the request ``body`` (see the module docstring); the message and the server time in ms."""
    from ..options import OPTIONS

    started = time.perf_counter()
    fields = ("map", "start", "goal", "options", "trace", "robot_radius_m")
    unknown = sorted(set(body) - set(fields))
    if unknown:
        raise InvalidRequestError(f"unknown request field {unknown[0]!r}; use {', '.join(fields)}")
    from ..robot.costmap import check_metres

    # The robot layer's own rule (a 400-digit integer from JSON raised OverflowError from math.isfinite).
    radius = check_metres("robot_radius_m", body.get("robot_radius_m"), allow_none=True)
    record = body.get("map")
    if not isinstance(record, dict):
        raise InvalidRequestError("the map must be a JSON object with 'shape' and 'blocked'")
    start, goal = _cell(body.get("start"), "start"), _cell(body.get("goal"), "goal")
    options = body.get("options", {})
    if not isinstance(options, dict):
        raise InvalidRequestError("options must be a JSON object of option names and values")
    bad = sorted(set(options) - set(OPTIONS))
    if bad:
        raise InvalidRequestError(f"unknown option {bad[0]!r}; valid options: {', '.join(OPTIONS)}")
    trace = body.get("trace", True)
    if not isinstance(trace, bool):
        raise InvalidRequestError(f"trace must be true or false, got {trace!r}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        planner = (cache or PlannerCache(0)).get(record, options, limits, radius)
        grid = planner.grid
        result = planner.plan(start, goal, trace=trace)
    notes = [str(w.message) for w in caught]
    events = 0 if result.trace is None else len(result.trace)
    include = events <= limits.max_trace_events
    if not include:
        notes.append(f"the trace has {events} events, more than the limit of {limits.max_trace_events}; "
                     "it was not sent (plan a smaller query to animate it)")
    o = planner.options
    extra = {"options": o.as_dict(), "effective_heuristic": o.effective_heuristic, "notes": notes,
             "path_kind": planner.spec.path_kind, "start": list(start), "goal": list(goal),
             "cost_bound": planner.spec.cost_bound(o), "robot_radius_m": radius,
             "setup_detail": planner.setup_detail if result.setup_s > 0 else ""}
    if radius is not None:  # the cells the robot's body rules out, for the page to show
        original = wire.decode_grid(record, max_cells=limits.max_cells).blocked
        extra["inflated"] = wire.encode_mask(grid.blocked & ~original)
    extra["server_ms"] = (time.perf_counter() - started) * 1e3
    return wire.encode_plan(result, grid.shape, extra=extra, include_trace=include), extra["server_ms"]


def load_upload(data: bytes, name: str, limits: Limits) -> Grid:
    """Parse uploaded map bytes; ``name`` gives only the format (its suffix)."""
    from ..io import load_map

    suffix = Path(name).suffix.lower()
    if suffix == "" or suffix not in UPLOAD_SUFFIXES:
        if suffix in (".yaml", ".yml"):
            raise RequestError(415, "a map_server .yaml names an image beside it; upload the two files together, "
                                    "or open the .yaml from the command line: gridnav view MAP.yaml")
        raise RequestError(415, f"cannot read a map named {Path(name).name!r}; upload one of "
                                f"{', '.join(UPLOAD_SUFFIXES)}")
    if len(data) > limits.max_upload_bytes:
        raise RequestError(413, f"the upload has {len(data)} bytes, more than the limit of {limits.max_upload_bytes}")
    with tempfile.TemporaryDirectory(prefix="gridnav-upload-") as folder:
        path = Path(folder) / ("upload" + suffix)
        path.write_bytes(data)
        try:
            grid = load_map(path)
        except GridnavError as err:
            raise InvalidRequestError(str(err).replace(str(path), Path(name).name)) from None
    if grid.rows * grid.cols > limits.max_cells:
        raise RequestError(413, f"the map of {grid.rows}x{grid.cols} cells is larger than the limit of "
                                f"{limits.max_cells} cells")
    return grid


def load_upload_files(files: object, limits: Limits) -> tuple[Grid, str]:
    """Parse several uploaded files: a map_server ``.yaml`` and the image it names (or one map file).

    ``files`` is ``[{"name": ..., "data": base64}, ...]``. Names are only names: each file is
    written under its bare name into a fresh temporary folder, and a yaml may name its image by
    a bare name only (no folder, no ``..``), which must be the other file uploaded.
    """
    import base64
    import binascii

    if not isinstance(files, list) or not files or not all(
            isinstance(f, dict) and isinstance(f.get("name"), str) and isinstance(f.get("data"), str) for f in files):
        raise InvalidRequestError('files must be a list of {"name": ..., "data": base64} objects')
    decoded = []
    for f in files:
        try:
            decoded.append((Path(f["name"]).name, base64.b64decode(f["data"], validate=True)))
        except (binascii.Error, ValueError):
            raise InvalidRequestError(f"the data of {Path(f['name']).name!r} is not valid base64") from None
    total = sum(len(d) for _, d in decoded)
    if total > limits.max_upload_bytes:
        raise RequestError(413, f"the upload has {total} bytes, more than the limit of {limits.max_upload_bytes}")
    if len(decoded) == 1:
        return load_upload(decoded[0][1], decoded[0][0], limits), decoded[0][0]
    yamls = [f for f in decoded if Path(f[0]).suffix.lower() in (".yaml", ".yml")]
    if len(decoded) != 2 or len(yamls) != 1:
        raise RequestError(400, "upload one map file, or a map_server .yaml together with its image")
    (yaml_name, yaml_data), (image_name, image_data) = yamls[0], next(f for f in decoded if f is not yamls[0])
    from ..io.rosmap import _load_yaml

    try:  # the map yaml reader's own bounds: a yaml nested 5000 deep raised RecursionError here
        doc = _load_yaml(yaml_data, yaml_name)
    except GridnavError as err:
        raise InvalidRequestError(str(err)) from None
    image = doc.get("image") if isinstance(doc, dict) else None
    if not isinstance(image, str) or Path(image).name != image or image in ("", ".", ".."):
        raise RequestError(400, f"{yaml_name} names its image {image!r}; an uploaded yaml must name its image by a "
                                "bare file name (open maps with folders in their image path from the command line)")
    if image != image_name:
        raise RequestError(400, f"{yaml_name} names its image {image!r}, but the other file is {image_name!r}; "
                                "choose the yaml and the image it names")
    from ..io import load_map

    with tempfile.TemporaryDirectory(prefix="gridnav-upload-") as folder:
        (Path(folder) / ("map" + Path(yaml_name).suffix.lower())).write_bytes(yaml_data)
        (Path(folder) / image).write_bytes(image_data)
        try:
            grid = load_map(Path(folder) / ("map" + Path(yaml_name).suffix.lower()))
        except GridnavError as err:
            message = str(err).replace(str(Path(folder) / "map"), Path(yaml_name).stem).replace(folder + "/", "")
            raise InvalidRequestError(message) from None
    if grid.rows * grid.cols > limits.max_cells:
        raise RequestError(413, f"the map of {grid.rows}x{grid.cols} cells is larger than the limit of "
                                f"{limits.max_cells} cells")
    return grid, yaml_name


def create_app(grid: Grid | None = None, *, name: str | None = None, start: tuple[int, int] | None = None,
               goal: tuple[int, int] | None = None, options: dict[str, Any] | None = None,
               limits: Limits = Limits(), robot_radius_m: float | None = None):
    """The Starlette application of the viewer, showing ``grid`` (or an empty map) at first.

    ``start``, ``goal``, ``options`` and ``robot_radius_m`` (the page's robot
    radius, on a grid with a resolution) preset the page. Needs the ``viewer`` extra.
    """
    try:
        from starlette.applications import Starlette
        from starlette.requests import Request
        from starlette.responses import HTMLResponse, JSONResponse, Response
        from starlette.routing import Mount, Route
        from starlette.staticfiles import StaticFiles
    except ImportError:
        from ..errors import MissingDependencyError

        raise MissingDependencyError("the web viewer needs Starlette and uvicorn: pip install gridnav[viewer]") from None

    if options:
        from ..registry import resolve

        resolve(**options)  # a preset the library would refuse fails now, not in the page
    static = resources.files("gridnav.viewer") / "static"
    planners = PlannerCache()
    initial = None if grid is None else {**wire.encode_grid(grid, name=name),
                                         "start": None if start is None else list(start),
                                         "goal": None if goal is None else list(goal),
                                         "preset": options or {}, "robot_radius_m": robot_radius_m}

    async def read_body(request: Request, limit: int) -> bytes:
        declared = request.headers.get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > limit:
            raise RequestError(413, f"the request has {declared} bytes, more than the limit of {limit}")
        chunks, size = [], 0
        async for chunk in request.stream():
            size += len(chunk)
            if size > limit:
                raise RequestError(413, f"the request is larger than the limit of {limit} bytes")
            chunks.append(chunk)
        return b"".join(chunks)

    async def page(request: Request) -> Response:
        return HTMLResponse(page_html(embed=None))

    async def api_options(request: Request) -> Response:
        return JSONResponse(describe_options())

    async def api_map(request: Request) -> Response:
        if request.method == "GET":
            if initial is None:  # not an error: the page starts on an empty map of its own
                return Response(status_code=204)
            return JSONResponse(initial)
        upload_name = request.query_params.get("name", "")
        data = await read_body(request, limits.max_upload_bytes)
        loaded = load_upload(data, upload_name, limits)
        return JSONResponse({**wire.encode_grid(loaded, name=Path(upload_name).name), "start": None, "goal": None,
                             "preset": {}})

    async def api_map_files(request: Request) -> Response:
        data = await read_body(request, limits.max_request_bytes)
        try:
            body = json.loads(data)
        except (UnicodeDecodeError, json.JSONDecodeError) as err:
            raise RequestError(400, f"the request body is not JSON: {err}") from None
        loaded, shown = load_upload_files(body.get("files") if isinstance(body, dict) else None, limits)
        return JSONResponse({**wire.encode_grid(loaded, name=shown), "start": None, "goal": None, "preset": {}})

    async def api_plan(request: Request) -> Response:
        data = await read_body(request, limits.max_request_bytes)
        try:
            body = json.loads(data)
        except (UnicodeDecodeError, json.JSONDecodeError) as err:
            raise RequestError(400, f"the request body is not JSON: {err}") from None
        if not isinstance(body, dict):
            raise RequestError(400, "the request body must be a JSON object")
        message, _ = plan_request(body, limits, planners)
        return Response(message, media_type="application/octet-stream")

    async def refused(request: Request, exc: Exception) -> Response:
        if isinstance(exc, RequestError):
            return JSONResponse({"error": exc.reason}, status_code=exc.status)
        if isinstance(exc, GridnavError):
            return JSONResponse({"error": str(exc).splitlines()[0]}, status_code=400)
        return JSONResponse({"error": f"internal error: {type(exc).__name__}: {exc}"}, status_code=500)

    routes = [
        Route("/", page),
        Route("/api/options", api_options),
        Route("/api/map", api_map, methods=["GET", "POST"]),
        Route("/api/map/files", api_map_files, methods=["POST"]),
        Route("/api/plan", api_plan, methods=["POST"]),
        Mount("/static", StaticFiles(directory=str(static)), name="static"),
    ]
    handlers = {RequestError: refused, GridnavError: refused, Exception: refused}
    return Starlette(routes=routes, exception_handlers=handlers)


# The page's modules in dependency order; the static page inlines them as one module.
MODULES = ("wire.js", "render.js", "app.js")


def page_html(*, embed: dict[str, Any] | None) -> str:
    """The page: modules served from ``static/``, or (``embed``) one self-contained file with the data inside."""
    static = resources.files("gridnav.viewer") / "static"
    template = (static / "index.html").read_text(encoding="utf-8")
    style = (static / "viewer.css").read_text(encoding="utf-8")
    if embed is None:
        head = '<link rel="stylesheet" href="static/viewer.css">'
        script = '<script type="module" src="static/app.js"></script>'
    else:
        head = f"<style>\n{style}</style>"
        source = "\n".join(_inline_module((static / m).read_text(encoding="utf-8")) for m in MODULES)
        data = json.dumps(embed, separators=(",", ":")).replace("</", "<\\/")
        source = source.replace("</script", "<\\/script")
        script = (f'<script type="application/json" id="gridnav-embedded">{data}</script>\n'
                  f'<script type="module">\n{source}\n</script>')
    return template.replace("<!--HEAD-->", head).replace("<!--SCRIPT-->", script)


def _inline_module(source: str) -> str:
    # The modules import each other only with one-line `import {...} from "./x.js";` and export with
    # `export function|const|class`: concatenated in MODULES order they form one module.
    lines = []
    for line in source.splitlines():
        if line.startswith("import "):
            continue
        lines.append(line[len("export "):] if line.startswith("export ") else line)
    return "\n".join(lines)


def static_page(grid: Grid, result_message: bytes, *, name: str | None = None) -> str:
    """One self-contained HTML page showing ``grid`` and a plan message, with no server and no network."""
    import base64

    embed = {"map": {**wire.encode_grid(grid, name=name), "start": None, "goal": None, "preset": {}},
             "plan": base64.b64encode(result_message).decode("ascii")}
    return page_html(embed=embed)

