"""The paper's Figures 3-8 from the sweep's data (matplotlib, Agg), each as PNG and SVG."""
from __future__ import annotations

import json
import math
import os
import shutil

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .analysis import CONTROLLER_LABEL, exp1, exp2  # noqa: E402
from .trial import REPO_ROOT, world_path  # noqa: E402

COLORS = {"random": "#7f7f7f", "directed": "#1f77b4", "ant": "#d62728"}
MARKERS = {"random": "s", "directed": "o", "ant": "^"}
SIZE_CMAP = plt.get_cmap("viridis")


def _save(fig, fdir: str, name: str) -> dict:
    os.makedirs(fdir, exist_ok=True)
    paths = {}
    for ext in ("png", "svg"):
        p = os.path.join(fdir, f"{name}.{ext}")
        if ext == "png":
            fig.savefig(p, dpi=120, bbox_inches="tight")
        else:  # no date, fixed element ids: a rerun gives the same bytes
            with plt.rc_context({"svg.hashsalt": name}):
                fig.savefig(p, bbox_inches="tight", metadata={"Date": None})
        paths[ext] = p
    plt.close(fig)
    return paths


def _panels(worlds, height=3.8):
    # constrained: the panels' titles keep clear of the figure's title
    fig, axes = plt.subplots(1, len(worlds), figsize=(5.2 * len(worlds), height), squeeze=False,
                             sharey=True, layout="constrained")
    return fig, axes[0]


def _size_colors(sizes):
    sizes = sorted(sizes)
    if len(sizes) == 1:
        return {sizes[0]: SIZE_CMAP(0.3)}
    return {n: SIZE_CMAP(0.1 + 0.8 * i / (len(sizes) - 1)) for i, n in enumerate(sizes)}


def world_name(world: str) -> str:
    """A world as a figure names it: "easy" for "easy", "maps/easy.yaml" or any path to it."""
    return os.path.splitext(os.path.basename(world))[0] if world.endswith(".yaml") else world


def load_world(world: str, repo_root: str = REPO_ROOT) -> dict:
    """The world file's map image, scale and zones (for Figure 8)."""
    import yaml

    path = world_path(world, repo_root)
    with open(path) as f:
        w = yaml.safe_load(f)
    m = w["map"]
    image = os.path.join(os.path.dirname(path), m["image"])
    img = mpimg.imread(image)
    res = float(m.get("resolution_m", 0.1))
    ox, oy = (m.get("origin_m") or [0.0, 0.0])[:2]
    h, wd = img.shape[:2]
    zones = [(z.get("name", ""), z["min_m"], z["max_m"]) for z in w.get("zones", [])]
    return {"image": img, "image_path": image, "extent": (ox, ox + wd * res, oy, oy + h * res),
            "resolution": res, "zones": zones}


# ---------------------------------------------------------------- Figure 3

def pick_typical_trial(df: pd.DataFrame, world: str, out_root: str) -> pd.Series | None:
    """A typical Ant trial of the world: noiseless, the largest group size, deliveries nearest the
    cell median (ties: the lowest seed), among trials whose final.png exists."""
    d = exp1(df)
    d = d[(d["world"] == world) & (d["controller"] == "ant")]
    if d.empty:
        return None
    d = d[d["trial_dir"].map(lambda t: isinstance(t, str) and
                             os.path.exists(os.path.join(out_root, t, "final.png")))]
    if d.empty:
        return None
    d = d[d["robots"] == d["robots"].max()]
    med = d["deliveries"].median()
    d = d.assign(_dist=(d["deliveries"] - med).abs()).sort_values(["_dist", "seed"])
    return d.iloc[0]


