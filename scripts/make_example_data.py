"""Regenerate example_data/: fisheye photographs of textured synthetic scenes
with COLMAP-format ground truth, deterministically from a seed.

    python scripts/make_example_data.py                       # all scenes, full size
    python scripts/make_example_data.py --scene room_division --out /tmp/x
    python scripts/make_example_data.py --width 160 --height 120 --ss 1 --num-images 3 --out /tmp/tiny
    python scripts/make_example_data.py --scene rig_fisheye --sift-report

Each scene: ``<out>/<scene>/images/*.jpg`` and
``<out>/<scene>/ground_truth/{cameras,images,points3D}.txt`` (cam_from_world
poses; points3D empty). Scenes (see SCENES):

* ``room_division``: a furnished room seen through a division-model lens
  (COLMAP SIMPLE_DIVISION), so the division model is exact;
* ``courtyard_equidistant``: a sunlit courtyard seen through an equidistant
  fisheye (OPENCV_FISHEYE, k1..k4 = 0), for which the division model is only
  an approximation, as with a real lens;
* ``rig_fisheye``: a head-mounted rig of four different fisheye lenses
  (Kannala-Brandt and Mei unified, 145-200°, off-centre principal points),
  10 frames at 30 Hz of a walking head in a cluttered room, with a moving
  hand in front of two cameras, vignetting, noise and black borders;
  ``images/camC/frame_FF.jpg`` (one camera per folder), ground truth with 4
  cameras, and scene.json with the exact lenses and the rig.

Textures are procedural (multi-scale noise, blobs, bricks, tiles, paving,
wood, text-like marks) plus the photographs matplotlib ships in
``mpl-data/sample_data`` as posters.
"""

from __future__ import annotations

import argparse
import json
import logging
import string
import sys
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from scipy.spatial import cKDTree

from radialinit.synthetic.render import (
    DirectionalLight,
    DivisionCamera,
    EquidistantCamera,
    KannalaBrandtCamera,
    PointLight,
    Pose,
    Quad,
    Scene,
    Texture,
    UnifiedCamera,
    box,
    photo,
    render,
)

log = logging.getLogger("make_example_data")

JPEG_QUALITY = 95
RIG_JPEG_QUALITY = 95

# ---------------------------------------------------------------- textures
# All generators return float32 (h, w, 3) albedo in [0, 1].


def noise(rng, h, w, base_cells=4, octaves=6, persistence=0.6) -> np.ndarray:
    """Multi-scale value noise in [0, 1]: octaves of bicubically upsampled
    random grids, each twice as fine and ``persistence`` times as strong."""
    out = np.zeros((h, w), np.float32)
    amp, total = 1.0, 0.0
    for o in range(octaves):
        cells = base_cells * 2**o
        gh = max(2, int(round(cells * h / max(h, w))) + 1)
        gw = max(2, int(round(cells * w / max(h, w))) + 1)
        grid = rng.random((gh, gw)).astype(np.float32)
        out += amp * cv2.resize(grid, (w, h), interpolation=cv2.INTER_CUBIC)
        total += amp
        amp *= persistence
    out /= total
    lo, hi = np.percentile(out, [1, 99])
    return np.clip((out - lo) / max(hi - lo, 1e-6), 0, 1)


def tint(field, dark, light) -> np.ndarray:
    dark, light = np.asarray(dark, np.float32), np.asarray(light, np.float32)
    return dark + field[:, :, None] * (light - dark)


def random_colour(rng, lo=0.05, hi=0.95):
    return tuple(float(v) for v in rng.uniform(lo, hi, 3))


def blobs(rng, img, count, rmin, rmax, alpha=(0.5, 1.0)):
    """Random filled ellipses with random colours, blended with ``alpha``."""
    h, w = img.shape[:2]
    rmax = max(rmax, rmin + 1)
    for _ in range(count):
        layer = img.copy()
        centre = (int(rng.integers(0, w)), int(rng.integers(0, h)))
        axes = (int(rng.uniform(rmin, rmax)), int(rng.uniform(rmin, rmax)))
        cv2.ellipse(layer, centre, axes, float(rng.uniform(0, 180)), 0, 360, random_colour(rng), -1, cv2.LINE_AA)
        a = float(rng.uniform(*alpha))
        img = cv2.addWeighted(layer, a, img, 1 - a, 0)
    return img


def marks(rng, img, count, size_range=(0.3, 1.1), colour=None):
    """Random text-like strings and strokes (labels, graffiti, notes)."""
    h, w = img.shape[:2]
    fonts = [cv2.FONT_HERSHEY_SIMPLEX, cv2.FONT_HERSHEY_DUPLEX, cv2.FONT_HERSHEY_COMPLEX, cv2.FONT_HERSHEY_TRIPLEX]
    chars = string.ascii_uppercase + string.digits + "#&%@"
    for _ in range(count):
        text = "".join(rng.choice(list(chars), int(rng.integers(2, 9))))
        org = (int(rng.integers(0, max(1, w - 40))), int(rng.integers(20, max(21, h))))
        scale = float(rng.uniform(*size_range))
        c = colour if colour is not None else random_colour(rng, 0.0, 0.55)
        draw_text(img, text, org, fonts[int(rng.integers(len(fonts)))], scale, c, max(1, int(scale * 2)))
    return img


def draw_text(img, text, org, font, scale, colour, thickness):
    """Anti-aliased text on a float image (OpenCV draws text on 8-bit only):
    the coverage is drawn into an 8-bit mask around the text and blended."""
    (tw, th), base = cv2.getTextSize(text, font, scale, thickness)
    pad = thickness + 2
    x0, y0 = max(org[0] - pad, 0), max(org[1] - th - pad, 0)
    x1, y1 = min(org[0] + tw + pad, img.shape[1]), min(org[1] + base + pad, img.shape[0])
    if x1 <= x0 or y1 <= y0:
        return img
    mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
    cv2.putText(mask, text, (org[0] - x0, org[1] - y0), font, scale, 255, thickness, cv2.LINE_AA)
    alpha = (mask.astype(np.float32) / 255.0)[:, :, None]
    img[y0:y1, x0:x1] = img[y0:y1, x0:x1] * (1 - alpha) + np.asarray(colour, np.float32) * alpha
    return img


def plaster(rng, h, w, base):
    """Painted plaster: low-contrast multi-scale noise around ``base``."""
    n = noise(rng, h, w, base_cells=3, octaves=7, persistence=0.65)
    b = np.asarray(base, np.float32)
    return tint(n, b * 0.75, np.minimum(b * 1.2, 1.0))


