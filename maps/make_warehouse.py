"""
Writes maps/warehouse.pgm + maps/warehouse.yaml: a small ROS map_server map
(20 m x 12 m at 0.05 m/pixel) of a warehouse with outer walls, a dividing wall
with two doors and rows of shelves, for trying ``plan --radius`` on a metric
map. Run from anywhere: ``python maps/make_warehouse.py``.
"""

from pathlib import Path

import numpy as np
from PIL import Image

RES = 0.05  # metres per pixel
W, H = 20.0, 12.0  # metres


def build() -> np.ndarray:
    """(rows, cols) bool, row 0 = the *top* of the image (largest y)."""
    cols, rows = int(W / RES), int(H / RES)
    occ = np.zeros((rows, cols), dtype=bool)

    def box(x0, y0, x1, y1):  # metres, world frame (y up)
        c0, c1 = int(round(x0 / RES)), int(round(x1 / RES))
        r0, r1 = rows - int(round(y1 / RES)), rows - int(round(y0 / RES))
        occ[max(r0, 0) : r1, max(c0, 0) : c1] = True

    t = 0.2  # wall thickness
    box(0, 0, W, t), box(0, H - t, W, H), box(0, 0, t, H), box(W - t, 0, W, H)  # outer walls
    box(12.0, 0, 12.0 + t, 3.0), box(12.0, 4.5, 12.0 + t, 8.5), box(12.0, 10.0, 12.0 + t, H)  # wall, 2 doors
    for i in range(4):  # shelf rows in the left hall
        x = 2.0 + 2.4 * i
        box(x, 1.5, x + 0.8, 5.0), box(x, 7.0, x + 0.8, 10.5)
    box(14.0, 2.0, 18.5, 3.0), box(14.0, 5.5, 15.0, 9.5), box(16.5, 6.5, 18.5, 7.5)  # right hall
    return occ


def main() -> None:
    here = Path(__file__).resolve().parent
    occ = build()
    Image.fromarray(np.where(occ, 0, 254).astype(np.uint8), mode="L").save(here / "warehouse.pgm")
    (here / "warehouse.yaml").write_text(
        "image: warehouse.pgm\n"
        f"resolution: {RES}\n"
        "origin: [0.0, 0.0, 0.0]\n"
        "negate: 0\n"
        "occupied_thresh: 0.65\n"
        "free_thresh: 0.196\n"
        "mode: trinary\n"
    )


if __name__ == "__main__":
    main()