def figure3(df, worlds, out_root, fdir) -> dict:
    fig, axes = plt.subplots(1, len(worlds), figsize=(5.5 * len(worlds), 5.8), squeeze=False)
    chosen = {}
    for ax, w in zip(axes[0], worlds):
        ax.axis("off")
        row = pick_typical_trial(df, w, out_root)
        if row is None:
            ax.text(0.5, 0.5, f"{world_name(w)}: no Ant trial with a final.png", ha="center",
                    va="center")
            continue
        src = os.path.join(out_root, row["trial_dir"], "final.png")
        os.makedirs(fdir, exist_ok=True)
        shutil.copyfile(src, os.path.join(fdir, f"fig3_{world_name(w)}_final.png"))
        ax.imshow(mpimg.imread(src))
        ax.set_title(f"{world_name(w)}: Ant, {int(row['robots'])} robots, seed {int(row['seed'])}, "
                     f"deliveries: {int(row['deliveries'])}", fontsize=9)
        chosen[w] = {"trial_dir": row["trial_dir"], "robots": int(row["robots"]),
                     "seed": int(row["seed"]), "deliveries": int(row["deliveries"])}
    fig.suptitle("Figure 3: typical Ant trials at the end of the window (light dashes: crumbs)")
    return {"paths": _save(fig, fdir, "fig3_screenshots"), "chosen": chosen}


# ---------------------------------------------------------------- Figures 4 and 5

def figure4(df, worlds, fdir) -> dict:
    d = exp1(df)
    fig, axes = _panels(worlds)
    for ax, w in zip(axes, worlds):
        for c in ("random", "directed", "ant"):
            g = d[(d["world"] == w) & (d["controller"] == c)].groupby("robots")["deliveries"]
            if g.ngroups == 0:
                continue
            m, s = g.mean(), g.std(ddof=1).fillna(0.0)
            ax.errorbar(m.index, m.values, yerr=s.values, label=CONTROLLER_LABEL[c], color=COLORS[c],
                        marker=MARKERS[c], capsize=4)
        ax.set_title(world_name(w))
        ax.set_xlabel("robots")
        ax.set_xticks(sorted(d["robots"].dropna().unique()))
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"units delivered in the window (mean ± sd)")
    axes[0].legend()
    fig.suptitle("Figure 4: resource transported vs group size")
    return {"paths": _save(fig, fdir, "fig4_deliveries")}


def figure5(df, worlds, fdir) -> dict:
    d = exp1(df)
    fig, axes = _panels(worlds)
    for ax, w in zip(axes, worlds):
        for c in ("directed", "ant"):
            sel = d[(d["world"] == w) & (d["controller"] == c)]
            if sel.empty:
                continue
            g = sel.groupby("robots")["time_to_first_goal_s"]
            m, s, k, n = g.mean(), g.std(ddof=1).fillna(0.0), g.count(), g.size()
            ax.errorbar(m.index, m.values, yerr=s.values, label=CONTROLLER_LABEL[c],
                        color=COLORS[c], marker=MARKERS[c], capsize=4)
            for x in n.index:
                if k[x] < n[x]:
                    ax.annotate(f"{k[x]}/{n[x]} reached", (x, m[x] if not math.isnan(m[x]) else 0),
                                textcoords="offset points", xytext=(4, 6), fontsize=7,
                                color=COLORS[c])
        ax.set_title(world_name(w))
        ax.set_xlabel("robots")
        ax.set_xticks(sorted(d["robots"].dropna().unique()))
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("time for the first robot to reach the goal, s")
    axes[0].legend(loc="upper right")
    fig.suptitle("Figure 5: start-up time vs group size (trials that reached the goal)")
    return {"paths": _save(fig, fdir, "fig5_first_goal")}


# ---------------------------------------------------------------- Figures 6 and 7

def _legend_below(fig, ax):
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="upper center", ncol=len(handles), frameon=False,
                   bbox_to_anchor=(0.5, -0.01))


def _by_noise(ax, d, column, sizes, colors, offset=True, ls="-", label_sizes=True, err=True):
    noises = sorted(d["noise_variance"].dropna().unique())
    span = (max(noises) - min(noises)) if len(noises) > 1 else 1.0
    for i, n in enumerate(sizes):
        sel = d[d["robots"] == n]
        if sel.empty:
            continue
        g = sel.groupby("noise_variance")[column]
        m, s = g.mean(), g.std(ddof=1).fillna(0.0)
        dx = (i - (len(sizes) - 1) / 2) * 0.012 * span if offset else 0.0
        kw = dict(color=colors[n], marker="o", ls=ls, label=f"{n} robots" if label_sizes else None)
        if err:
            ax.errorbar(m.index + dx, m.values, yerr=s.values, capsize=3, **kw)
        else:
            ax.plot(m.index + dx, m.values, **kw)
    ax.set_xticks(noises)
    ax.set_xlabel("localization noise variance, m²")
    ax.grid(alpha=0.3)