def bricks(rng, h, w, px_per_m, brick=(0.24, 0.075), mortar_m=0.012, colour=(0.55, 0.25, 0.16)):
    bw, bh, mt = (int(round(v * px_per_m)) for v in (*brick, mortar_m))
    img = np.empty((h, w, 3), np.float32)
    img[:] = (0.62, 0.6, 0.55)
    grain = noise(rng, h, w, base_cells=20, octaves=5)
    for r, y in enumerate(range(0, h, bh)):
        shift = (bw // 2) * (r % 2)
        for x in range(-shift, w, bw):
            c = np.array(colour) * rng.uniform(0.7, 1.3) + rng.normal(0, 0.04, 3)
            img[y + mt : y + bh, max(0, x + mt) : max(0, x + bw)] = np.clip(c, 0, 1)
    return img * (0.75 + 0.5 * grain[:, :, None])


def tiles(rng, h, w, px_per_m, tile_m=0.4, grout_m=0.006):
    t, g = int(round(tile_m * px_per_m)), max(1, int(round(grout_m * px_per_m)))
    veins = noise(rng, h, w, base_cells=12, octaves=6, persistence=0.7)
    img = np.empty((h, w, 3), np.float32)
    img[:] = (0.25, 0.24, 0.22)
    palette = [np.array(c) for c in [(0.78, 0.74, 0.66), (0.55, 0.5, 0.45), (0.7, 0.62, 0.5)]]
    for y in range(0, h, t):
        for x in range(0, w, t):
            c = palette[int(rng.integers(len(palette)))] * rng.uniform(0.85, 1.1)
            img[y + g : y + t, x + g : x + t] = c
    marble = 0.7 + 0.6 * np.abs(veins - 0.5)[:, :, None]
    return np.clip(img * marble, 0, 1)


def paving(rng, h, w, px_per_m, stone_m=0.3):
    """Irregular stones: Voronoi cells with per-stone colour and dark joints."""
    n = int(h * w / (stone_m * px_per_m) ** 2)
    seeds = rng.uniform((0, 0), (w, h), (n, 2))
    yy, xx = np.mgrid[0:h, 0:w]
    d, i = cKDTree(seeds).query(np.column_stack([xx.ravel(), yy.ravel()]), k=2)
    joint = (d[:, 1] - d[:, 0]).reshape(h, w) < 0.02 * px_per_m
    colours = np.clip(np.array((0.5, 0.47, 0.42)) * rng.uniform(0.6, 1.3, (n, 1)) + rng.normal(0, 0.025, (n, 3)), 0, 1)
    img = colours[i[:, 0]].reshape(h, w, 3).astype(np.float32)
    img *= (0.7 + 0.6 * noise(rng, h, w, base_cells=30, octaves=5))[:, :, None]
    img[joint] *= 0.35
    return img


def wood(rng, h, w, base=(0.55, 0.36, 0.2), plank_px=60):
    grain = noise(rng, h, w, base_cells=6, octaves=5)
    y = np.arange(h, dtype=np.float32)[:, None]
    rings = 0.5 + 0.5 * np.sin(2 * np.pi * (y / 9.0 + 6.0 * grain))
    img = tint(rings * 0.6 + 0.4 * grain, np.asarray(base) * 0.6, np.minimum(np.asarray(base) * 1.3, 1))
    for p in range(plank_px, h, plank_px):
        img[p : p + 2] *= 0.4
    return img


def sample_photos() -> list:
    """The photographs and maps matplotlib ships, as float RGB images."""
    import matplotlib
    import matplotlib.cm

    d = Path(matplotlib.get_data_path()) / "sample_data"
    out = []
    for name in ("grace_hopper.jpg", "Minduka_Present_Blue_Pack.png", "logo2.png"):
        img = cv2.imread(str(d / name), cv2.IMREAD_COLOR)
        if img is not None:
            out.append(img[:, :, ::-1].astype(np.float32) / 255.0)
    for name, key in (("jacksboro_fault_dem.npz", "elevation"), ("topobathy.npz", "topo")):
        z = np.load(d / name)[key].astype(np.float32)
        z = (z - z.min()) / max(float(np.ptp(z)), 1e-6)
        out.append(matplotlib.colormaps["gist_earth"](z)[:, :, :3].astype(np.float32))
    return out


def poster(rng, h, w, photos):
    """A framed poster: a photo or map (or random shapes) with a caption."""
    img = np.empty((h, w, 3), np.float32)
    img[:] = random_colour(rng, 0.6, 1.0)
    m = max(2, int(0.06 * min(h, w)))
    ih, iw = int(0.72 * h) - m, w - 2 * m
    if photos and rng.random() < 0.8:
        pic = photos[int(rng.integers(len(photos)))]
        img[m : m + ih, m : m + iw] = cv2.resize(pic, (iw, ih), interpolation=cv2.INTER_AREA)
    else:
        img[m : m + ih, m : m + iw] = blobs(rng, np.full((ih, iw, 3), random_colour(rng), np.float32), 25, 4, iw // 4)
    return marks(rng, img, 6, (0.3, 1.0), colour=(0.05, 0.05, 0.08))


def paste(dst, src, x, y):
    """Copy ``src`` into ``dst`` at column ``x``, row ``y`` (clipped)."""
    h, w = src.shape[:2]
    H, W = dst.shape[:2]
    x0, y0, x1, y1 = max(x, 0), max(y, 0), min(x + w, W), min(y + h, H)
    if x1 > x0 and y1 > y0:
        dst[y0:y1, x0:x1] = src[y0 - y : y1 - y, x0 - x : x1 - x]
    return dst


def decorate(rng, img, px_per_m, photos, posters, marks_count):
    """Posters at random places and text marks on a wall texture."""
    h, w = img.shape[:2]
    for _ in range(posters):
        ph, pw = (int(rng.uniform(0.4, 0.9) * px_per_m) for _ in range(2))
        paste(img, poster(rng, ph, pw, photos), int(rng.integers(0, max(1, w - pw))), int(rng.integers(0, max(1, h - ph))))
    return marks(rng, img, marks_count)


# ---------------------------------------------------------------- geometry


def wall(origin, edge_u, edge_v, px_per_m, make):
    """A Quad whose texture is ``make(h, w)`` at ``px_per_m`` texels per metre."""
    w = max(2, int(round(np.linalg.norm(edge_u) * px_per_m)))
    h = max(2, int(round(np.linalg.norm(edge_v) * px_per_m)))
    return Quad(origin, edge_u, edge_v, Texture(make(h, w)))


def box_textures(rng, size, px_per_m, make):
    """Six textures for :func:`render.box` faces (±x, ±y, top, bottom)."""
    sx, sy, sz = size
    dims = [(sz, sy), (sz, sy), (sz, sx), (sz, sx), (sy, sx), (sy, sx)]
    return [Texture(make(max(2, int(a * px_per_m)), max(2, int(b * px_per_m)))) for a, b in dims]


# ------------------------------------------------------------------ scenes


@dataclass
class SceneSpec:
    """What a generated scene consists of: geometry, camera and path."""

    name: str
    scene: Scene
    camera: object
    poses: list
    exposure: float
    description: str


def room_scene(rng, photos, tex_px_per_m=200) -> Scene:
    """A 7 × 5 × 2.8 m room (z up, floor at z = 0) with furniture."""
    L, W, H = 7.0, 5.0, 2.8
    p = tex_px_per_m
    objects = [
        wall((0, 0, 0), (L, 0, 0), (0, W, 0), p, lambda h, w: tiles(rng, h, w, p)),
        wall((0, 0, H), (L, 0, 0), (0, W, 0), p // 2, lambda h, w: decorate(
            rng, plaster(rng, h, w, (0.85, 0.85, 0.82)), p // 2, photos, 4, 25)),
        wall((L, 0, H), (-L, 0, 0), (0, 0, -H), p, lambda h, w: decorate(
            rng, bricks(rng, h, w, p), p, photos, 5, 30)),
        wall((0, W, H), (L, 0, 0), (0, 0, -H), p, lambda h, w: decorate(
            rng, blobs(rng, plaster(rng, h, w, (0.55, 0.65, 0.75)), 60, 10, 70, (0.15, 0.45)), p, photos, 7, 45)),
        wall((0, 0, H), (0, W, 0), (0, 0, -H), p, lambda h, w: decorate(
            rng, plaster(rng, h, w, (0.8, 0.7, 0.5)), p, photos, 6, 40)),
        wall((L, W, H), (0, -W, 0), (0, 0, -H), p, lambda h, w: decorate(
            rng, bricks(rng, h, w, p, brick=(0.3, 0.1)), p, photos, 5, 30)),
    ]
    furniture = [  # centre, size, yaw, texture maker
        ((1.2, 4.3, 0.9), (1.6, 0.5, 1.8), 0, "shelf"),
        ((3.4, 2.9, 0.375), (1.6, 0.9, 0.75), 12, "wood"),
        ((5.8, 3.9, 0.3), (0.6, 0.6, 0.6), 30, "crate"),
        ((6.1, 3.3, 0.25), (0.5, 0.5, 0.5), -10, "crate"),
        ((6.0, 0.6, 0.55), (0.8, 0.6, 1.1), 0, "painted"),
        ((0.7, 1.0, 0.45), (0.6, 0.9, 0.9), 0, "painted"),
        ((4.6, 4.4, 1.4), (0.3, 0.3, 2.8), 0, "painted"),
        ((2.3, 3.9, 0.2), (0.5, 0.4, 0.4), 40, "crate"),
    ]
    makers = {
        "shelf": lambda h, w: marks(rng, blobs(rng, wood(rng, h, w, (0.4, 0.3, 0.25)), 40, 5, 25), 30, (0.3, 0.8)),
        "wood": lambda h, w: marks(rng, wood(rng, h, w), 4),
        "crate": lambda h, w: marks(rng, wood(rng, h, w, (0.7, 0.55, 0.3), plank_px=25), 3, (0.6, 1.4), (0.1, 0.1, 0.1)),
        "painted": lambda h, w: decorate(rng, blobs(rng, plaster(rng, h, w, random_colour(rng, 0.3, 0.9)), 15, 4, 30), p, photos, 1, 8),
    }
    for centre, size, yaw, kind in furniture:
        objects.append(box(centre, size, yaw, box_textures(rng, size, p, makers[kind])))
    lights = [PointLight((2.2, 2.0, 2.45), (2.6, 2.45, 2.2)), PointLight((5.2, 3.0, 2.45), (2.1, 2.2, 2.45))]
    return Scene(objects=objects, lights=lights, ambient=(0.22, 0.22, 0.24))


def room_path(n):
    """A walk across the room with the view swinging and a little roll."""
    s = np.linspace(0, 1, n)
    eyes = np.column_stack([1.9 + 3.0 * s, 1.5 + 0.5 * np.sin(np.pi * s), 1.45 + 0.12 * np.sin(3 * s)])
    yaw = np.radians(80 + 35 * np.sin(2 * np.pi * s))
    pitch = np.radians(-8 + 10 * np.cos(3 * s))
    roll = 5 * np.sin(5 * s)
    return [_pose(e, y, pt, r) for e, y, pt, r in zip(eyes, yaw, pitch, roll)]


def _pose(eye, yaw, pitch, roll_deg):
    direction = np.array([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), np.sin(pitch)])
    return Pose.look_at(eye, eye + direction, up=(0, 0, 1), roll_deg=roll_deg)


def courtyard_scene(rng, photos, tex_px_per_m=90) -> Scene:
    """A 16 × 12 m courtyard enclosed by 7 m facades, open to the sky."""
    L, W, H = 16.0, 12.0, 7.0
    p, pf = tex_px_per_m, 2 * tex_px_per_m  # facades and ground; furniture

    def facade(h, w, base, brick):
        img = bricks(rng, h, w, p, brick=(0.25, 0.08)) if brick else plaster(rng, h, w, base)
        win_w, win_h = int(1.1 * p), int(1.5 * p)
        for y in range(int(0.8 * p), h - win_h, int(2.4 * p)):
            for x in range(int(0.6 * p), w - win_w, int(2.2 * p)):
                if rng.random() < 0.85:
                    pane = blobs(rng, tint(noise(rng, win_h, win_w, 3, 4), (0.05, 0.07, 0.1), (0.45, 0.55, 0.65)), 4, 3, 12)
                    cv2.rectangle(pane, (0, 0), (win_w - 1, win_h - 1), (0.9, 0.9, 0.88), 4)
                    cv2.line(pane, (win_w // 2, 0), (win_w // 2, win_h), (0.9, 0.9, 0.88), 3)
                    paste(img, pane, x + int(rng.integers(-3, 4)), y)
        return decorate(rng, img, p, photos, 6, 70)

    objects = [
        wall((0, 0, 0), (L, 0, 0), (0, W, 0), p, lambda h, w: blobs(rng, paving(rng, h, w, p), 25, 5, 40, (0.1, 0.3))),
        wall((L, 0, H), (-L, 0, 0), (0, 0, -H), p, lambda h, w: facade(h, w, None, True)),
        wall((0, W, H), (L, 0, 0), (0, 0, -H), p, lambda h, w: facade(h, w, (0.85, 0.75, 0.55), False)),
        wall((0, 0, H), (0, W, 0), (0, 0, -H), p, lambda h, w: facade(h, w, (0.7, 0.78, 0.8), False)),
        wall((L, W, H), (0, -W, 0), (0, 0, -H), p, lambda h, w: facade(h, w, None, True)),
    ]
    furniture = [
        ((8.0, 6.0, 0.4), (2.4, 2.4, 0.8), 0, "stone"),  # fountain basin
        ((8.0, 6.0, 1.2), (0.5, 0.5, 2.4), 45, "stone"),  # its column
        ((3.5, 8.5, 0.3), (2.0, 0.5, 0.6), 0, "wood"),  # bench
        ((12.0, 8.8, 0.3), (2.0, 0.5, 0.6), -20, "wood"),
        ((4.0, 3.2, 0.45), (1.0, 1.0, 0.9), 0, "planter"),
        ((12.5, 3.0, 0.45), (1.0, 1.0, 0.9), 15, "planter"),
        ((14.3, 10.0, 1.25), (2.4, 1.6, 2.5), 0, "kiosk"),
        ((1.5, 10.5, 0.5), (1.0, 0.8, 1.0), 20, "crate"),
        ((10.5, 10.8, 2.0), (0.4, 0.4, 4.0), 0, "stone"),
        ((5.5, 10.8, 2.0), (0.4, 0.4, 4.0), 0, "stone"),
    ]
    makers = {
        "stone": lambda h, w: marks(rng, blobs(rng, bricks(rng, h, w, pf, (0.3, 0.15), 0.012, (0.42, 0.4, 0.37)),
                                               int(h * w / pf**2 * 12) + 3, 2, 14, (0.2, 0.6)), 3),
        "wood": lambda h, w: wood(rng, h, w, plank_px=24),
        "planter": lambda h, w: blobs(rng, plaster(rng, h, w, (0.5, 0.5, 0.45)), 30, 4, 24),
        "kiosk": lambda h, w: decorate(rng, plaster(rng, h, w, (0.3, 0.5, 0.35)), pf, photos, 2, 15),
        "crate": lambda h, w: marks(rng, wood(rng, h, w, (0.7, 0.55, 0.3), plank_px=24), 3, (0.6, 1.4), (0.1, 0.1, 0.1)),
    }
    for centre, size, yaw, kind in furniture:
        objects.append(box(centre, size, yaw, box_textures(rng, size, pf, makers[kind])))
    clouds = Texture(tint(noise(rng, 256, 1024, 6, 6, 0.55) ** 2, (0, 0, 0), (1, 1, 1))[:, :, :1].repeat(3, axis=2))

    def sky(d):
        elev = np.clip(d[:, 2], 0, 1)
        horizon, zenith = np.array([0.8, 0.87, 0.97]), np.array([0.3, 0.48, 0.85])
        base = horizon + (zenith - horizon) * elev[:, None] ** 0.6
        a = np.arctan2(d[:, 1], d[:, 0]) / (2 * np.pi) + 0.5
        c = clouds.sample(a, np.clip(1 - elev, 0, 1), np.zeros(len(d)))[:, :1]
        return 1.6 * (base + (1.0 - base) * 0.8 * c)

    sun = DirectionalLight((-0.45, -0.3, -0.84), (2.4, 2.25, 2.0))
    return Scene(objects=objects, lights=[sun], ambient=(0.45, 0.5, 0.58), sky=sky)


def courtyard_path(n):
    """A stroll along the courtyard looking across it and around."""
    s = np.linspace(0, 1, n)
    eyes = np.column_stack([5.0 + 6.5 * s, 3.9 + 0.7 * np.sin(np.pi * s), 1.6 + 0.1 * np.cos(4 * s)])
    yaw = np.radians(70 + 40 * np.sin(2 * np.pi * s + 0.5))
    pitch = np.radians(8 + 6 * np.sin(3 * s))
    roll = -4 * np.sin(4 * s)
    return [_pose(e, y, pt, r) for e, y, pt, r in zip(eyes, yaw, pitch, roll)]


# ------------------------------------------------------------- the rig scene
# A head-mounted 4-camera fisheye rig (as on a VR headset). The rig frame is the
# head's: x right, y down, z forward, origin between the eyes.

RIG_SIZE = 512  # square images at --width 640; scales with the width
RIG_FPS = 30.0
HAND_SIZES = ((0.1, 0.03, 0.2), (0.075, 0.065, 0.24))  # palm and fingers, forearm (width, thickness, length)


@dataclass
class RigCamera:
    """One camera of the rig: its lens and ``cam_from_rig`` (fixed)."""

    name: str
    camera: object
    cam_from_rig: Pose


def rig_lenses(size: int = RIG_SIZE) -> list:
    """The four lenses, all different, none a division lens, fields of view
    145-200°, principal points 7-14 px off the centre; focal lengths scale
    with ``size``."""
    s, c = size / RIG_SIZE, size / 2
    return [
        KannalaBrandtCamera(size, size, 252.0 * s, 252.5 * s, c + 6.3 * s, c - 4.1 * s,
                            0.035, -0.012, 0.004, -0.0008, fov_limit_deg=145.0),
        UnifiedCamera(size, size, 306.0 * s, 305.4 * s, c - 9.2 * s, c + 7.7 * s, 1.13, -0.25, 0.01,
                      fov_limit_deg=200.0),
        KannalaBrandtCamera(size, size, 176.0 * s, 175.6 * s, c + 4.4 * s, c + 11.8 * s,
                            -0.02, 0.004, -0.0015, 0.0002, fov_limit_deg=180.0),
        UnifiedCamera(size, size, 290.0 * s, 290.9 * s, c - 13.1 * s, c - 5.2 * s, 0.85, -0.05, 0.01,
                      fov_limit_deg=165.0),
    ]


def _cam_from_rig(position, yaw_deg, pitch_down_deg, roll_deg) -> Pose:
    """A camera at ``position`` (rig frame) looking ``yaw_deg`` to the right and
    ``pitch_down_deg`` down, rolled by ``roll_deg``."""
    yaw, pitch = np.radians(yaw_deg), np.radians(pitch_down_deg)
    axis = np.array([np.sin(yaw) * np.cos(pitch), np.sin(pitch), np.cos(yaw) * np.cos(pitch)])
    return Pose.look_at(position, np.asarray(position) + axis, up=(0.0, -1.0, 0.0), roll_deg=roll_deg)


def rig_cameras(size: int = RIG_SIZE) -> list:
    """The rig: two cameras looking forward-left / forward-right (yaw ∓40°,
    pitched down 12-15°) and two looking sideways-down (yaw ∓90°, 40-48°
    down), 15-19 cm apart."""
    mounts = [((-0.075, -0.020, 0.060), -40.0, 15.0, 3.0),
              ((0.075, -0.018, 0.058), 38.0, 12.0, -4.0),
              ((-0.095, 0.025, 0.000), -95.0, 40.0, 8.0),
              ((0.095, 0.030, 0.005), 88.0, 48.0, -6.0)]
    return [RigCamera(f"cam{i}", lens, _cam_from_rig(*m)) for i, (lens, m) in enumerate(zip(rig_lenses(size), mounts))]


def rig_path(n: int = 10) -> list:
    """``rig_from_world`` of ``n`` frames at 30 Hz of a walking head: about
    1.75 cm forward per frame with a little sway and bob, and a smooth
    yaw / pitch / roll wobble of 3-4° per frame."""
    i = np.arange(n, dtype=float)
    yaw = np.radians(5.0 + 2.7 * i + 1.0 * np.sin(0.9 * i))
    pitch = np.radians(-6.0 + 3.0 * np.sin(0.7 * i + 0.3))
    roll = 3.0 * np.sin(0.8 * i + 1.0)
    heading = np.column_stack([np.cos(yaw), np.sin(yaw), np.zeros(n)])
    side = np.column_stack([-np.sin(yaw), np.cos(yaw), np.zeros(n)])
    steps = 0.0175 * heading + 0.002 * np.sin(1.3 * i)[:, None] * side
    steps[:, 2] = 0.002 * np.cos(2.1 * i)
    eyes = np.array([2.35, 1.95, 1.62]) + np.vstack([np.zeros(3), np.cumsum(steps[:-1], axis=0)])
    return [_pose(e, y, p, r) for e, y, p, r in zip(eyes, yaw, pitch, roll)]


def compose(a: Pose, b: Pose) -> Pose:
    """``a ∘ b``: e.g. cam_from_rig ∘ rig_from_world = cam_from_world."""
    return Pose(R=a.R @ b.R, t=a.R @ b.t + a.t)


def rig_poses(cameras, frames) -> list:
    """cam_from_world of every camera (outer) at every frame (inner)."""
    return [[compose(c.cam_from_rig, f) for f in frames] for c in cameras]


def oriented_box(center, size, R, textures) -> list:
    """:func:`box` rotated by ``R`` (world from box) about its centre."""
    c = np.asarray(center, dtype=float)
    return [Quad(R @ q.origin + c, R @ q.edge_u, R @ q.edge_v, q.texture) for q in box((0, 0, 0), size, 0.0, textures)]


def hand_textures(rng, px_per_m, palm, arm):
    """A patterned glove and a striped sleeve, both rich in texture."""
    def glove(h, w):
        img = tint(noise(rng, h, w, 4, 5), (0.18, 0.1, 0.06), (0.6, 0.38, 0.26))
        return marks(rng, blobs(rng, img, 14, 2, max(3, w // 5)), 5, (0.3, 0.6))

    def sleeve(h, w):
        img = tint(noise(rng, h, w, 3, 5), (0.04, 0.06, 0.16), (0.2, 0.26, 0.5))
        for y in range(0, h, max(4, h // 7)):
            img[y : y + max(1, h // 40)] = (0.55, 0.5, 0.15)
        return marks(rng, img, 3, (0.3, 0.6), (0.7, 0.7, 0.7))

    return box_textures(rng, palm, px_per_m, glove), box_textures(rng, arm, px_per_m, sleeve)


def hand(frame_index, frames, textures) -> list:
    """The moving occluder: a raised gloved hand (fingers up, the back of
    the hand towards the head) on a forearm, its wrist sweeping from the front
    of the head to its lower right 0.2-0.5 m away, across the views of the
    forward-right and right-down cameras. It moves and turns
    independently of the head: its path is fixed to the first frame's head
    orientation and only carried along by the head's translation."""
    s = frame_index / max(len(frames) - 1, 1)
    world_from_rig0 = frames[0].R.T
    wrist = np.array([0.04 + 0.27 * s, 0.15 + 0.06 * s + 0.02 * np.sin(4 * s), 0.25 - 0.08 * s])
    fingers = np.array([0.3 * np.sin(3 * s), -1.0, 0.35])
    elbow = np.array([0.15, 1.0, -0.5])
    (palm, arm), head = HAND_SIZES, frames[frame_index].center

    def segment(direction, size, roll_deg, tex):
        d = direction / np.linalg.norm(direction)
        rig_from_box = Pose.look_at(wrist, wrist + d, up=(0.0, 0.0, -1.0), roll_deg=roll_deg).R.T
        centre = wrist + 0.5 * size[2] * d
        return oriented_box(head + world_from_rig0 @ centre, size, world_from_rig0 @ rig_from_box, tex)

    return [segment(fingers, palm, 15 - 35 * s, textures[0]), segment(elbow, arm, 5 - 10 * s, textures[1])]


def rig_room_scene(rng, photos, tex_px_per_m=200, near_px_per_m=400) -> Scene:
    """:func:`room_scene` with clutter close to the walking head: a counter
    on its right with things on it, and stacks on the table to its left."""
    scene = room_scene(rng, photos, tex_px_per_m)
    p = near_px_per_m
    makers = {
        "counter": lambda h, w: marks(rng, blobs(rng, tiles(rng, h, w, p, 0.1, 0.004), 30, 3, 30, (0.2, 0.6)), 20),
        "things": lambda h, w: decorate(rng, blobs(rng, plaster(rng, h, w, random_colour(rng, 0.3, 0.9)), 12, 3, 20),
                                        p, photos, 1, 6),
        "books": lambda h, w: marks(rng, blobs(rng, wood(rng, h, w, random_colour(rng, 0.2, 0.8), 12), 8, 2, 10), 8),
    }
    clutter = [  # centre, size, yaw, texture maker
        ((2.9, 1.25, 0.475), (2.6, 0.6, 0.95), 0, "counter"),
        ((2.55, 1.45, 1.06), (0.22, 0.18, 0.22), 15, "things"),
        ((2.95, 1.38, 1.1), (0.3, 0.2, 0.3), -20, "books"),
        ((3.35, 1.48, 1.04), (0.16, 0.16, 0.18), 40, "things"),
        ((3.8, 1.3, 1.2), (0.25, 0.25, 0.5), 5, "things"),
        ((2.9, 2.65, 0.87), (0.35, 0.25, 0.24), 25, "books"),
        ((3.5, 2.75, 0.9), (0.3, 0.3, 0.3), -5, "things"),
    ]
    for centre, size, yaw, kind in clutter:
        scene.objects.append(box(centre, size, yaw, box_textures(rng, size, p, makers[kind])))
    return scene


def generate_rig(out: Path, seed: int = 0, width: int = 640, num_images: int = 10, ss: int = 3) -> dict:
    """Render the rig scene into ``out/rig_fisheye``: images/camC/frame_FF.jpg,
    the COLMAP ground truth (4 cameras) and its description."""
    name = "rig_fisheye"
    size = int(round(RIG_SIZE * width / 640))
    cameras, frames = rig_cameras(size), rig_path(num_images)
    rng = np.random.default_rng([seed, SCENES.index(name)])
    photos = sample_photos()
    base = rig_room_scene(rng, photos, texture_density(200, width), texture_density(400, width))
    hand_tex = hand_textures(rng, texture_density(600, width), *HAND_SIZES)
    poses = rig_poses(cameras, frames)
    names, image_poses, camera_ids = [], [], []
    for i in range(len(frames)):
        scene = Scene(objects=base.objects + hand(i, frames, hand_tex), lights=base.lights, ambient=base.ambient)
        for c, cam in enumerate(cameras):
            fname = f"{cam.name}/frame_{i:02d}.jpg"
            (out / name / "images" / cam.name).mkdir(parents=True, exist_ok=True)
            lens = cam.camera
            radiance = render(scene, lens, poses[c][i], ss=ss)
            img = photo(radiance, 1.0, vignetting=0.5, noise_std=2.0, rng=np.random.default_rng([seed, c, i, 7]),
                        center=(lens.cx, lens.cy), radius=lens.image_circle_radius)
            cv2.imwrite(str(out / name / "images" / fname), img[:, :, ::-1],
                        [cv2.IMWRITE_JPEG_QUALITY, RIG_JPEG_QUALITY])
            log.info("%s: %s", name, fname)
    for c, cam in enumerate(cameras):
        for i in range(len(frames)):
            names.append(f"{cam.name}/frame_{i:02d}.jpg")
            image_poses.append(poses[c][i])
            camera_ids.append(c + 1)
    write_ground_truth(out / name / "ground_truth", [c.camera for c in cameras], image_poses, names, camera_ids)
    return rig_info(cameras, frames, size, seed, ss)


def _pose_dict(pose: Pose) -> dict:
    return {"qvec_wxyz": [float(v) for v in pose.quaternion_wxyz()], "tvec": [float(v) for v in pose.t]}


def _lens_dict(camera) -> dict:
    if isinstance(camera, UnifiedCamera):
        keys = ("fx", "fy", "cx", "cy", "xi", "k1", "k2")
        return {"model": "unified_mei", "params": {k: float(getattr(camera, k)) for k in keys},
                "equations": "m = (xs, ys) / (zs + xi) for the unit ray (xs, ys, zs); "
                             "x0 = m (1 + k1 |m|^2 + k2 |m|^4); pixel = (fx x0 + cx, fy y0 + cy)"}
    keys = ("fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4")
    return {"model": "kannala_brandt4", "params": {k: float(getattr(camera, k)) for k in keys},
            "equations": "theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8); "
                         "pixel = (fx theta_d X / rho + cx, fy theta_d Y / rho + cy), rho = |(X, Y)|"}


def _colmap_dict(camera) -> dict:
    d = {"model": camera.colmap_model, "params": [float(v) for v in camera.colmap_params]}
    if isinstance(camera, UnifiedCamera):
        fit, err = camera.opencv_fisheye_fit(89.0)
        t, phi = np.meshgrid(np.linspace(0.0, camera.theta_max, 500), np.linspace(0, 2 * np.pi, 16))
        rays = np.stack([np.sin(t) * np.cos(phi), np.sin(t) * np.sin(phi), np.cos(t)], axis=-1).reshape(-1, 3)
        full = np.abs(fit.project(rays) - camera.project(rays)).max()
        d.update(exact=False, fit="least squares of the projection over 0 <= theta <= 89 deg",
                 fit_max_px_error=round(err, 4), fit_max_px_error_to_theta_max=round(float(full), 2))
    else:
        d.update(exact=True, fit_max_px_error=0.0)
    return d


def rig_info(cameras, frames, size, seed, ss) -> dict:
    """scene.json of the rig scene."""
    centres = np.array([f.center for f in frames])
    rel = [compose(b, Pose(a.R.T, -a.R.T @ a.t)) for a, b in zip(frames[:-1], frames[1:])]
    angles = [np.degrees(np.arccos(np.clip((np.trace(p.R) - 1) / 2, -1, 1))) for p in rel]
    cams = []
    for c in cameras:
        lens = c.camera
        rig_from_cam = Pose(c.cam_from_rig.R.T, -c.cam_from_rig.R.T @ c.cam_from_rig.t)
        cams.append({
            "name": c.name,
            "camera_id": len(cams) + 1,
            "lens": _lens_dict(lens),
            "principal_point": [lens.cx, lens.cy],
            "principal_point_offset_px": [round(lens.cx - size / 2, 3), round(lens.cy - size / 2, 3)],
            "fov_deg": {k: round(v, 1) for k, v in lens.fov_deg().items()},
            "image_circle_radius_px": round(lens.image_circle_radius, 1),
            "colmap": _colmap_dict(lens),
            "rig_from_camera": {"R": np.round(rig_from_cam.R, 12).tolist(), "t": [float(v) for v in rig_from_cam.t]},
            "best_division_fit": division_fit(lens, max_theta_deg=89.0),
        })
    return {
        "scene": "rig_fisheye",
        "description": "a head-mounted 4-camera fisheye rig walking through a furnished room (7 x 5 x 2.8 m) with "
                       "clutter 0.5 m away; a moving hand occludes the right cameras",
        "width": size,
        "height": size,
        "num_frames": len(frames),
        "frame_rate_hz": RIG_FPS,
        "num_images": len(frames) * len(cameras),
        "rig_frame": "head: x right, y down, z forward (metres); X_rig = R X_cam + t",
        "cameras": cams,
        "frames": [{"index": i, "rig_from_world": _pose_dict(f)} for i, f in enumerate(frames)],
        "motion": {
            "translation_per_frame_m": [round(float(v), 4) for v in np.linalg.norm(np.diff(centres, axis=0), axis=1)],
            "rotation_per_frame_deg": [round(float(v), 2) for v in angles],
            "path_length_m": round(float(np.linalg.norm(np.diff(centres, axis=0), axis=1).sum()), 3),
        },
        "seed": seed,
        "supersampling": ss,
        "jpeg_quality": RIG_JPEG_QUALITY,
        "photo": {"vignetting": "1 - 0.5 (r / image circle radius)^4", "noise_std": 2.0},
    }

SINGLE_CAMERA_SCENES = ["room_division", "courtyard_equidistant"]
SCENES = SINGLE_CAMERA_SCENES + ["rig_fisheye"]


def scene_camera(name: str, width: int = 640, height: int = 480):
    """The true camera of scene ``name``; the focal length scales with the width."""
    s = width / 640.0
    if name == "room_division":
        return DivisionCamera(width, height, 300.0 * s, width / 2, height / 2, k=-0.36)
    if name == "courtyard_equidistant":
        return EquidistantCamera(width, height, 290.0 * s, width / 2, height / 2)
    raise ValueError(f"scene must be one of {SINGLE_CAMERA_SCENES} (rig_fisheye: rig_cameras), got {name!r}")


def scene_poses(name: str, num_images: int = 12) -> list:
    """The true cam_from_world poses of scene ``name``."""
    paths = {"room_division": room_path, "courtyard_equidistant": courtyard_path}
    if name not in paths:
        raise ValueError(f"scene must be one of {SINGLE_CAMERA_SCENES} (rig_fisheye: rig_poses), got {name!r}")
    return paths[name](num_images)


def texture_density(full: int, width: int) -> int:
    """Texels per metre for images ``width`` wide, ``full`` at 640 px."""
    return max(40, int(round(full * width / 640.0)))


def build(name: str, seed: int, width: int, height: int, num_images: int) -> SceneSpec:
    """Scene, camera and poses of ``name``, deterministic in ``seed``. Texture
    resolution follows the image width (full at 640 px, at least 40 texels/m)."""
    camera, poses = scene_camera(name, width, height), scene_poses(name, num_images)
    rng = np.random.default_rng([seed, SCENES.index(name)])
    photos = sample_photos()
    if name == "room_division":
        return SceneSpec(name, room_scene(rng, photos, texture_density(200, width)), camera, poses, 1.0,
                         "a furnished room (7 x 5 x 2.8 m), walked across (3 m)")
    return SceneSpec(name, courtyard_scene(rng, photos, texture_density(90, width)), camera, poses, 0.6,
                     "a sunlit courtyard (16 x 12 m, 7 m facades), walked along (6.5 m)")



# ------------------------------------------------------------------ output


def write_ground_truth(gt_dir: Path, cameras, poses, names, camera_ids=None):
    """COLMAP text model: the camera (or list of cameras, ids 1, 2, ...), one
    image per pose (of camera ``camera_ids[i]``, default 1), no points."""
    gt_dir.mkdir(parents=True, exist_ok=True)
    cameras = cameras if isinstance(cameras, (list, tuple)) else [cameras]
    camera_ids = camera_ids or [1] * len(poses)
    rows = []
    for cid, camera in enumerate(cameras, start=1):
        params = " ".join(repr(float(v)) for v in camera.colmap_params)
        rows.append(f"{cid} {camera.colmap_model} {camera.width} {camera.height} {params}\n")
    (gt_dir / "cameras.txt").write_text(
        "# Camera list with one line of data per camera:\n"
        "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n" + "".join(rows)
    )
    lines = [
        "# Image list with two lines of data per image:",
        "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME",
        "#   POINTS2D[] as (X, Y, POINT3D_ID)",
    ]
    for i, (pose, name, cid) in enumerate(zip(poses, names, camera_ids), start=1):
        q = " ".join(repr(float(v)) for v in pose.quaternion_wxyz())
        t = " ".join(repr(float(v)) for v in pose.t)
        lines += [f"{i} {q} {t} {cid} {name}", ""]
    (gt_dir / "images.txt").write_text("\n".join(lines) + "\n")
    (gt_dir / "points3D.txt").write_text(
        "# 3D point list with one line of data per point:\n"
        "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
    )


def division_fit(camera, step: int = 4, max_theta_deg: float | None = None) -> dict:
    """The SIMPLE_DIVISION camera (same principal point) whose viewing rays
    best fit ``camera``'s over the image (least squares in ray angle), and its
    residual ray-angle error in degrees: the best a division model can do.
    Only pixels inside the image circle count, and with ``max_theta_deg``
    only those whose ray is at most that far off the axis; ``lambda_n`` is k
    in the project's normalisation, ``k (s / f)²`` with ``s = max(w, h) / 2``."""
    from scipy.optimize import least_squares

    xs, ys = np.meshgrid(np.arange(0, camera.width, step) + 0.5, np.arange(0, camera.height, step) + 0.5)
    x = np.column_stack([xs.ravel(), ys.ravel()])
    x = x[camera.valid(x)]
    true_rays = camera.unproject(x)
    if max_theta_deg is not None:
        keep = true_rays[:, 2] >= np.cos(np.radians(max_theta_deg))
        x, true_rays = x[keep], true_rays[keep]

    def rays(p):
        return DivisionCamera(camera.width, camera.height, p[0], camera.cx, camera.cy, k=p[1]).unproject(x)

    def residuals(p):  # signed differences of the angle off the axis: smooth for the solver
        return np.degrees(np.arccos(np.clip(rays(p)[:, 2], -1, 1)) - np.arccos(np.clip(true_rays[:, 2], -1, 1)))

    f0 = getattr(camera, "f", None) or float(np.sqrt(camera.fx * camera.fy))
    p = least_squares(residuals, [f0, -0.3]).x
    err = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", rays(p), true_rays), -1, 1)))
    s = max(camera.width, camera.height) / 2
    return {"f": round(float(p[0]), 3), "k": round(float(p[1]), 5), "mean_ray_error_deg": round(float(err.mean()), 3),
            "max_ray_error_deg": round(float(err.max()), 3), "lambda_n": round(float(p[1] * (s / p[0]) ** 2), 4)}


def generate(name: str, out: Path, seed: int = 0, width: int = 640, height: int = 480, num_images: int | None = None,
             ss: int = 3) -> dict:
    """Render scene ``name`` into ``out/name`` and return its description
    (``num_images`` by default 12, for the rig 10 frames of 4 images)."""
    if name == "rig_fisheye":
        return generate_rig(out, seed, width, num_images or 10, ss)
    spec = build(name, seed, width, height, num_images or 12)
    img_dir = out / name / "images"
    img_dir.mkdir(parents=True, exist_ok=True)
    names = [f"{name.split('_')[0]}_{i:02d}.jpg" for i in range(len(spec.poses))]
    for i, (pose, fname) in enumerate(zip(spec.poses, names)):
        radiance = render(spec.scene, spec.camera, pose, ss=ss)
        img = photo(radiance, spec.exposure, vignetting=0.25, noise_std=1.5, rng=np.random.default_rng([seed, i, 7]))
        cv2.imwrite(str(img_dir / fname), img[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])
        log.info("%s: %s", name, fname)
    write_ground_truth(out / name / "ground_truth", spec.camera, spec.poses, names)
    centres = np.array([p.center for p in spec.poses])
    return {
        "scene": name,
        "description": spec.description,
        "model": spec.camera.colmap_model,
        "params": [float(v) for v in spec.camera.colmap_params],
        "width": width,
        "height": height,
        "fov_deg": {k: round(v, 1) for k, v in spec.camera.fov_deg().items()},
        "num_images": len(names),
        "path_length_m": round(float(np.linalg.norm(np.diff(centres, axis=0), axis=1).sum()), 2),
        "max_baseline_m": round(float(np.max(np.linalg.norm(centres[:, None] - centres[None], axis=2))), 2),
        "seed": seed,
        "supersampling": ss,
        "best_division_fit": division_fit(spec.camera),
    }


def sift_report(scene_dir: Path, work_dir: Path, num_threads: int = 2, cameras=None) -> dict:
    """pycolmap SIFT on a generated scene: keypoints per image and, per pair,
    raw matches, inliers of COLMAP's default verification (no focal prior), and
    matches consistent with the ground truth (angular epipolar error of the true
    rays under the true relative pose below 0.25°). Images in subfolders get a
    camera per folder. ``cameras``: {camera_id: camera with ``unproject``} for
    the true rays (default: the ground truth's COLMAP cameras)."""
    import pycolmap

    gt = pycolmap.Reconstruction(str(scene_dir / "ground_truth"))
    db_path = work_dir / f"{scene_dir.name}.db"
    db_path.unlink(missing_ok=True)
    per_folder = any(p.is_dir() for p in (scene_dir / "images").iterdir())
    mode = pycolmap.CameraMode.PER_FOLDER if per_folder else pycolmap.CameraMode.SINGLE
    pycolmap.extract_features(db_path, scene_dir / "images", camera_mode=mode,
                              extraction_options=pycolmap.FeatureExtractionOptions(num_threads=num_threads),
                              device=pycolmap.Device.cpu)
    pycolmap.match_exhaustive(db_path, matching_options=pycolmap.FeatureMatchingOptions(num_threads=num_threads),
                              device=pycolmap.Device.cpu)
    rays = {cid: (cameras[cid].unproject if cameras else cam.cam_ray_from_img) for cid, cam in gt.cameras.items()}
    gt_images = {im.name: im for im in gt.images.values()}
    with pycolmap.Database.open(db_path) as db:
        images = {im.image_id: im.name for im in db.read_all_images()}
        keypoints = {i: db.read_keypoints(i)[:, :2] for i in images}
        pairs = []
        ids = sorted(images)
        for n, i in enumerate(ids):
            for j in ids[n + 1 :]:
                if not db.exists_matches(i, j):
                    continue
                m = db.read_matches(i, j)
                inliers = len(db.read_two_view_geometry(i, j).inlier_matches)
                im1, im2 = gt_images[images[i]], gt_images[images[j]]
                good = _gt_consistent(rays[im1.camera_id], rays[im2.camera_id], im1, im2,
                                      keypoints[i][m[:, 0]], keypoints[j][m[:, 1]])
                pairs.append({"pair": (images[i], images[j]), "matches": len(m), "verified_inliers": inliers,
                              "gt_consistent": int(good)})
    return {"keypoints": {images[i]: len(k) for i, k in keypoints.items()}, "pairs": pairs}


def _gt_consistent(rays1, rays2, im1, im2, x1, x2, max_deg=0.25) -> int:
    """Matches whose true rays (``rays1(x1)``, ``rays2(x2)``) satisfy the true
    epipolar constraint within ``max_deg`` (angle between a ray and the other
    ray's epipolar plane)."""
    if len(x1) == 0:
        return 0
    rel = im2.cam_from_world() * im1.cam_from_world().inverse()
    R, t = rel.rotation.matrix(), rel.translation
    r1 = rays1(x1) @ R.T
    r2 = rays2(x2)
    normals = np.cross(np.broadcast_to(t, r1.shape), r1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    err = np.degrees(np.abs(np.arcsin(np.clip(np.einsum("ij,ij->i", normals, r2), -1, 1))))
    return int(np.sum(err < max_deg))


def _folder_and_index(name: str) -> tuple:
    """("camC", F) of "camC/frame_FF.jpg", ("", N) of "room_NN.jpg"."""
    path = Path(name)
    return str(path.parent), int("".join(ch for ch in path.stem if ch.isdigit()))


def print_sift_report(report: dict) -> None:
    k = np.array(list(report["keypoints"].values()))
    print(f"  keypoints per image: min {k.min()} median {int(np.median(k))} max {k.max()}")
    folders = sorted({_folder_and_index(n)[0] for n in report["keypoints"]})
    if len(folders) > 1:
        for f in folders:
            kf = np.array([v for n, v in report["keypoints"].items() if _folder_and_index(n)[0] == f])
            print(f"    {f}: min {kf.min()} median {int(np.median(kf))} max {kf.max()}")

    def gap(pair):
        (fa, ia), (fb, ib) = (_folder_and_index(n) for n in pair)
        return abs(ia - ib) if fa == fb else None

    groups = [("1 apart", lambda g: g == 1), ("2 apart", lambda g: g == 2), ("4 apart", lambda g: g == 4),
              ("4-8 apart", lambda g: g is not None and 4 <= g <= 8)]
    if len(folders) > 1:
        groups.append(("across cameras", lambda g: g is None))
    for label, test in groups:
        rows = [p for p in report["pairs"] if test(gap(p["pair"]))]
        if rows:
            for key in ("matches", "verified_inliers", "gt_consistent"):
                v = np.array([p[key] for p in rows])
                print(f"  pairs {label} ({len(rows)}): {key:16s} min {v.min():5d} median {int(np.median(v)):5d} "
                      f"max {v.max():5d} sum {v.sum():6d}")
    v = np.array([p["verified_inliers"] for p in report["pairs"]])
    print(f"  all {len(v)} pairs: verified_inliers >= 100 in {int((v >= 100).sum())}, median {int(np.median(v))}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "example_data",
                    help="output folder (default: the repository's example_data/)")
    ap.add_argument("--scene", choices=SCENES, action="append", help="scene to make (repeatable; default: all)")
    ap.add_argument("--seed", type=int, default=0, help="random seed of textures and sensor noise")
    ap.add_argument("--width", type=int, default=640,
                    help="image width in pixels (intrinsics scale with it; rig_fisheye: square, 0.8 x width)")
    ap.add_argument("--height", type=int, default=480, help="image height in pixels")
    ap.add_argument("--num-images", type=int, default=None,
                    help="images per scene (default 12; rig_fisheye: frames, default 10)")
    ap.add_argument("--ss", type=int, default=3, help="supersampling: ss x ss rays per pixel")
    ap.add_argument("--quiet", action="store_true", help="no progress messages")
    ap.add_argument("--sift-report", action="store_true",
                    help="afterwards, run pycolmap SIFT + exhaustive matching on each scene and print statistics")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO, format="%(message)s")
    infos = [generate(s, args.out, args.seed, args.width, args.height, args.num_images, args.ss)
             for s in (args.scene or SCENES)]
    for info in infos:
        (args.out / info["scene"] / "scene.json").write_text(json.dumps(info, indent=2) + "\n")
    if args.sift_report:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            for info in infos:
                print(info["scene"])
                cams = ({i: c.camera for i, c in enumerate(rig_cameras(info["width"]), start=1)}
                        if info["scene"] == "rig_fisheye" else None)
                print_sift_report(sift_report(args.out / info["scene"], Path(tmp), cameras=cams))
    return 0


if __name__ == "__main__":
    sys.exit(main())
