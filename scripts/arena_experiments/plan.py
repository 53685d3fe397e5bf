"""The sweeps of the paper's sections 5 (experiment 1) and 6 (experiment 2) as a list of trials.

Experiment 1: random, directed, ant x 5, 10, 15, 20 robots x easy, hard x 12 seeds, noiseless.
Experiment 2: ant x 5, 10, 15, 20 robots x noise variance 0, 1, 2, 4, 8 m^2 x easy, hard x 12 seeds.
Experiment 2's noise-0 cells are experiment 1's Ant cells: one trial serves both.
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field
from typing import Iterable, Sequence

WORLDS = ("easy", "hard")
CONTROLLERS = ("random", "directed", "ant")
GROUP_SIZES = (5, 10, 15, 20)
NOISE_LEVELS = (0.0, 1.0, 2.0, 4.0, 8.0)
SEEDS = tuple(range(1, 13))
WINDOW_S = 120.0  # the paper's "another two minutes" after the first goal
# 600 s for a first goal plus the window (parameters.yaml: time_limit): a trial with a first goal
# by 600 s completes its window; one that does not says window_complete: false and is flagged
TIME_LIMIT_S = 720.0

QUICK_GROUP_SIZES = (5, 10)
QUICK_NOISE_LEVELS = (0.0, 8.0)
QUICK_SEEDS = (1, 2, 3)
QUICK_WINDOW_S = 30.0
QUICK_TIME_LIMIT_S = 150.0

KEY_FIELDS = ("world", "controller", "robots", "noise_variance", "seed", "window_s", "time_limit_s",
              "settings")


def norm_float(x: float) -> float:
    """Floats in keys are rounded so that 8, 8.0 and 8.0000000001 are one key."""
    return round(float(x), 6)


@dataclass(frozen=True)
class Task:
    """One trial. The key is (world, controller, robots, noise, seed) plus the sweep settings
    (window, time limit), so a --quick row never stands in for a full-sweep row."""

    world: str
    controller: str
    robots: int
    noise_variance: float
    seed: int
    window_s: float
    time_limit_s: float
    experiments: tuple = field(default=(), compare=False, hash=False)
    # controller settings away from the defaults (params.normalize): ((name, value), ...)
    settings: tuple = ()
    # more arena-trial arguments (robustness.py's disruptions); not in the key: a sweep that
    # varies them keeps each setting in a results file of its own
    extra_args: tuple = field(default=(), compare=False, hash=False)

    @property
    def key(self) -> tuple:
        return task_key(dataclasses.asdict(self))

    def label(self) -> str:
        extra = f"[{settings_label(self.settings)}]" if self.settings else ""
        return (f"{self.world}/{self.controller}{extra}/r{self.robots}/v{self.noise_variance:g}/s{self.seed}")

    def relative_dir(self) -> str:
        extra = f"{settings_label(self.settings)}/" if self.settings else ""
        return (f"trials/{extra}{self.world}/{self.controller}/r{self.robots:02d}/"
                f"v{self.noise_variance:g}/w{self.window_s:g}/s{self.seed:02d}")

    def to_json(self) -> str:
        d = dataclasses.asdict(self)
        d["experiments"] = list(self.experiments)
        d["settings"] = [list(x) for x in self.settings]
        d["extra_args"] = list(self.extra_args)
        return json.dumps(d, sort_keys=True)

    @staticmethod
    def from_dict(d: dict) -> "Task":
        return Task(world=d["world"], controller=d["controller"], robots=int(d["robots"]),
                    noise_variance=norm_float(d["noise_variance"]), seed=int(d["seed"]),
                    window_s=norm_float(d["window_s"]), time_limit_s=norm_float(d["time_limit_s"]),
                    experiments=tuple(d.get("experiments", ())),
                    settings=settings_key(d.get("settings", ())),
                    extra_args=tuple(d.get("extra_args", ())))


def settings_key(s) -> tuple:
    """((name, value), ...) from a task's or a JSON row's settings."""
    return tuple((str(n), v) for n, v in s)


def settings_label(s) -> str:
    return ",".join(f"{n}={v}" for n, v in s) or "default"


def task_key(d: dict) -> tuple:
    """The resume key of a task or a results row (a dict with the KEY_FIELDS; rows written before
    settings existed have none: the defaults)."""
    return (str(d["world"]), str(d["controller"]), int(d["robots"]), norm_float(d["noise_variance"]),
            int(d["seed"]), norm_float(d["window_s"]), norm_float(d["time_limit_s"]),
            settings_key(d.get("settings", ())))


@dataclass
class SweepSpec:
    worlds: Sequence[str] = WORLDS
    controllers: Sequence[str] = CONTROLLERS
    group_sizes: Sequence[int] = GROUP_SIZES
    noise_levels: Sequence[float] = NOISE_LEVELS
    seeds: Sequence[int] = SEEDS
    window_s: float = WINDOW_S
    time_limit_s: float = TIME_LIMIT_S
    experiments: Sequence[str] = ("exp1", "exp2")
    quick: bool = False
    settings: tuple = ()  # controller settings (a preset), params.normalize form
    preset: str = "paper-figures"
    # every trial's recording (arena-trial's own default); without it the sweep records none and
    # the report reruns its Figure 3 trials with one (replays.py)
    record: bool = False

    @staticmethod
    def make(quick: bool = False, **overrides) -> "SweepSpec":
        if quick:
            spec = SweepSpec(group_sizes=QUICK_GROUP_SIZES, noise_levels=QUICK_NOISE_LEVELS,
                             seeds=QUICK_SEEDS, window_s=QUICK_WINDOW_S,
                             time_limit_s=QUICK_TIME_LIMIT_S, quick=True)
        else:
            spec = SweepSpec()
        for k, v in overrides.items():
            if v is not None:
                setattr(spec, k, v)
        return spec

    def describe(self) -> dict:
        return {"worlds": list(self.worlds), "controllers": list(self.controllers),
                "group_sizes": list(self.group_sizes), "noise_levels": list(self.noise_levels),
                "seeds": list(self.seeds), "window_s": self.window_s,
                "time_limit_s": self.time_limit_s, "experiments": list(self.experiments),
                "quick": self.quick, "preset": self.preset,
                "settings": [list(x) for x in self.settings], "record": self.record}


def build_plan(spec: SweepSpec) -> list[Task]:
    """Every trial of the sweep, each once; a trial used by both experiments lists both."""
    members: dict[tuple, set] = {}
    order: list[tuple] = []

    def add(world, controller, robots, noise, seed, experiment):
        k = (world, controller, int(robots), norm_float(noise), int(seed))
        if k not in members:
            members[k] = set()
            order.append(k)
        members[k].add(experiment)

    if "exp1" in spec.experiments:
        for world in spec.worlds:
            for controller in spec.controllers:
                for n in spec.group_sizes:
                    for seed in spec.seeds:
                        add(world, controller, n, 0.0, seed, "exp1")
    if "exp2" in spec.experiments and "ant" in spec.controllers:
        for world in spec.worlds:
            for n in spec.group_sizes:
                for noise in spec.noise_levels:
                    for seed in spec.seeds:
                        add(world, "ant", n, noise, seed, "exp2")
    from .params import for_controller

    tasks = [Task(world=w, controller=c, robots=n, noise_variance=v, seed=s,
                  window_s=norm_float(spec.window_s), time_limit_s=norm_float(spec.time_limit_s),
                  experiments=tuple(sorted(members[(w, c, n, v, s)])),
                  settings=for_controller(spec.settings, c),
                  extra_args=() if spec.record else ("--no-record",))
             for (w, c, n, v, s) in order]
    # big trials first: the pool's tail is then made of short trials (better load balance)
    tasks.sort(key=lambda t: -t.robots)
    return tasks


def plan_keys(tasks: Iterable[Task]) -> set:
    return {t.key for t in tasks}
