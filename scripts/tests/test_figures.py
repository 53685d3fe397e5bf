"""Figure 8's direction field and map placement on synthetic data; every figure's titles, and where they are drawn."""
import json
import math
import os

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from arena_experiments import figures
from arena_experiments.figures import _free_at, direction_field, load_world, world_name
from conftest import REPO_ROOT


def test_direction_field_mean_heading_and_radius():
    crumbs = np.array([[10.0, 10.0, 0.0], [10.5, 10.0, math.pi / 2], [30.0, 30.0, math.pi]])
    X, Y, U, V, n = direction_field(crumbs, (0, 33.33, 0, 33.33), spacing=1.0, radius=2.0)
    # only grid points within 2 m of some crumb
    for x, y in zip(X, Y):
        assert min(math.hypot(x - c[0], y - c[1]) for c in crumbs) <= 2.0 + 1e-9
    # a point near both of the first two crumbs averages 0 and pi/2: heading pi/4
    i = np.argmin((X - 10.5) ** 2 + (Y - 10.5) ** 2)
    assert n[i] == 2
    assert math.atan2(V[i], U[i]) == __import__("pytest").approx(math.pi / 4)
    # near the third only: pointing -x
    j = np.argmin((X - 29.5) ** 2 + (Y - 29.5) ** 2)
    assert n[j] == 1 and U[j] < -0.99
    assert np.allclose(U ** 2 + V ** 2, 1.0)


def test_direction_field_empty():
    X, Y, U, V, n = direction_field(np.empty((0, 3)), (0, 10, 0, 10))
    assert len(X) == 0


def test_map_placement_image_top_is_plus_y():
    wd = load_world("easy")
    x0, x1, y0, y1 = wd["extent"]
    assert abs(x1 - 33.33) < 0.01 and abs(y1 - 33.33) < 0.01 and x0 == 0 and y0 == 0
    # the zones are free, the 1-pixel border is not
    assert _free_at(wd, np.array([2.5, 30.8]), np.array([2.5, 30.8])).all()
    assert not _free_at(wd, np.array([0.02]), np.array([10.0])).any()
    # boulder B5 is centred at (14.9, 25.9) (maps/README.md): occupied; its mirror in y is free
    assert not _free_at(wd, np.array([14.9]), np.array([25.9])).any()
    assert _free_at(wd, np.array([14.9]), np.array([33.33 - 25.9])).all()


def test_world_name_is_the_stem_of_a_world_path():
    assert world_name("easy") == "easy"
    assert world_name("maps/hard.yaml") == "hard"
    assert world_name(os.path.join(REPO_ROOT, "maps", "easy.yaml")) == "easy"


def test_figure_titles_name_the_world_not_its_path(tmp_path, monkeypatch):
    # worlds given as absolute paths, as a sweep over world files passes them
    worlds = [os.path.join(REPO_ROOT, "maps", f"{w}.yaml") for w in ("easy", "hard")]
    rows = []
    for w in worlds:
        for controller in ("random", "directed", "ant"):
            for robots in (5, 10):
                for seed in (1, 2):
                    for noise in (0.0, 2.0):
                        trial_dir = f"trials/{world_name(w)}_{controller}_{robots}_{seed}_{noise}"
                        os.makedirs(tmp_path / trial_dir)
                        plt.imsave(tmp_path / trial_dir / "final.png", np.zeros((8, 8, 3)))
                        with open(tmp_path / trial_dir / "crumbs.json", "w") as f:
                            json.dump([[5.0, 5.0, 0.5], [6.0, 5.5, 0.7]], f)
                        rows.append({"world": w, "controller": controller, "robots": robots,
                                     "seed": seed, "noise_variance": noise, "trial_dir": trial_dir,
                                     "deliveries": robots + seed, "time_to_first_goal_s": 12.0,
                                     "random_walk_fraction": 0.1,
                                     "random_walk_frustration_fraction": 0.05,
                                     "random_walk_no_crumbs_fraction": 0.05})
    titles, overlaps = {}, {}
    save = figures._save

    def keep_titles(fig, fdir, name):
        titles[name] = [fig.get_suptitle()] + [
            t for ax in fig.axes for t in [ax.get_title()] + [x.get_text() for x in ax.texts]]
        # where the figure's title and a panel's title are drawn: they must not cover each other
        renderer = fig.canvas.get_renderer()
        fig.draw(renderer)
        top = fig._suptitle.get_window_extent(renderer)
        overlaps[name] = [ax.get_title() for ax in fig.axes if ax.get_title()
                          and ax.title.get_window_extent(renderer).overlaps(top)]
        return save(fig, fdir, name)

    monkeypatch.setattr(figures, "_save", keep_titles)
    out = figures.make_all(pd.DataFrame(rows), worlds, str(tmp_path))
    assert set(titles) == {"fig3_screenshots", "fig4_deliveries", "fig5_first_goal",
                           "fig6_noise_deliveries", "fig7_random_walk", "fig8_direction_field"}
    for name, texts in titles.items():
        for text in texts:
            assert "/" not in text, (name, text)
        panels = [t for t in texts if t.startswith(("easy", "hard"))]
        assert len(panels) >= 2, (name, texts)
    assert not any(overlaps.values()), overlaps
    assert sorted(os.listdir(tmp_path / "figures")).count("fig3_easy_final.png") == 1
    assert set(out["fig3"]["chosen"]) == set(worlds)


def test_a_figure_saved_twice_is_the_same_bytes(tmp_path):
    # figures live in the repo (docs/), so a rerun must not show up as a diff
    blobs = []
    for run in ("a", "b"):
        fig, ax = plt.subplots()
        ax.fill_between([0, 1, 2], [0, 1, 0], clip_on=True)
        ax.set_title("rerun")
        paths = figures._save(fig, str(tmp_path / run), "same")
        blobs.append({ext: open(p, "rb").read() for ext, p in paths.items()})
    assert blobs[0]["svg"] == blobs[1]["svg"]
    assert blobs[0]["png"] == blobs[1]["png"]
    assert b"<dc:date>" not in blobs[0]["svg"]
