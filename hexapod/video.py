"""The robot's walk as a video, rendered from a saved log (never from inside the
simulation loop, so a replay is the walk, frame for frame, however often it is made).

Each frame: the two body halves as boxes, each leg as sticks through its joints, the
feet coloured by contact (the foot sensor's reading), the terrain's cells near the
robot, a time stamp and the gait; the camera follows the body. matplotlib draws (one
figure, its artists updated per frame), imageio-ffmpeg encodes H.264; without ffmpeg,
Pillow writes a GIF.
"""

from __future__ import annotations

import json
import os
import secrets
import tempfile
import zipfile
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from .params import GAIT_NAMES, Params
from .sim.regions import SURFACES
from .sim.stability import CONTACT_N
from .sim.terrain import Terrain

VIEW = 0.35  # m: half the width of the view around the body
SWING, STANCE = "#d62728", "#2ca02c"


def load_log(path):
    """(log arrays, params, terrain, metadata) from a walk's log.npz or its directory.
    FileNotFoundError for none; ValueError naming the file for one that is damaged, is no
    zip of arrays, or holds malformed settings. Pickled objects are never loaded."""
    path = Path(path)
    if path.is_dir():
        path = path / "log.npz"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such log (a walk writes log.npz in its --out)")
    try:
        z = np.load(path, allow_pickle=False)
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise ValueError("one array, not a walk's archive of them")
        with z:
            log = {k: z[k] for k in z.files if k != "meta"}
            meta = json.loads(str(z["meta"])) if "meta" in z.files else {}
    except (OSError, EOFError, zipfile.BadZipFile, zlib.error) as e:
        raise ValueError(f"{path}: damaged or not a walk's log ({type(e).__name__})") from None
    except ValueError as e:  # numpy's own words would suggest allow_pickle: never
        why = "it holds pickled objects, never loaded" if "pickle" in str(e) else str(e)
        raise ValueError(f"{path}: not a walk's log ({why})") from None
    try:
        walk = meta.get("walk", {})
        params = Params(**walk["params"]) if "params" in walk else Params()
        t = walk.get("terrain", {})
        terrain = Terrain(
            **{
                k: tuple(v) if isinstance(v, list) else v  # type: ignore[arg-type]
                for k, v in t.items()
            }
        )
    except (AttributeError, TypeError, ValueError) as e:
        raise ValueError(f"{path}: its settings (meta) are malformed ({e})") from None
    if "skeleton" not in log or not np.isfinite(log["skeleton"]).any():
        raise ValueError(
            f"{path}: the log has no simulated skeleton to draw (a walk "
            "recorded by an older version, or on a real robot)"
        )
    return log, params, terrain, meta


def _box(pose, size):
    """The six faces of a box (size: x, y, z extents) at a 3x4 pose [R | centre]."""
    R, c = pose[:, :3], pose[:, 3]
    h = np.asarray(size) / 2
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    w = c + (corners * h) @ R.T
    faces = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [w[list(f)] for f in faces]


def _cells_near(terrain, x, y, r):
    """Top and side faces, and their colours, of the raised cells (or the meshed
    ground's triangles) within r of (x, y)."""
    if terrain.meshed:
        faces, colours, top = [], [], max(terrain.top(), 1e-9)
        for name, v, tri in terrain.meshes():
            centre = v[tri].mean(axis=1)
            near = tri[(np.abs(centre[:, 0] - x) < r) & (np.abs(centre[:, 1] - y) < r)]
            rgb = np.array(SURFACES[name].colour if name in SURFACES else (1.0, 0.95, 0.85))
            faces += list(v[near])
            colours += [tuple(rgb * s) for s in 0.7 + 0.3 * v[near][:, :, 2].mean(axis=1) / top]
        return faces, colours
    c = terrain.cells()
    if not len(c):
        return [], []
    near = c[(np.abs(c[:, 0] - x) < r) & (np.abs(c[:, 1] - y) < r)]
    faces, shades = [], []
    a = terrain.cell / 2
    for cx, cy, h in near:
        x0, x1, y0, y1 = cx - a, cx + a, cy - a, cy + a
        faces.append(np.array([[x0, y0, h], [x1, y0, h], [x1, y1, h], [x0, y1, h]]))
        shades.append(0.55 + 0.4 * h / terrain.max_height)
        for p, q in (
            ((x0, y0), (x1, y0)),
            ((x1, y0), (x1, y1)),
            ((x1, y1), (x0, y1)),
            ((x0, y1), (x0, y0)),
        ):
            faces.append(np.array([[*p, 0], [*q, 0], [*q, h], [*p, h]]))
            shades.append(0.4 + 0.3 * h / terrain.max_height)
    return faces, _tones(shades)


