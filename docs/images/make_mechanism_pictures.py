"""Pictures of the example mechanisms at home for docs/tutorial.md: docs/images/<model>.png.

Each model file is drawn from its own numbers only: every limb as the polyline through its joint
points (base -> joints -> platform, prismatic joints have no point of their own), the actuated
joints as filled squares, the platform outline through the limbs' platform-side points (the
five-bar's platform is its end pin) and, for spatial mechanisms, the base outline through the
first joint points. Planar models (task within x, y, c) are seen along -z, normal to their plane
of motion (the examples' plane is vertical, gravity -y), the others in a 3D view. Run from anywhere:

    .venv/bin/python docs/images/make_mechanism_pictures.py [MODEL.yaml ...]

(default: the five example models below). Needs numpy, matplotlib and the seapkm package.
"""

from __future__ import annotations

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import seapkm  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
EXAMPLES = ["recupera_torso", "planar_3rrr", "five_bar", "delta_3ruu", "planar_4rrr_redundant"]
COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"]


def limb_polyline(limb: dict) -> tuple[np.ndarray, list[int]]:
    """(m, 3) distinct consecutive joint points of a limb, base to platform, and the indices (into
    those points) of the actuated joints' points (a prismatic joint is drawn mid-way along its
    segment)."""
    points, actuated = [], []
    pending_prismatic = False
    for joint in limb["joints"]:
        if joint["type"] == "revolute":
            p = np.asarray(joint["point"], float)
            if not points or np.linalg.norm(p - points[-1]) > 1e-9:
                points.append(p)
            if joint.get("actuated"):
                actuated.append(("point", len(points) - 1))
            if pending_prismatic:
                actuated.append(("segment", len(points) - 2))
                pending_prismatic = False
        elif joint.get("actuated"):
            pending_prismatic = True
    return np.array(points), actuated


def outline(points: np.ndarray, centre: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """The points ordered by angle about centre in the plane normal to `normal`, closed."""
    if len(points) < 3:
        return points
    n = normal / np.linalg.norm(normal)
    u = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    d = points - centre
    order = np.argsort(np.arctan2(d @ v, d @ u))
    ring = points[order]
    return np.vstack([ring, ring[:1]])


def draw(model_path: str, out_path: str) -> None:
    model = seapkm.load_model(model_path)
    spec = model.spec
    home = model.platform_home
    centre = home[:3, 3]
    planar = model.is_planar
    lines = [limb_polyline(limb) for limb in spec["limbs"]]
    tips = np.array([pts[-1] for pts, _ in lines])
    # distinct platform-side points (the five-bar's limbs all end at one pin)
    tips = np.array([p for i, p in enumerate(tips) if all(np.linalg.norm(p - q) > 1e-9 for q in tips[:i])])
    bases = np.array([pts[0] for pts, _ in lines])

    fig = plt.figure(figsize=(4.8, 4.4) if planar else (5.6, 4.6), dpi=110)
    if planar:
        ax = fig.add_subplot(1, 1, 1)
        proj = lambda p: (np.atleast_2d(p)[:, 0], np.atleast_2d(p)[:, 1])  # noqa: E731
    else:
        ax = fig.add_subplot(1, 1, 1, projection="3d")
        proj = lambda p: (np.atleast_2d(p)[:, 0], np.atleast_2d(p)[:, 1], np.atleast_2d(p)[:, 2])  # noqa: E731

    # platform (and, for spatial mechanisms, base) outlines
    ring = outline(tips, centre, home[:3, 2])
    if len(ring) > 1:
        if planar:
            ax.fill(*proj(ring), color="0.85", zorder=1)
        else:
            from mpl_toolkits.mplot3d.art3d import Poly3DCollection

            ax.add_collection3d(Poly3DCollection([ring[:-1]], facecolor="0.8", edgecolor="none", alpha=0.7))
        ax.plot(*proj(ring), color="0.3", lw=1.6, zorder=2)
    else:
        ax.plot(*proj(centre), "o", ms=9, mfc="white", mec="0.2", mew=1.8, zorder=5)
    if not planar:
        base_ring = outline(bases, bases.mean(axis=0), np.array([0.0, 0.0, 1.0]))
        ax.plot(*proj(base_ring), color="0.55", lw=1.2, ls="--")

    for l, (pts, actuated) in enumerate(lines):
        c = COLORS[l % len(COLORS)]
        ax.plot(*proj(pts), "-o", color=c, lw=2.2, ms=4, label=model.limb_names[l], zorder=3)
        for kind, k in actuated:
            p = pts[k] if kind == "point" else 0.5 * (pts[k] + pts[k + 1])
            ax.plot(*proj(p), "s", color=c, ms=9, mec="black", zorder=4)
    ax.plot(*proj(centre), "+", color="black", ms=10, zorder=6)

    task = ", ".join(model.task)
    extra = " (redundant)" if model.redundant else ""
    ax.set_title(f"{model.name}: task [{task}], {model.n_actuators} actuators{extra}", fontsize=9)
    if planar:
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]  (gravity -y)" if model.gravity[1] < 0 else "y [m]")
        ax.grid(True, lw=0.4, alpha=0.5)
    else:
        allp = np.vstack([np.vstack([p for p, _ in lines]), tips])
        mid = 0.5 * (allp.max(axis=0) + allp.min(axis=0))
        half = 0.5 * (allp.max(axis=0) - allp.min(axis=0)).max()
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=18, azim=-55)
        ax.set_xlabel("x [m]", fontsize=8)
        ax.set_ylabel("y [m]", fontsize=8)
        ax.set_zlabel("z [m]", fontsize=8)
        ax.tick_params(labelsize=7)
    fig.text(0.01, 0.01, "squares: actuated joints;  +: platform frame" + ("" if planar else ";  dashed: base"),
             fontsize=7, color="0.35")
    if planar:
        ax.legend(fontsize=7, loc="upper right", framealpha=0.8)
        fig.tight_layout()
    else:
        fig.legend(fontsize=7, loc="center left", framealpha=0.8)
        fig.subplots_adjust(left=0.12, right=0.95, bottom=0.06, top=0.93)
    tmp = out_path + ".tmp.png"
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp, out_path)


def main(argv: list[str]) -> None:
    paths = argv[1:] or [os.path.join(ROOT, "examples", "models", f"{name}.yaml") for name in EXAMPLES]
    for path in paths:
        name = os.path.splitext(os.path.basename(path))[0]
        out = os.path.join(HERE, f"{name}.png")
        draw(path, out)
        print(f"wrote {os.path.relpath(out)}")


if __name__ == "__main__":
    main(sys.argv)