def figure6(df, worlds, fdir) -> dict:
    d = exp2(df)
    sizes = sorted(d["robots"].dropna().unique().astype(int))
    colors = _size_colors(sizes)
    fig, axes = _panels(worlds)
    for ax, w in zip(axes, worlds):
        _by_noise(ax, d[d["world"] == w], "deliveries", sizes, colors)
        ax.set_title(world_name(w))
    axes[0].set_ylabel("units delivered in the window (mean ± sd)")
    _legend_below(fig, axes[0])
    fig.suptitle("Figure 6: Ant's success vs localization noise and group size")
    return {"paths": _save(fig, fdir, "fig6_noise_deliveries")}


def figure7(df, worlds, fdir) -> dict:
    d = exp2(df)
    sizes = sorted(d["robots"].dropna().unique().astype(int))
    colors = _size_colors(sizes)
    split = (d["random_walk_frustration_fraction"].notna().any()
             and d["random_walk_no_crumbs_fraction"].notna().any())
    rows = [("random_walk_fraction", "all RandomWalk")]
    if split:
        rows += [("random_walk_frustration_fraction", "… latched by Frustration"),
                 ("random_walk_no_crumbs_fraction", "… no crumb nearby")]
    fig, axes = plt.subplots(len(rows), len(worlds), figsize=(5.2 * len(worlds), 3.3 * len(rows)),
                             squeeze=False, sharex=True, layout="constrained")
    for r, (col, what) in enumerate(rows):
        for ax, w in zip(axes[r], worlds):
            _by_noise(ax, d[d["world"] == w], col, sizes, colors)
            if r == 0:
                ax.set_title(world_name(w))
            if r < len(rows) - 1:
                ax.set_xlabel("")
        axes[r][0].set_ylabel(f"fraction of time\n{what}")
        ymax = max(a.get_ylim()[1] for a in axes[r])
        for a in axes[r]:
            a.set_ylim(0, min(1.05, max(ymax, 0.05)))
    _legend_below(fig, axes[0][0])
    fig.suptitle("Figure 7: time in RandomWalk vs localization noise and group size (Ant)")
    return {"paths": _save(fig, fdir, "fig7_random_walk"), "split": bool(split)}


# ---------------------------------------------------------------- Figure 8

def direction_field(crumbs: np.ndarray, extent, spacing: float = 1.0, radius: float = 2.0):
    """Local average crumb heading on a regular grid: at each grid point the circular mean of the
    headings of the crumbs within `radius` (what an Ant robot there would follow). Returns
    (X, Y, U, V, count) for the grid points with at least one crumb."""
    x0, x1, y0, y1 = extent
    xs = np.arange(x0 + spacing / 2, x1, spacing)
    ys = np.arange(y0 + spacing / 2, y1, spacing)
    X, Y = np.meshgrid(xs, ys)
    P = np.stack([X.ravel(), Y.ravel()], axis=1)
    if len(crumbs) == 0:
        e = np.empty(0)
        return e, e, e, e, e
    C = np.asarray(crumbs, dtype=float)[:, :3]
    d2 = ((P[:, None, :] - C[None, :, :2]) ** 2).sum(axis=2)
    near = d2 <= radius * radius
    s = (near * np.sin(C[None, :, 2])).sum(axis=1)
    c = (near * np.cos(C[None, :, 2])).sum(axis=1)
    count = near.sum(axis=1)
    keep = count > 0
    ang = np.arctan2(s[keep], c[keep])
    return P[keep, 0], P[keep, 1], np.cos(ang), np.sin(ang), count[keep]


def _free_at(wd, X, Y):
    """True where the map pixel under (X, Y) is free (white)."""
    img = wd["image"]
    grey = img if img.ndim == 2 else img[..., :3].mean(axis=2)
    x0, _, _, y1 = wd["extent"]
    res = wd["resolution"]
    col = np.clip(((X - x0) / res).astype(int), 0, grey.shape[1] - 1)
    row = np.clip(((y1 - Y) / res).astype(int), 0, grey.shape[0] - 1)  # image top = +y
    g = grey[row, col]
    return g > (0.5 if g.dtype.kind == "f" else 127)