def _tones(shades):
    """The ground's warm greys, one per shade 0..1."""
    return [(s, s * 0.95, s * 0.85) for s in shades]


def _obstacles_near(terrain, x, y, r):
    """Faces and shades of the obstacles within r of (x, y): boxes, and posts as
    octagonal prisms."""
    faces, shades = [], []
    for o in terrain.obstacle_list():
        if abs(o.x - x) > r + o.radius or abs(o.y - y) > r + o.radius:
            continue
        if o.kind == "box":
            c, s = np.cos(o.yaw), np.sin(o.yaw)
            pose = np.array([[c, -s, 0, o.x], [s, c, 0, o.y], [0, 0, 1, o.h / 2]])
            faces += _box(pose, (o.sx, o.sy, o.h))
            shades += [0.45] * 6
        else:
            a = np.linspace(0, 2 * np.pi, 9)
            ring = np.stack([o.x + o.sx * np.cos(a), o.y + o.sx * np.sin(a)], axis=1)
            faces.append(np.column_stack([ring[:-1], np.full(8, o.h)]))
            shades.append(0.4)
            for p, q in zip(ring[:-1], ring[1:]):
                faces.append(np.array([[*p, 0], [*q, 0], [*q, o.h], [*p, o.h]]))
                shades.append(0.3)
    return faces, shades


def frames_of(log, dt, fps):
    """Log rows to show: real time at fps (every dt-step row whose time has come)."""
    n = len(log["t"])
    return np.unique(np.round(np.arange(0.0, n * dt, 1.0 / fps) / dt).astype(int).clip(0, n - 1))


def render_with_bar(log, params, terrain, out, title="", quiet=False):
    """render() with a progress bar on stderr (none when `quiet` or stderr is no
    terminal); returns the video's path."""
    from tqdm import tqdm

    with tqdm(total=1, desc="video", unit="frame", disable=quiet or None, leave=False) as bar:

        def progress(done, total):
            bar.total = total
            bar.update(done - bar.n)

        return render(log, params, terrain, out, title=title, progress=progress)


VIDEO_SUFFIXES = (".mp4", ".gif")


def check_video_path(out):
    """ValueError, before any frame is drawn, for a video path that cannot be written:
    another suffix than .mp4 or .gif, a directory, or a place where no file can be made
    (tried: a missing or read-only directory says so here, not after the rendering)."""
    out = Path(out)
    if out.suffix.lower() not in VIDEO_SUFFIXES:
        raise ValueError(f"{out}: a video is .mp4 or .gif")
    if out.is_dir():
        raise ValueError(f"{out}: is a directory")
    try:
        with tempfile.NamedTemporaryFile(dir=out.parent or ".", prefix=".", suffix=out.suffix):
            pass
    except OSError as e:
        raise ValueError(f"{out}: cannot write there ({e.strerror})") from None


def render(log, params, terrain, out, fps=25, size=(960, 720), title="", progress=None):
    """Write the video `out` (.mp4, or .gif); returns its path (a .gif if no ffmpeg). It is
    drawn into a temporary file beside `out` and renamed onto it only when complete: an
    interrupted rendering leaves what was there before."""
    check_video_path(out)
    out = Path(out)
    # a name of its own beside `out` (not mkstemp's: its file would keep mode 0600)
    tmp = out.parent / f".{out.stem}-{os.getpid()}-{secrets.token_hex(4)}{out.suffix}"
    try:
        done = _draw(log, params, terrain, tmp, fps, size, title, progress)
        final = out.with_suffix(done.suffix)
        os.replace(done, final)
        return final
    finally:
        for leftover in {tmp, tmp.with_suffix(".gif")}:
            leftover.unlink(missing_ok=True)


