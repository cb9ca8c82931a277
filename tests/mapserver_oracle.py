"""An independent reading of map_server maps for the tests: Netpbm parsing and the threshold rule, no gridnav code."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml


def read_pgm_p5(path: Path) -> np.ndarray:
    """A P5 (binary 8-bit) PGM read by the Netpbm rules, without Pillow."""
    data = Path(path).read_bytes()
    assert data[:2] == b"P5"
    fields, i = [], 2
    while len(fields) < 3:
        while data[i : i + 1].isspace():
            i += 1
        if data[i : i + 1] == b"#":
            while data[i : i + 1] not in (b"\n", b"\r"):
                i += 1
            continue
        j = i
        while not data[j : j + 1].isspace():
            j += 1
        fields.append(int(data[i:j]))
        i = j
    width, height, maxval = fields
    assert maxval == 255
    raster = np.frombuffer(data[i + 1 : i + 1 + width * height], dtype=np.uint8)
    return raster.reshape(height, width)


def map_server_trinary(pixels: np.ndarray, doc: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """free, occupied, unknown masks by the rule p = (255 - v) / 255 (negate 0)."""
    assert doc.get("negate", 0) == 0 and doc.get("mode", "trinary") == "trinary"
    p = (255.0 - pixels) / 255.0
    occupied = p > doc["occupied_thresh"]
    free = p < doc["free_thresh"]
    return free, occupied, ~free & ~occupied


def read_ros_map(yaml_path: Path) -> dict:
    """The yaml's keys plus the image's free/occupied/unknown masks, image row 0 first."""
    doc = yaml.safe_load(Path(yaml_path).read_text())
    pixels = read_pgm_p5(Path(yaml_path).parent / doc["image"])
    free, occupied, unknown = map_server_trinary(pixels, doc)
    return {**doc, "pixels": pixels, "free": free, "occupied": occupied, "unknown": unknown}


def cell_centres(mask: np.ndarray, resolution: float, origin_x: float, origin_y: float) -> np.ndarray:
    """World (x, y) of the centres of the True cells: origin = lower-left corner, image row 0 at the top."""
    rows, cols = np.nonzero(mask)
    height = mask.shape[0]
    return np.column_stack([origin_x + (cols + 0.5) * resolution, origin_y + (height - rows - 0.5) * resolution])