def _crumbs_of(out_root, trial_dir):
    p = os.path.join(out_root, trial_dir, "crumbs.json")
    if not os.path.exists(p):
        return None
    with open(p) as f:
        data = json.load(f)
    if isinstance(data, dict):  # tolerate {"crumbs": [...]}
        data = data.get("crumbs", [])
    arr = np.asarray([c[:3] for c in data], dtype=float).reshape(-1, 3)
    return arr


def figure8(df, worlds, out_root, fdir, chosen3: dict, radius=2.0, spacing=1.0,
            repo_root=REPO_ROOT) -> dict:
    """From the Figure-3 trial's crumbs.json (crumbs alive at the end), else the Ant trial of the
    world with the most crumbs alive at the end."""
    fig, axes = plt.subplots(1, len(worlds), figsize=(6.2 * len(worlds), 5.8), squeeze=False,
                             layout="constrained")
    info = {}
    for ax, w in zip(axes[0], worlds):
        wd = load_world(w, repo_root)
        ax.imshow(wd["image"], cmap="gray", vmin=0, vmax=1, extent=wd["extent"], origin="upper",
                  interpolation="nearest")
        for name, lo, hi in wd["zones"]:
            ax.add_patch(plt.Rectangle(lo, hi[0] - lo[0], hi[1] - lo[1], fill=False,
                                       ec={"home": "green", "goal": "red"}.get(name, "orange"),
                                       lw=1.5))
        crumbs, source = None, None
        if w in chosen3:
            crumbs = _crumbs_of(out_root, chosen3[w]["trial_dir"])
            source = chosen3[w]
        if crumbs is None or len(crumbs) == 0:
            best = None
            d = exp1(df)
            for _, r in d[(d["world"] == w) & (d["controller"] == "ant")].iterrows():
                cr = _crumbs_of(out_root, r["trial_dir"])
                if cr is not None and (best is None or len(cr) > len(best[0])):
                    best = (cr, {"trial_dir": r["trial_dir"], "robots": int(r["robots"]),
                                 "seed": int(r["seed"])})
            if best is not None:
                crumbs, source = best
        if crumbs is None:
            ax.set_title(f"{world_name(w)}: no crumbs.json in any Ant trial", fontsize=9)
            info[w] = {"crumbs": 0, "source": None}
            ax.set_axis_off()
            continue
        X, Y, U, V, cnt = direction_field(crumbs, wd["extent"], spacing, radius)
        if len(X):  # no arrows on obstacles: keep the grid points on free pixels
            free = _free_at(wd, X, Y)
            X, Y, U, V, cnt = X[free], Y[free], U[free], V[free], cnt[free]
        if len(X):
            q = ax.quiver(X, Y, U, V, np.log1p(cnt), cmap="autumn", angles="xy", scale_units="xy",
                          scale=1.0 / (0.8 * spacing), width=0.004, pivot="middle")
            cb = fig.colorbar(q, ax=ax, fraction=0.046, pad=0.02)
            cb.set_label("log(1 + crumbs within radius)")
        ax.set_xlim(wd["extent"][0], wd["extent"][1])
        ax.set_ylim(wd["extent"][2], wd["extent"][3])
        ax.set_title(f"{world_name(w)}: {len(crumbs)} crumbs (Ant, {source['robots']} robots, seed "
                     f"{source['seed']}); {spacing:g} m grid, {radius:g} m radius", fontsize=9)
        ax.set_xlabel("x, m")
        ax.set_ylabel("y, m")
        info[w] = {"crumbs": int(len(crumbs)), "grid_points_with_crumbs": int(len(X)),
                   "source": source}
    fig.suptitle("Figure 8: direction field — local average crumb heading on a regular grid")
    return {"paths": _save(fig, fdir, "fig8_direction_field"), "info": info}


def make_all(df, worlds, out_root, repo_root=REPO_ROOT) -> dict:
    fdir = os.path.join(out_root, "figures")
    out = {}
    out["fig3"] = figure3(df, worlds, out_root, fdir)
    out["fig4"] = figure4(df, worlds, fdir)
    out["fig5"] = figure5(df, worlds, fdir)
    out["fig6"] = figure6(df, worlds, fdir)
    out["fig7"] = figure7(df, worlds, fdir)
    out["fig8"] = figure8(df, worlds, out_root, fdir, out["fig3"]["chosen"], repo_root=repo_root)
    return out