def _draw(log, params, terrain, out, fps, size, title, progress):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    rows = frames_of(log, params.dt, fps)
    writer, out = _writer(out, fps)
    dpi = 100
    fig = plt.figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
    ax: Any = fig.add_axes((0, 0, 1, 1), projection="3d", computed_zorder=False)
    ax.set_proj_type("persp", focal_length=0.5)
    ax.view_init(elev=24, azim=-62)
    ax.set_box_aspect((1, 1, 0.45))
    ax.set_axis_off()
    # drawn in this order (the robot is always above the ground it stands on)
    floor = Poly3DCollection(
        [], facecolor=(0.93, 0.92, 0.88), edgecolor="0.35", linewidth=0.3, zorder=0
    )
    ax.add_collection3d(floor)
    (trail,) = ax.plot([], [], [], color="#888888", lw=1.0, ls="--", zorder=0.5)
    # a fine mesh's edges would hide its faces
    edge = 0.3 if terrain.kind in ("rough", "smooth") else 0.05
    cells = Poly3DCollection([], edgecolor="0.35", linewidth=edge, zorder=1)
    ax.add_collection3d(cells)
    body = Poly3DCollection(
        [], facecolor="#4a6fa5", edgecolor="#1d2f4a", linewidth=0.8, alpha=0.95, zorder=3
    )
    ax.add_collection3d(body)
    legs = [
        ax.plot([], [], [], color="#222222", lw=2.5, solid_capstyle="round", zorder=2)[0]
        for _ in range(6)
    ]
    feet = ax.scatter([], [], [], s=60, depthshade=False, zorder=4)
    stamp = fig.text(0.02, 0.96, "", fontsize=13, family="monospace", va="top")
    fig.text(0.02, 0.90, title, fontsize=11, va="top")
    fig.text(
        0.98, 0.03, "feet: green = contact, red = in the air", fontsize=10, ha="right", color="0.3"
    )
    half = (params.body_width, params.body_length / 2, params.body_height)
    skel, halves, forces, centre = log["skeleton"], log["halves"], log["forces"], log["body"]
    last_cells = None
    try:
        for n, k in enumerate(rows):
            cx, cy, cz = centre[k]
            cell_key = (round(cx / terrain.cell), round(cy / terrain.cell))
            if cell_key != last_cells:  # the terrain under the view, when the view moves on
                last_cells = cell_key
                faces, colours = _cells_near(terrain, cx, cy, VIEW - terrain.cell / 2)
                more, tones = _obstacles_near(terrain, cx, cy, VIEW)
                faces, colours = faces + more, colours + _tones(tones)
                v = VIEW
                square = [[cx - v, cy - v, 0], [cx + v, cy - v, 0], [cx + v, cy + v, 0]]
                square.append([cx - v, cy + v, 0])
                # outdoors the mesh is everywhere: a floor would show under a raised one
                floor.set_verts([] if terrain.regions() else [np.array(square)])
                cells.set_verts(faces)
                cells.set_facecolor(colours)
            body.set_verts(_box(halves[k, 0], half) + _box(halves[k, 1], half))
            for i, line in enumerate(legs):
                line.set_data_3d(*skel[k, i].T)
            f = skel[k, :, 3]
            feet._offsets3d = (f[:, 0], f[:, 1], f[:, 2])
            contact = np.nan_to_num(forces[k], nan=0.0) > CONTACT_N
            feet.set_color([STANCE if c else SWING for c in contact])
            trail.set_data_3d(centre[: k + 1, 0], centre[: k + 1, 1], np.zeros(k + 1))
            ax.set_xlim(cx - VIEW, cx + VIEW)
            ax.set_ylim(cy - VIEW, cy + VIEW)
            ax.set_zlim(0.0, 0.9 * VIEW)
            stamp.set_text(
                f"t = {log['t'][k]:6.2f} s   p = {int(log['period'][k])} "
                f"({GAIT_NAMES.get(int(log['period'][k]), '-')})"
            )
            fig.canvas.draw()
            rgba = fig.canvas.buffer_rgba()  # type: ignore[attr-defined]  # Agg's canvas
            writer.append_data(np.asarray(rgba)[:, :, :3])
            if progress is not None:
                progress(n + 1, len(rows))
    finally:
        writer.close()
        plt.close(fig)
    return out


def _writer(out, fps):
    import imageio.v2 as imageio

    if out.suffix.lower() != ".gif":
        try:
            import imageio_ffmpeg  # noqa: F401  (brings its own ffmpeg binary)

            return imageio.get_writer(
                out,
                fps=fps,
                codec="libx264",
                quality=7,
                macro_block_size=8,
                ffmpeg_log_level="error",
            ), out
        except ImportError:
            out = out.with_suffix(".gif")
    return imageio.get_writer(out, mode="I", duration=1000 / fps, loop=0), out
