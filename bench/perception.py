"""Benchmark VSL perception on rendered scenes: speed and accuracy.

Speed: median and p90 wall and CPU time of ``perceive_pair`` and
``perceive_scene`` on 640x480 rendered images, single-threaded OpenCV
(``cv2.setNumThreads(1)``), over ``--runs`` calls (default 300) per camera
cycling through the first 20 scenes' pairs: *warm* (the borderline of that
scene's camera pose already found, as in a demonstration's second and later
pairs) and *cold* (found afresh), with the load average. Render time is
measured separately (median ``Simulator.render``).

Accuracy: ``--scenes`` randomized scenes (default 500): 4-8 cubes of random
palette colours, random line offset (+-3 cm) and tilt (+-8 deg), random light
(0.7-1.2); every fifth scene also gets a cube placed on the line (within
5 mm) to exercise straddling. The scripted tutor moves one random cube
across the line. Each scene is judged in both cameras, *clean* (as rendered)
and *noisy* (post image re-rendered after a global lighting change of
x0.55-x1.4, Gaussian pixel noise sigma 6 on both images). A pair is right
when the moved cube's colour and its zone before and after match the ground
truth. Every other cube's perceived zone is also checked: a *silent
misclassification* is a cube given a zone opposite to its true side of the
line; cubes within the margin must be reported as straddling instead.

Run: ``MUJOCO_GL=egl python bench/perception.py [--scenes 500] [--runs 300]
[--json out.json]``. Targets: warm pair <= 3 ms median and <= 5 ms p90 per
camera; moved-object colour and far/near >= 99.5 % clean, >= 98 % noisy; zero
silent misclassification.

``--appearance random [--pairs 1000]`` instead judges pairs from the seeded
appearance-randomized test set (``tests/vsl_sp/perception/appearance.py``:
other table colours, line widths 1-3 cm and tilts, a dark trim along the table
edge, dark or light floor, shadows from a second light, cube sizes +-20 %,
hues off the palette by +-8 degrees, JPEG q70; free, touching, occluding and
hiding placements). Each pair is *right* (moved colour and both zones as in
the truth; cubes fully hidden reported ``occluded``), *refused* (a perception
error) or *silently wrong* (an answer that is not right), tallied by
condition. Speed on those pairs: *warm* (the borderline of that camera pose
and table already found, as in a demonstration's second and later pairs) and
*cold* (found afresh), median and p90 wall and CPU ms, with the load average.
Targets: 0 silent wrong, refusals <= 1 %, touching/occluding >= 99.5 % right,
warm median <= 3 ms and p90 <= 5 ms per camera. ``--only-seeds S [S ...]``
judges just those seeds' pairs and prints each outcome (to reproduce one).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import contextlib
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from sim import CubePose, ObjectSpec, SceneSpec, Simulator, color_names, demonstrate
from vsl_sp.errors import PerceptionError, SceneError
from vsl_sp.perception import CameraModel, ObjectView, perceive_pair, perceive_scene
from vsl_sp.perception.linecache import BorderlineCache

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests.* (the test set)

CAMERAS = ("overhead", "eye")
NOISE_SIGMA = 6.0


@dataclass
class Tally:
    """Accuracy counts of one (camera, condition) cell."""

    pairs: int = 0
    right: int = 0
    errors: Counter[str] = field(default_factory=Counter)
    wrong: list[str] = field(default_factory=list)
    objects: int = 0
    expected: int = 0
    missing: list[str] = field(default_factory=list)
    extra: list[str] = field(default_factory=list)
    silent_wrong: int = 0
    silent_examples: list[str] = field(default_factory=list)
    straddling_reported: int = 0
    true_near_line: int = 0
    position_err_m: list[float] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {
            "pairs": self.pairs,
            "right": self.right,
            "accuracy": self.right / self.pairs if self.pairs else None,
            "errors": dict(self.errors),
            "wrong_examples": self.wrong[:10],
            "objects_checked": self.objects,
            "objects_expected": self.expected,
            "objects_missing": len(self.missing),
            "missing_examples": self.missing[:10],
            "objects_extra": len(self.extra),
            "extra_examples": self.extra[:10],
            "silent_misclassifications": self.silent_wrong,
            "silent_examples": self.silent_examples[:10],
            "straddling_reported": self.straddling_reported,
            "true_within_2cm_of_line": self.true_near_line,
            "moved_position_err_mm_median": (
                1e3 * float(np.median(self.position_err_m)) if self.position_err_m else None
            ),
            "moved_position_err_mm_max": (
                1e3 * float(np.max(self.position_err_m)) if self.position_err_m else None
            ),
        }


def noisy(img: NDArray[np.uint8], rng: np.random.Generator) -> NDArray[np.uint8]:
    """``img`` with Gaussian pixel noise (sigma :data:`NOISE_SIGMA`)."""
    return np.clip(img + rng.normal(0.0, NOISE_SIGMA, img.shape), 0, 255).astype(np.uint8)


def random_spec(seed: int, rng: np.random.Generator) -> SceneSpec:
    """A random scene; every fifth one has an extra cube on the line."""
    colors = list(color_names())
    rng.shuffle(colors)
    n = int(rng.integers(4, 9))
    objects = [ObjectSpec(c) for c in colors[:n]]
    offset = float(rng.uniform(-0.03, 0.03))
    tilt = float(rng.uniform(-8.0, 8.0))
    if seed % 5 == 0:
        # a cube on the line (signed distance within 5 mm), at a y clear of the others
        t = np.radians(tilt)
        y = float(rng.uniform(-0.33, -0.03))
        d = float(rng.uniform(-0.005, 0.005))
        p0 = np.array([0.15 + offset, -0.18])
        direction, normal = np.array([-np.sin(t), np.cos(t)]), np.array([np.cos(t), np.sin(t)])
        s = (y - p0[1] - d * normal[1]) / direction[1]
        x = float(p0[0] + s * direction[0] + d * normal[0])
        extra = colors[n] if n < len(colors) else colors[0]
        objects.insert(0, ObjectSpec(extra, x=x, y=y))
    return SceneSpec(
        tuple(objects),
        seed=seed,
        borderline_offset=offset,
        borderline_tilt_deg=tilt,
        light_scale=float(rng.uniform(0.7, 1.2)),
    )


def check_objects(
    views: tuple[ObjectView, ...], truth: dict[str, CubePose], tally: Tally, label: str
) -> None:
    """Count silent misclassifications (a zone opposite to the cube's true side) and
    cubes not seen (fewer views of a colour than cubes of it)."""
    tally.expected += len(truth)
    for c in {p.color for p in truth.values()}:
        n_true = sum(1 for p in truth.values() if p.color == c)
        n_seen = sum(1 for v in views if v.color == c)
        if n_seen < n_true:
            tally.missing.append(f"{label}: {n_true - n_seen} {c} not seen")
    for c in {v.color for v in views}:
        n_true = sum(1 for p in truth.values() if p.color == c)
        n_seen = sum(1 for v in views if v.color == c)
        if n_seen > n_true:
            tally.extra.append(f"{label}: {n_seen - n_true} {c} too many")
    for v in views:
        same = [p for p in truth.values() if p.color == v.color]
        tally.objects += 1
        if v.straddling:
            tally.straddling_reported += 1
        if not same or v.table is None:
            continue
        tx, ty = v.table
        gt = min(same, key=lambda p: np.hypot(p.xy[0] - tx, p.xy[1] - ty))
        if abs(gt.signed_distance_m) < 0.02:
            tally.true_near_line += 1
        if v.zone is not None and (v.zone.value == "far") != (gt.signed_distance_m > 0):
            tally.silent_wrong += 1
            tally.silent_examples.append(
                f"{label}: {v.color} seen {v.zone.value} at {v.signed_distance:+.4f} m, "
                f"truth {gt.signed_distance_m:+.4f} m"
            )


def judge(
    pre: NDArray[np.uint8],
    post: NDArray[np.uint8],
    cam: CameraModel,
    color: str,
    before: CubePose,
    after: CubePose,
    truth_pre: dict[str, CubePose],
    truth_post: dict[str, CubePose],
    tally: Tally,
    label: str,
) -> None:
    """Perceive one pair and count it right or wrong."""
    tally.pairs += 1
    try:
        obs = perceive_pair(pre, post, cam)
    except PerceptionError as exc:
        tally.errors[exc.code] += 1
        tally.wrong.append(f"{label}: {exc.code}: {exc}")
        return
    m = obs.moved
    for view, gt in ((m.pre, before), (m.post, after)):
        if view.table is not None:
            tally.position_err_m.append(
                float(np.hypot(view.table[0] - gt.xy[0], view.table[1] - gt.xy[1]))
            )
    if m.color == color and m.pre.zone is before.zone and m.post.zone is after.zone:
        tally.right += 1
    else:
        tally.wrong.append(
            f"{label}: saw {m.color} {m.pre.zone} -> {m.post.zone}, truth {color} "
            f"{before.zone} -> {after.zone}"
        )
    check_objects(obs.objects_pre, truth_pre, tally, label + " pre")
    check_objects(obs.objects_post, truth_post, tally, label + " post")


def accuracy(n_scenes: int, seed: int) -> tuple[dict[str, Tally], list[float], list[Any]]:
    """Run the randomized scenes; returns tallies, render times (s) and timing samples."""
    tallies = {f"{c}/{k}": Tally() for c in CAMERAS for k in ("clean", "noisy")}
    render_s: list[float] = []
    samples: list[Any] = []
    skipped = 0
    rng = np.random.default_rng(seed)
    done = 0
    scene_seed = 0
    while done < n_scenes:
        scene_seed += 1
        spec = random_spec(scene_seed, rng)
        try:
            sim = Simulator(spec)
        except SceneError:
            skipped += 1
            continue
        with sim:
            poses = sim.cube_poses()
            movable = [n for n, p in poses.items() if p.zone is not None]
            cube = movable[int(rng.integers(len(movable)))]
            sim.observe("overhead")
            t0 = time.perf_counter()
            pre_eye = sim.render("eye")
            render_s.append(time.perf_counter() - t0)
            try:
                demo = demonstrate(sim, cube, rng=rng, camera="overhead")
            except SceneError:
                skipped += 1
                continue
            t0 = time.perf_counter()
            post_eye = sim.render("eye")
            render_s.append(time.perf_counter() - t0)
            sim.set_light_scale(float(rng.choice([rng.uniform(0.55, 0.8), rng.uniform(1.2, 1.4)])))
            dim = {c: sim.render(c) for c in CAMERAS}
            images = {
                "overhead": (demo.pre_image, demo.post_image),
                "eye": (pre_eye, post_eye),
            }
            for c in CAMERAS:
                cam = sim.camera_model(c)
                pre, post = images[c]
                args = (demo.color, demo.pre, demo.post, demo.poses_pre, demo.poses_post)
                label = f"scene {scene_seed} {c}"
                judge(pre, post, cam, *args[:3], *args[3:], tallies[f"{c}/clean"], label)
                judge(
                    noisy(pre, rng), noisy(dim[c], rng), cam, *args[:3], *args[3:],
                    tallies[f"{c}/noisy"], label + " noisy",
                )  # fmt: skip
                if len(samples) < 40:
                    samples.append((c, pre, post, cam))
        done += 1
        if done % 50 == 0:
            print(f"  {done}/{n_scenes} scenes", file=sys.stderr)
    if skipped:
        print(f"  ({skipped} random specs skipped: no room / tutor refused)", file=sys.stderr)
    return tallies, render_s, samples


def timing_stats(key: str, walls: list[float], cpus: list[float]) -> dict[str, float]:
    """Wall and CPU median and p90 in ms of timed calls (seconds), keyed ``{key}_...``."""
    return {
        f"{key}_ms_median": 1e3 * statistics.median(walls),
        f"{key}_ms_p90": 1e3 * float(np.percentile(walls, 90)),
        f"{key}_cpu_ms_median": 1e3 * statistics.median(cpus),
        f"{key}_cpu_ms_p90": 1e3 * float(np.percentile(cpus, 90)),
    }


def speed(samples: list[Any], runs: int) -> dict[str, float]:
    """Median and 90th-percentile ms per pair and per scene, single-threaded.

    *warm*: the borderline of that scene's camera pose and table already found
    (each sample has its own :class:`BorderlineCache`, filled by one untimed
    call), as in a demonstration's second and later pairs; *cold*: found afresh
    (an empty cache per call). The samples cycle through different scenes, so
    one shared cache would hold another scene's line at every call: that is the
    cold case. Wall time (``perf_counter``) and CPU time of this process
    (``process_time``) are both reported: on a loaded machine the CPU time is
    the better estimate of the uncontended wall time.
    """
    cv2.setNumThreads(1)
    out: dict[str, float] = {}
    for cam_name in CAMERAS:
        cam_samples = [s for s in samples if s[0] == cam_name]
        warm = [BorderlineCache() for _ in cam_samples]
        for (_, pre, post, cam), cache in zip(cam_samples, warm, strict=True):
            with contextlib.suppress(PerceptionError):
                perceive_pair(pre, post, cam, cache=cache)
        for kind in ("pair", "scene", "pair_cold"):
            walls: list[float] = []
            cpus: list[float] = []
            for k in range(runs):
                _, pre, post, cam = cam_samples[k % len(cam_samples)]
                cache = BorderlineCache() if kind == "pair_cold" else warm[k % len(cam_samples)]
                w0, c0 = time.perf_counter(), time.process_time()
                with contextlib.suppress(PerceptionError):
                    if kind == "scene":
                        perceive_scene(pre, cam, cache=cache)
                    else:
                        perceive_pair(pre, post, cam, cache=cache)
                walls.append(time.perf_counter() - w0)
                cpus.append(time.process_time() - c0)
            out.update(timing_stats(f"{cam_name}_{kind}", walls, cpus))
    return out


@dataclass
class AppearanceTally:
    """Outcomes of the appearance-randomized pairs of one condition."""

    pairs: int = 0
    right: int = 0
    refused: Counter[str] = field(default_factory=Counter)
    silent_wrong: int = 0
    examples: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {
            "pairs": self.pairs,
            "right": self.right,
            "refused": dict(self.refused),
            "silent_wrong": self.silent_wrong,
            "examples": self.examples[:10],
        }


def judge_case(case: Any, obs: Any) -> str | None:
    """Why an answer to an appearance case is wrong, or ``None`` if it is right.

    Right: the moved cube's colour and both zones as in the truth, no cube that
    stayed in view reported moved, and every cube the post image hides entirely
    (segmentation truth) reported ``occluded`` with its true zone (a cube showing
    under a quarter of its pixels may be reported either way)."""
    m = obs.moved
    if m.color != case.color or m.pre.zone is not case.before or m.post.zone is not case.after:
        return (
            f"saw {m.color} {m.pre.zone} -> {m.post.zone}, "
            f"truth {case.color} {case.before} -> {case.after}"
        )
    occluded = {v.color: v for v in obs.occluded}
    for name in case.truth_pre:
        if name == case.moved:
            continue
        color = case.truth_pre[name].color
        seen = case.visible_post.get(name, 0) / max(1, case.visible_pre.get(name, 1))
        if name in case.hidden and color not in occluded:
            return f"hidden {color} cube not reported occluded"
        if color in occluded:
            if seen > 0.25:
                return f"{color} reported occluded, {seen:.0%} of it in view"
            if occluded[color].zone is not case.truth_pre[name].zone:
                return f"occluded {color} given zone {occluded[color].zone}"
    return None


def _judge_seed(seed: int) -> list[tuple[int, str, str, list[str], str | None, str]]:
    """Make and judge the cases of one seed: per case ``(seed, camera, outcome,
    condition keys, why, refusal code)`` (none when the seed has no case)."""
    from tests.vsl_sp.perception.appearance import make_cases

    out = []
    for case in make_cases(seed):
        keys = ["all", f"camera={case.camera}", f"placement={case.placement}", *case.conditions]
        if case.hidden:
            keys.append("fully_hidden")
        code = ""
        try:
            obs = perceive_pair(case.pre, case.post, case.camera_model, cache=None)
            why = judge_case(case, obs)
            outcome = "right" if why is None else "wrong"
        except PerceptionError as exc:
            outcome, why, code = "refused", f"{exc.code}: {exc}", exc.code
        if why:
            why = f"seed {seed} {case.camera} {case.placement}: {why[:160]}"
        out.append((seed, case.camera, outcome, keys, why, code))
    return out


def appearance_accuracy(
    n_pairs: int, seed: int, jobs: int = 1
) -> tuple[dict[str, AppearanceTally], dict[str, list[int]], int, list[dict[str, Any]]]:
    """Judge ``n_pairs`` appearance-randomized pairs (seeds from ``seed`` on, in
    ``jobs`` processes); tallies by condition, up to 60 seeds per camera (for
    timing), the number of seeds without a case and every pair not right
    (seed, camera, outcome, conditions, why)."""
    import multiprocessing

    failures: list[dict[str, Any]] = []
    tallies: dict[str, AppearanceTally] = {}
    timing: dict[str, list[int]] = {c: [] for c in CAMERAS}
    skipped = 0
    done = 0
    nxt = seed
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(max(1, jobs)) as pool:
        while done < n_pairs:
            batch = list(range(nxt, nxt + max(1, (n_pairs - done + 1) // 2)))
            nxt += len(batch)
            results = pool.imap(_judge_seed, batch)
            for res in (r for per_seed in results for r in (per_seed or [None])):
                if res is None:
                    skipped += 1
                    continue
                if done >= n_pairs:
                    break
                done += 1
                s, camera, outcome, keys, why, code = res
                if outcome != "right":
                    failures.append(
                        {"seed": s, "camera": camera, "outcome": outcome, "keys": keys, "why": why}
                    )
                for k in keys:
                    t = tallies.setdefault(k, AppearanceTally())
                    t.pairs += 1
                    if outcome == "right":
                        t.right += 1
                    elif outcome == "refused":
                        t.refused[code] += 1
                    else:
                        t.silent_wrong += 1
                    if why and len(t.examples) < 10:
                        t.examples.append(why)
                if len(timing[camera]) < 60:
                    timing[camera].append(s)
                if done % 100 == 0:
                    print(f"  {done}/{n_pairs} pairs", file=sys.stderr)
    return tallies, timing, skipped, failures


def appearance_speed(seeds: dict[str, list[int]], runs: int) -> dict[str, float]:
    """Warm and cold pair times (ms) per camera on appearance cases (made again from
    their seeds), single-threaded, in this process."""
    from tests.vsl_sp.perception.appearance import make_case

    cv2.setNumThreads(1)
    out: dict[str, float] = {}
    for cam_name in CAMERAS:
        made = (make_case(s, camera=cam_name) for s in seeds[cam_name][:30])
        mine = [c for c in made if c is not None]
        if not mine:
            continue
        for mode in ("warm", "cold"):
            walls: list[float] = []
            cpus: list[float] = []
            for k in range(runs):
                c = mine[k % len(mine)]
                cache = BorderlineCache()
                if mode == "warm":  # the line of this camera pose and table already found
                    with contextlib.suppress(PerceptionError):
                        perceive_pair(c.pre, c.post, c.camera_model, cache=cache)
                w0, c0 = time.perf_counter(), time.process_time()
                with contextlib.suppress(PerceptionError):
                    perceive_pair(c.pre, c.post, c.camera_model, cache=cache)
                walls.append(time.perf_counter() - w0)
                cpus.append(time.process_time() - c0)
            out.update(timing_stats(f"{cam_name}_{mode}", walls, cpus))
    return out


def appearance_seeds(seeds: list[int]) -> int:
    """``--appearance random --only-seeds S...``: judge the pairs of these seeds only
    (to reproduce a failure) and print each one's outcome and conditions."""
    for s in seeds:
        res = _judge_seed(s)
        if not res:
            print(f"seed {s}: no case")
        for _, camera, outcome, keys, why, _ in res:
            print(f"seed {s} {camera}: {outcome} {why or ''}  [{', '.join(keys[1:])}]")
    return 0


def print_speed(
    times: dict[str, float],
    kinds: tuple[tuple[str, str], ...],
    load_before: tuple[float, float, float],
    load_after: tuple[float, float, float],
) -> None:
    """The speed table: per camera and ``(key, label)`` kind, wall and CPU median and p90
    (kinds absent from ``times`` are skipped), then the load average around the timing."""
    width = max(16, 4 + max(len(c) for c in CAMERAS) + max(len(label) for _, label in kinds))
    head = f"{'wall med':>10s}{'wall p90':>10s}{'cpu med':>10s}{'cpu p90':>10s}"
    print(f"{'speed ms':{width}s}{head}")
    for c in CAMERAS:
        for kind, label in kinds:
            key = f"{c}_{kind}"
            if f"{key}_ms_median" not in times:
                continue
            print(
                f"{c + ' ' + label:{width}s}{times[f'{key}_ms_median']:>10.2f}"
                f"{times[f'{key}_ms_p90']:>10.2f}{times[f'{key}_cpu_ms_median']:>10.2f}"
                f"{times[f'{key}_cpu_ms_p90']:>10.2f}"
            )
    print(
        "load average (1/5/15 min) before timing "
        + "/".join(f"{x:.2f}" for x in load_before)
        + ", after "
        + "/".join(f"{x:.2f}" for x in load_after)
        + f" on {os.cpu_count()} CPUs"
    )


def appearance_main(args: argparse.Namespace) -> int:
    """``--appearance random``: accuracy by condition and speed on the test set."""
    t_start = time.perf_counter()
    tallies, seeds, skipped, failures = appearance_accuracy(
        max(1, args.pairs), args.seed, args.jobs
    )
    load_before = os.getloadavg()
    times = appearance_speed(seeds, args.runs) if args.runs > 0 else {}
    load_after = os.getloadavg()
    wall = time.perf_counter() - t_start
    print(
        f"appearance-randomized perception: {args.pairs} pairs from seed {args.seed} "
        f"({skipped} seeds without a case, {args.jobs} processes), "
        f"{args.runs} timed runs per camera and mode"
    )
    print(f"{'condition':24s}{'pairs':>7s}{'right':>7s}{'right %':>9s}{'refused':>9s}"
          f"{'refused %':>10s}{'silent wrong':>14s}  refusals")  # fmt: skip
    order = sorted(tallies, key=lambda k: (k != "all", not k.startswith("camera"),
                                           not k.startswith("placement"), k))  # fmt: skip
    for k in order:
        t = tallies[k]
        ref = sum(t.refused.values())
        print(
            f"{k:24s}{t.pairs:>7d}{t.right:>7d}{100.0 * t.right / t.pairs:>8.2f}%{ref:>9d}"
            f"{100.0 * ref / t.pairs:>9.2f}%{t.silent_wrong:>14d}  {dict(t.refused) or ''}"
        )
    print_speed(times, (("warm", "warm"), ("cold", "cold")), load_before, load_after)
    for f in failures:
        print(f"  {f['outcome']}: {f['why']}")
    print(f"wall time {wall:.0f} s")
    if args.json:
        payload = {
            "pairs": args.pairs,
            "seed": args.seed,
            "runs": args.runs,
            "skipped_seeds": skipped,
            "accuracy": {k: t.as_dict() for k, t in tallies.items()},
            "not_right": failures,
            **{k: round(v, 4) for k, v in times.items()},
            "load_before": load_before,
            "load_after": load_after,
            "wall_s": round(wall, 1),
        }
        with open(args.json, "w") as fh:
            json.dump(payload, fh, indent=2)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=500, help="randomized scenes (default 500)")
    parser.add_argument("--runs", type=int, default=300, help="timed calls per camera (>= 200)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="PATH", help="also write the figures as JSON")
    parser.add_argument(
        "--appearance",
        choices=["random"],
        help="judge the appearance-randomized test set instead of the project's own scenes",
    )
    parser.add_argument("--pairs", type=int, default=1000, help="appearance pairs (default 1000)")
    parser.add_argument(
        "--jobs", type=int, default=1, help="processes making appearance pairs (default 1)"
    )
    parser.add_argument(
        "--only-seeds",
        metavar="SEED",
        type=int,
        nargs="+",
        help="with --appearance: judge only these seeds' pairs and print each outcome",
    )
    args = parser.parse_args(argv)
    if args.appearance and args.only_seeds:
        return appearance_seeds(args.only_seeds)
    if args.appearance:
        return appearance_main(args)

    t_start = time.perf_counter()
    tallies, render_s, samples = accuracy(max(1, args.scenes), args.seed)
    load_before = os.getloadavg()
    times = speed(samples, max(1, args.runs))
    load_after = os.getloadavg()
    wall = time.perf_counter() - t_start

    print(f"perception benchmark: {args.scenes} scenes, {args.runs} timed runs per camera")
    kinds = (("pair", "pair warm"), ("pair_cold", "pair cold"), ("scene", "scene warm"))
    print_speed(times, kinds, load_before, load_after)
    print(f"render (median, one 640x480 image): {1e3 * statistics.median(render_s):.1f} ms")
    print(f"{'':16s}{'pairs':>7s}{'right':>7s}{'accuracy':>10s}{'silent wrong':>14s}"
          f"{'straddling':>12s}{'unseen':>8s}{'extra':>7s}{'pos mm med/max':>16s}"
          "  errors")  # fmt: skip
    for key, t in tallies.items():
        acc = 100.0 * t.right / t.pairs if t.pairs else float("nan")
        print(
            f"{key:16s}{t.pairs:>7d}{t.right:>7d}{acc:>9.2f}%{t.silent_wrong:>14d}"
            f"{t.straddling_reported:>12d}{len(t.missing):>8d}{len(t.extra):>7d}"
            f"{1e3 * float(np.median(t.position_err_m or [np.nan])):>9.1f} /"
            f"{1e3 * float(np.max(t.position_err_m or [np.nan])):>5.1f}"
            f"  {dict(t.errors) or ''}"
        )
    for t in tallies.values():
        for w in t.wrong[:5]:
            print(f"  wrong: {w}")
        for w in t.missing[:3]:
            print(f"  unseen: {w}")
        for w in t.extra[:3]:
            print(f"  extra: {w}")
        for w in t.silent_examples[:5]:
            print(f"  SILENT MISCLASSIFICATION: {w}")
    print(f"wall time {wall:.0f} s")
    if args.json:
        payload = {
            "scenes": args.scenes,
            "runs": args.runs,
            "seed": args.seed,
            **{k: round(v, 4) for k, v in times.items()},
            "load_before": load_before,
            "load_after": load_after,
            "render_ms_median": round(1e3 * statistics.median(render_s), 2),
            "accuracy": {k: t.as_dict() for k, t in tallies.items()},
            "wall_s": round(wall, 1),
            "python": platform.python_version(),
            "opencv": cv2.__version__,
            "machine": platform.machine(),
        }
        with open(args.json, "w") as fh:
            json.dump(payload, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
