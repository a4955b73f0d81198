"""Service throughput and latency against a real ``vsl-sp serve`` on loopback.

Starts ``vsl-sp serve`` on a free loopback port with a fresh SQLite file in a
temporary directory (primitive teaching off), prepares a learned task and a
3-cube scene through the API, then for 1, 4 and 16 concurrent clients sends
a bounded number of requests of each kind and reports requests per second and
p50/p99 latency (milliseconds):

* ``demonstration``: ``POST /tasks/{id}/demonstrations`` with one operation
  (two VGA PNGs rendered by the tutor): decode, perceive, relearn the shared
  domain and the task, store;
* ``plan_observation``: ``POST /tasks/{id}/plans`` for 3 cubes from a given
  observation PNG: perceive, ground, Fast Downward, validate, write files, store;
* ``plan_scene``: the same from ``scene_id``: the server also renders the scene's
  camera (one scene: its renders are serialized on its own thread).

Every response must be 201; any other status counts as an error (reported,
and the script exits 1 if there is any).

Usage: ``python bench/service.py [--requests 48] [--clients 1 4 16] [--workers 1] [--json PATH]``.

Executions as jobs (``--jobs``, issue #9): ``vsl-sp serve`` with RQ on Redis
(``--redis-url``, db 1 by default) and ``vsl-sp worker`` processes; every
execution is the three-step "pull in order" plan on its own 3-cube scene.

* ``/health`` and plan (``POST /tasks/{id}/plans`` from a scene) p50/p99, idle
  (``--idle-plans`` plans) and while two executions run (two workers; ``--busy-rounds``
  rounds of two executions started together, measured while both run). Each plan
  request also reports the server's CPU time during it (its planner child
  included) and the time its threads spent runnable but waiting for a CPU
  (``/proc/<pid>/task/*/schedstat``): a slower plan with the same CPU time and a
  longer wait is contention, not extra work;
* executions per minute with 1 and with 2 workers (``--executions`` submitted
  at once, until the last has finished), and their ratio;
* event latency: from the worker storing an event (its ``at``, the moment a
  step finished for ``step_finished``) to an SSE client reading it (same clock);
* video overhead: the executor's wall time (``wall_s`` of the report) with and
  without recording, alternating (``--video-pairs`` pairs), one worker: the ratio of
  the medians (and of the means).

Every phase also reports the load average at its end (figures measured under load are
upper bounds). ``--embedded`` measures the same with no broker: the embedded worker pool
of ``vsl-sp serve`` (``VSL_SP_LOCAL_WORKERS`` 1 or 2, the server restarted to change it,
each pool process started by one unmeasured execution first).

Usage: ``python bench/service.py --jobs [--embedded] [--executions 3] [--idle-plans 20]
[--busy-rounds 3] [--video-pairs 4] [--redis-url URL] [--json PATH]``.
``memory`` reports the server's RSS per live scene (``--scenes`` scenes each
built, observed and moved by the tutor, after a warm-up scene) and its RSS
every ``--mark-every`` (200) of ``--mixed`` seeded mixed requests (new scenes
beyond the live-scene limit, observations, tutor moves, rollouts, plans, reads), and
the growth after the first mark (the warm-up); a 5xx is an error. With
``--tracemalloc`` it runs the app in this process instead (``--only memory``
implied) and prints the largest growths of Python allocations between the
warm-up mark and the last one. ``idle`` reports ``/health`` p50/p99 with no idle connection and with
``--idle`` idle ones open (half silent, half a partial request head), and how
many of those the server has closed 12 s later.

Usage: ``python bench/service.py [--only throughput memory idle] [--requests 48]
[--clients 1 4 16] [--workers 1] [--scenes 8] [--mixed 1000] [--mark-every 200]
[--tracemalloc] [--idle 500] [--json PATH]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import httpx

from services.local import spawn, spawn_serve, start_serve, stop, wait_for_health


def start_server(tmp: Path, workers: int) -> tuple[subprocess.Popen[bytes], str]:
    """``vsl-sp serve`` on a free loopback port; returns the process and its URL."""
    try:
        return start_serve(tmp, workers=workers, database_url=f"sqlite:///{tmp / 'bench.db'}")
    except RuntimeError as exc:
        raise SystemExit(str(exc)) from exc


def stop_server(proc: subprocess.Popen[bytes]) -> None:
    """Terminate the server's process group (it was started in its own session)."""
    stop(proc, timeout_s=30)


def _post(c: httpx.Client, url: str, body: dict[str, Any]) -> dict[str, Any]:
    r = c.post(url, json=body)
    if r.status_code not in (200, 201):
        raise SystemExit(f"setup request {url} failed: {r.status_code} {r.text[:300]}")
    out: dict[str, Any] = r.json()
    return out


def prepare(url: str) -> dict[str, Any]:
    """A learned task, a 3-cube scene, its observation, one tutor operation."""
    with httpx.Client(base_url=url, timeout=120) as c:
        task = _post(c, "/tasks", {"name": "keep all near"})["id"]
        cubes = [{"color": "orange", "zone": "far"}, {"color": "green", "zone": "near"}]
        sid = _post(c, "/scenes", {"objects": cubes, "seed": 1})["id"]
        move = _post(c, f"/scenes/{sid}/tutor", {"action": "pull", "object": "orange"})
        op = {"action": "pull", "pre_png": move["pre_png"], "post_png": move["post_png"]}
        _post(c, f"/tasks/{task}/demonstrations", {"operations": [op]})
        bench_task = _post(c, "/tasks", {"name": "bench demonstrations"})["id"]
        three = [
            {"color": "orange", "zone": "far"},
            {"color": "green", "zone": "near"},
            {"color": "yellow", "zone": "far"},
        ]
        scene3 = _post(c, "/scenes", {"objects": three, "seed": 2})["id"]
        png = c.get(f"/scenes/{scene3}/observation").content
        import base64

        return {
            "task": task,
            "demo_task": bench_task,
            "operation": op,
            "scene3": scene3,
            "observation": base64.b64encode(png).decode(),
        }


def run_level(
    url: str, clients: int, n_requests: int, make: Callable[[], tuple[str, dict[str, Any]]]
) -> dict[str, Any]:
    """``n_requests`` requests from ``clients`` threads; latency stats in ms."""
    latencies: list[float] = []
    errors: list[str] = []
    lock = threading.Lock()
    counter = iter(range(n_requests))

    def worker() -> None:
        with httpx.Client(base_url=url, timeout=300) as c:
            while True:
                with lock:
                    i = next(counter, None)
                if i is None:
                    return
                path, body = make()
                t = time.perf_counter()
                try:
                    r = c.post(path, json=body)
                    ok = r.status_code == 201
                    why = f"{r.status_code} {r.text[:200]}"
                except httpx.HTTPError as exc:
                    ok, why = False, repr(exc)
                dt = time.perf_counter() - t
                with lock:
                    latencies.append(dt)
                    if not ok:
                        errors.append(why)

    threads = [threading.Thread(target=worker) for _ in range(clients)]
    t0 = time.perf_counter()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    wall = time.perf_counter() - t0
    ms = sorted(x * 1000 for x in latencies)
    p99 = ms[min(len(ms) - 1, max(0, round(0.99 * len(ms)) - 1))]
    return {
        "clients": clients,
        "requests": len(ms),
        "errors": len(errors),
        "first_error": errors[0] if errors else None,
        "rps": len(ms) / wall,
        "p50_ms": statistics.median(ms),
        "p99_ms": p99,
        "wall_s": wall,
    }


# ----------------------------------------------------------------- executions as jobs
def _pct(xs: list[float], q: float) -> float:
    ms = sorted(xs)
    return ms[min(len(ms) - 1, max(0, round(q * len(ms)) - 1))] if ms else float("nan")


def _stats(xs: list[float]) -> dict[str, float]:
    return {"n": len(xs), "p50_ms": _pct(xs, 0.5), "p99_ms": _pct(xs, 0.99)}


class _Jobs:
    """The service, its workers and a learned "pull in order" task.

    ``redis_url``: RQ with ``vsl-sp worker`` processes; ``None``: the embedded
    pool of ``vsl-sp serve`` (restarted with ``VSL_SP_LOCAL_WORKERS`` to change
    the number of workers).
    """

    def __init__(self, tmp: Path, redis_url: str | None, database_url: str | None = None) -> None:
        self.tmp = tmp
        self.embedded = redis_url is None
        self.env = {
            **os.environ,
            "VSL_SP_DATABASE_URL": database_url or f"sqlite:///{tmp / 'jobs.db'}",
            "VSL_SP_ARTIFACTS_DIR": str(tmp / "artifacts"),
            "VSL_SP_BROKER_URL": redis_url or "",
            "VSL_SP_LOCAL_WORKERS": "1",
            "VSL_SP_TEACH_DEMOS_PER_SKILL": "12",
            "VSL_SP_TEACH_SEED": "1",
        }
        if redis_url is not None:
            from redis import Redis
            from rq import Queue

            from services.jobs.queue import RQ_QUEUE

            Queue(RQ_QUEUE, connection=Redis.from_url(redis_url)).empty()
        self.workers: list[subprocess.Popen[bytes]] = []
        self.n_local = 1
        self._serve()
        self.task = _post(self.c, "/tasks", {"name": "pull in order"})["id"]
        sid = _post(self.c, "/scenes", {"objects": self._cubes(), "seed": 21})["id"]
        ops = []
        for color in ("orange", "green", "yellow"):
            m = _post(self.c, f"/scenes/{sid}/tutor", {"action": "pull", "object": color})
            ops.append({"action": "pull", "pre_png": m["pre_png"], "post_png": m["post_png"]})
        _post(self.c, f"/tasks/{self.task}/demonstrations", {"operations": ops})
        self.plan_scene = self.scene()

    @staticmethod
    def _cubes() -> list[dict[str, Any]]:
        return [{"color": c, "zone": "far"} for c in ("green", "yellow", "orange")]

    def scene(self) -> str:
        return str(_post(self.c, "/scenes", {"objects": self._cubes(), "seed": 41})["id"])

    def plan(self, scene: str) -> str:
        return str(_post(self.c, f"/tasks/{self.task}/plans", {"scene_id": scene})["id"])

    def _serve(self) -> None:
        self.serve, self.url = spawn_serve(["--log-level", "warning"], env=self.env, cwd=self.tmp)
        if not wait_for_health(self.serve, self.url, timeout_s=300):
            raise SystemExit("vsl-sp serve did not start")
        self.c = httpx.Client(base_url=self.url, timeout=600)

    def set_workers(self, n: int) -> None:
        if self.embedded:  # restart with n pool processes, and start them (one job each)
            if n != self.n_local:
                self.c.close()
                stop(self.serve)
                self.env["VSL_SP_LOCAL_WORKERS"] = str(n)
                self.n_local = n
                self._serve()
            for eid in [self.start(record_video=False) for _ in range(n)]:
                self.wait(eid)
            return
        while len(self.workers) > n:
            stop(self.workers.pop())
        while len(self.workers) < n:
            worker = spawn(["worker", "--log-level", "warning"], env=self.env, cwd=self.tmp)
            self.workers.append(worker)
        time.sleep(8.0)  # let them import MuJoCo and connect

    def start(self, record_video: bool = True) -> str:
        scene = self.scene()
        body = {"scene_id": scene, "record_video": record_video}
        r = self.c.post(f"/plans/{self.plan(scene)}/executions", json=body)
        if r.status_code != 202:
            raise SystemExit(f"execution not queued: {r.status_code} {r.text[:300]}")
        return str(r.json()["id"])

    def follow(self, eid: str, lat: dict[str, list[float]]) -> threading.Thread:
        """Read the execution's SSE stream in a thread, recording each event's latency (ms)."""
        from datetime import datetime

        def run() -> None:
            connected = time.time()
            with (
                httpx.Client(base_url=self.url, timeout=600) as c,
                c.stream("GET", f"/executions/{eid}/events") as r,
            ):
                for line in r.iter_lines():
                    if line.startswith("data: "):
                        got = time.time()
                        data = json.loads(line[6:])
                        at = datetime.fromisoformat(data["at"]).timestamp()
                        if at >= connected:  # live, not replayed from before the client came
                            lat.setdefault(data["type"], []).append((got - at) * 1000)

        th = threading.Thread(target=run, daemon=True)
        th.start()
        return th

    def wait(self, eid: str) -> dict[str, Any]:
        while True:
            body = self.c.get(f"/executions/{eid}", params={"wait": 300}).json()
            if body["status"] not in ("queued", "running"):
                return dict(body)

    def close(self) -> None:
        self.c.close()
        for w in self.workers:
            stop(w)
        stop(self.serve)


def _load() -> list[float]:
    """The machine's 1, 5 and 15 minute load averages (timings under load are upper bounds)."""
    return [round(x, 2) for x in os.getloadavg()]


def _timed(c: httpx.Client, method: str, path: str, **kw: Any) -> float:
    t = time.perf_counter()
    r = c.request(method, path, **kw)
    if r.status_code >= 300:
        raise SystemExit(f"{method} {path}: {r.status_code} {r.text[:200]}")
    return (time.perf_counter() - t) * 1000


_TICK = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100


def _cpu_ms(pid: int) -> float:
    """CPU time of process ``pid``, its reaped children (the planner) included, ms (Linux)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return float("nan")
    fields = stat[stat.rfind(")") + 2 :].split()
    return 1000 * sum(int(x) for x in fields[11:15]) / _TICK  # utime stime cutime cstime


def _queue_wait_ms(pid: int) -> float:
    """Time the threads of ``pid`` spent runnable but waiting for a CPU, summed, ms (Linux)."""
    total = 0
    try:
        tids = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return float("nan")
    for tid in tids:
        try:
            total += int(Path(f"/proc/{pid}/task/{tid}/schedstat").read_text().split()[1])
        except (OSError, IndexError, ValueError):
            continue
    return total / 1e6


class _Plans:
    """Plan requests, each with the server's CPU time and run-queue wait during it."""

    def __init__(self, j: _Jobs, path: str, body: dict[str, Any]) -> None:
        self.j, self.path, self.body = j, path, body
        self.wall: list[float] = []
        self.cpu: list[float] = []
        self.wait: list[float] = []

    def one(self) -> None:
        pid = self.j.serve.pid
        cpu, wait = _cpu_ms(pid), _queue_wait_ms(pid)
        self.wall.append(_timed(self.j.c, "POST", self.path, json=self.body))
        self.cpu.append(_cpu_ms(pid) - cpu)
        self.wait.append(_queue_wait_ms(pid) - wait)

    def stats(self) -> dict[str, float]:
        return {
            **_stats(self.wall),
            "server_cpu_p50_ms": _pct(self.cpu, 0.5),
            "server_queue_wait_p50_ms": _pct(self.wait, 0.5),
        }


def _throughput(j: _Jobs, n: int, lat: dict[str, list[float]]) -> dict[str, Any]:
    t0 = time.perf_counter()
    ids = [j.start() for _ in range(n)]
    threads = [j.follow(i, lat) for i in ids]
    reports = [j.wait(i) for i in ids]
    wall = time.perf_counter() - t0
    for th in threads:
        th.join(30)
    ok = sum(r["status"] == "succeeded" for r in reports)
    per_minute = 60 * n / wall
    return {
        "executions": n,
        "succeeded": ok,
        "wall_s": wall,
        "per_minute": per_minute,
        "load": _load(),
    }


def bench_jobs(args: argparse.Namespace) -> dict[str, Any]:
    """The figures of issue #9 (see the module docstring)."""
    out: dict[str, Any] = {}
    lat: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory(prefix="vsl-sp-bench-jobs-") as d:
        j = _Jobs(Path(d), None if args.embedded else args.redis_url, args.database_url)
        out["queue"] = "embedded pool" if args.embedded else "rq"
        try:
            plan_body = {"scene_id": j.plan_scene}
            plan_path = f"/tasks/{j.task}/plans"
            _timed(j.c, "POST", plan_path, json=plan_body)  # warm-up
            idle_h = [_timed(j.c, "GET", "/health") for _ in range(200)]
            idle_p = _Plans(j, plan_path, plan_body)
            for _ in range(args.idle_plans):
                idle_p.one()
            out["idle"] = {"health": _stats(idle_h), "plan": idle_p.stats(), "load": _load()}

            j.set_workers(2)
            busy_h: list[float] = []
            busy_p = _Plans(j, plan_path, plan_body)
            for _ in range(args.busy_rounds):  # two executions at once, measured while both run
                ids = [j.start(), j.start()]
                threads = [j.follow(i, lat) for i in ids]
                while True:
                    states = [j.c.get(f"/executions/{i}").json()["status"] for i in ids]
                    if any(s not in ("queued", "running") for s in states):
                        break  # one has ended: no longer two running
                    if states.count("running") < 2:
                        time.sleep(0.05)
                        continue
                    busy_h += [_timed(j.c, "GET", "/health") for _ in range(10)]
                    busy_p.one()
                for i in ids:
                    if j.wait(i)["status"] != "succeeded":
                        raise SystemExit(f"execution {i} did not succeed")
                for th in threads:
                    th.join(30)
            out["two_running"] = {
                "health": _stats(busy_h),
                "plan": busy_p.stats(),
                "rounds": args.busy_rounds,
                "load": _load(),
            }

            j.set_workers(1)
            one = _throughput(j, args.executions, lat)
            j.set_workers(2)
            two = _throughput(j, args.executions + 1, lat)
            out["throughput"] = {
                "one_worker": one,
                "two_workers": two,
                "ratio": two["per_minute"] / one["per_minute"],
            }

            j.set_workers(1)
            walls: dict[bool, list[float]] = {True: [], False: []}
            frames = []
            for k in range(2 * args.video_pairs):
                on = k % 2 == 0
                report = j.wait(j.start(record_video=on))
                walls[on].append(float(report["wall_s"]))
                if on and report.get("video"):
                    frames.append(report["video"]["frames"] / max(report["motion_s"], 1e-9))
            med_on = statistics.median(walls[True])
            med_off = statistics.median(walls[False])
            out["video"] = {
                "wall_s_on": walls[True],
                "wall_s_off": walls[False],
                "overhead": med_on / med_off - 1.0,
                "overhead_of_means": statistics.mean(walls[True]) / statistics.mean(walls[False])
                - 1.0,
                "frames_per_motion_s": frames,
                "load": _load(),
            }
            out["event_latency"] = {k: _stats(v) for k, v in sorted(lat.items())}
            out["event_latency_all"] = _stats([x for v in lat.values() for x in v])
        finally:
            j.close()
    return out


def _print_jobs(r: dict[str, Any]) -> None:
    print(f"queue: {r['queue']}")
    for phase in ("idle", "two_running"):
        h, p = r[phase]["health"], r[phase]["plan"]
        print(
            f"{phase:12s} /health p50={h['p50_ms']:6.1f} p99={h['p99_ms']:6.1f} ms (n={h['n']})  "
            f"plan p50={p['p50_ms']:7.1f} p99={p['p99_ms']:7.1f} ms (n={p['n']}; server CPU "
            f"p50 {p['server_cpu_p50_ms']:.0f} ms, its threads waiting for a CPU p50 "
            f"{p['server_queue_wait_p50_ms']:.0f} ms)  load {r[phase]['load']}"
        )
    ratio = r["two_running"]["plan"]["p50_ms"] / r["idle"]["plan"]["p50_ms"]
    cpu = r["two_running"]["plan"]["server_cpu_p50_ms"] / r["idle"]["plan"]["server_cpu_p50_ms"]
    print(f"plan p50 while two executions run / idle: {ratio:.2f} (server CPU per plan: {cpu:.2f})")
    t = r["throughput"]
    for k in ("one_worker", "two_workers"):
        x = t[k]
        print(
            f"{k:12s} {x['executions']} executions ({x['succeeded']} succeeded) in "
            f"{x['wall_s']:.1f} s: {x['per_minute']:.2f}/min  load {x['load']}"
        )
    print(f"2 workers / 1 worker: {t['ratio']:.2f}")
    nan = {"n": 0, "p50_ms": float("nan"), "p99_ms": float("nan")}
    e = r["event_latency"].get("step_finished", nan)
    a = r["event_latency_all"]
    print(
        f"event latency step_finished p50={e['p50_ms']:.1f} p99={e['p99_ms']:.1f} ms "
        f"(n={e['n']}); all events p50={a['p50_ms']:.1f} p99={a['p99_ms']:.1f} ms (n={a['n']})"
    )
    print(
        "  p99 by event: "
        + ", ".join(
            f"{k} {v['p99_ms']:.0f} (n={v['n']})" for k, v in sorted(r["event_latency"].items())
        )
    )
    v = r["video"]
    print(
        f"video overhead on wall time (medians of {len(v['wall_s_on'])} + "
        f"{len(v['wall_s_off'])} runs): {100 * v['overhead']:+.1f}% (of the means "
        f"{100 * v['overhead_of_means']:+.1f}%; on {v['wall_s_on']}, off {v['wall_s_off']}); "
        f"frames per robot second {[round(f, 1) for f in v['frames_per_motion_s']]}  "
        f"load {v['load']}"
    )


def rss_mb(pid: int) -> float:
    """Resident set size of process ``pid`` and all its descendants, MB (from /proc)."""
    total = 0.0
    todo = [pid]
    while todo:
        p = todo.pop()
        try:
            with open(f"/proc/{p}/status") as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        total += int(line.split()[1]) / 1024
            with open(f"/proc/{p}/task/{p}/children") as f:
                todo.extend(int(c) for c in f.read().split())
        except (FileNotFoundError, ProcessLookupError):
            continue
    return total


def _percentile(ms: list[float], q: float) -> float:
    ms = sorted(ms)
    return ms[min(len(ms) - 1, max(0, round(q * len(ms)) - 1))]


def bench_memory(
    url: str,
    pid: int,
    n_scenes: int,
    n_mixed: int,
    mark_every: int = 200,
    client: Any = None,
    trace: bool = False,
) -> dict[str, Any]:
    """RSS per live scene (built, observed, one tutor move) and RSS through mixed requests.

    The mixed requests (seeded) rotate over new scenes (so live scenes are evicted
    and rebuilt), ground truth, observations, tutor moves, rollouts, plans (a task
    learned from one pull; 422 where its colour is already near is fine) and health.
    RSS is taken every ``mark_every`` mixed requests; the first ``mark_every``
    are the warm-up, and ``rss_growth_after_warmup_mb`` is the last mark less the
    first after it. ``client``: an httpx-like client to use instead of one on
    ``url`` (the in-process app of ``--tracemalloc``); ``trace``: take a
    tracemalloc snapshot at each mark and report the largest growths of Python
    allocations between the warm-up mark and the last one.
    """
    import random
    import tracemalloc

    out: dict[str, Any] = {}
    cubes = [{"color": "orange", "zone": "far"}, {"color": "green", "zone": "near"}]
    with client if client is not None else httpx.Client(base_url=url, timeout=300) as c:

        def scene(seed: int) -> str:
            sid: str = _post(c, "/scenes", {"objects": cubes, "seed": seed})["id"]
            return sid

        first = scene(1000)  # warm-up: the process's one GL context and first scene
        c.get(f"/scenes/{first}/observation")
        move = _post(c, f"/scenes/{first}/tutor", {"action": "pull", "object": "orange"})
        # A learned task to plan in the mix (and a first plan, warming the planners up).
        task = _post(c, "/tasks", {"name": "memory bench"})["id"]
        op = {"action": "pull", "pre_png": move["pre_png"], "post_png": move["post_png"]}
        _post(c, f"/tasks/{task}/demonstrations", {"operations": [op]})
        _post(c, f"/tasks/{task}/plans", {"scene_id": scene(1001)})
        base = rss_mb(pid)
        ids = []
        for k in range(n_scenes):
            sid = scene(2000 + k)
            c.get(f"/scenes/{sid}/observation")
            _post(c, f"/scenes/{sid}/tutor", {"action": "pull", "object": "orange"})
            ids.append(sid)
        after = rss_mb(pid)
        out["rss_warm_mb"] = base
        out["rss_after_scenes_mb"] = after
        out["live_scenes_added"] = n_scenes
        out["rss_per_live_scene_mb"] = (after - base) / n_scenes
        print(
            f"memory: RSS {base:.0f} MB warm, {after:.0f} MB with {n_scenes} more live scenes"
            f" -> {out['rss_per_live_scene_mb']:.1f} MB per live scene",
            flush=True,
        )
        skill = c.get("/skills").json()
        rollout = skill[0]["name"] if skill else None
        rng = random.Random(0)
        marks: list[tuple[int, float]] = [(0, rss_mb(pid))]
        snapshots: list[Any] = []
        statuses: dict[int, int] = {}
        for i in range(1, n_mixed + 1):
            x = rng.random()
            sid = rng.choice(ids)
            if x < 0.05:
                sid = scene(3000 + i)
                ids.append(sid)
                r = c.get(f"/scenes/{sid}")
            elif x < 0.08:
                body = {"action": rng.choice(["pull", "push"]), "object": "orange"}
                r = c.post(f"/scenes/{sid}/tutor", json=body)
            elif x < 0.30:
                cam = rng.choice(["overhead", "eye"])
                r = c.get(f"/scenes/{sid}/observation", params={"camera": cam})
            elif x < 0.55:
                r = c.get(f"/scenes/{sid}")
            elif x < 0.65 and rollout is not None:
                r = c.post(f"/skills/{rollout}/rollout", json={"dt": 0.01})
            elif x < 0.75:
                r = c.post(f"/tasks/{task}/plans", json={"scene_id": sid})
            else:
                r = c.get("/health")
            statuses[r.status_code] = statuses.get(r.status_code, 0) + 1
            if i % max(1, mark_every) == 0 or i == n_mixed:
                marks.append((i, rss_mb(pid)))
                traced = ""
                if trace:
                    snapshots.append(tracemalloc.take_snapshot())
                    heap = tracemalloc.get_traced_memory()[0] / 2**20
                    own = tracemalloc.get_tracemalloc_memory() / 2**20
                    traced = f", Python heap {heap:.1f} MB (tracemalloc's own {own:.0f} MB in RSS)"
                print(
                    f"memory: after {i:5d} mixed requests RSS {marks[-1][1]:.0f} MB{traced}",
                    flush=True,
                )
        out["mixed_requests"] = n_mixed
        out["rss_marks_mb"] = marks
        if len(marks) >= 3:
            out["rss_growth_after_warmup_mb"] = marks[-1][1] - marks[1][1]
            print(
                f"memory: RSS growth after the warm-up ({marks[1][0]} requests): "
                f"{out['rss_growth_after_warmup_mb']:+.1f} MB",
                flush=True,
            )
        if len(snapshots) >= 2:
            stats = snapshots[-1].compare_to(snapshots[0], "traceback")
            top = [st for st in stats if st.size_diff > 0][:8]
            out["tracemalloc_growth"] = [
                {
                    "kib": round(st.size_diff / 1024, 1),
                    "count": st.count_diff,
                    "where": [str(f) for f in st.traceback[-3:]],
                }
                for st in top
            ]
            print(
                f"memory: largest Python allocation growths from request {marks[1][0]} "
                f"to {marks[-1][0]}:"
            )
            for row in out["tracemalloc_growth"]:
                print(
                    f"  {row['kib']:+9.1f} KiB {row['count']:+6d} blocks  "
                    + " <- ".join(reversed(row["where"]))
                )
        out["statuses"] = statuses
        out["errors"] = sum(n for st, n in statuses.items() if st >= 500)
    return out


def bench_idle_connections(url: str, n_idle: int, n_requests: int) -> dict[str, Any]:
    """/health p50/p99 with no idle connection, then with ``n_idle`` idle ones open.

    Half of the idle connections send nothing, half a partial request head.
    Also reports how many of them the server has closed 12 s later (its
    request-head deadline, ``VSL_SP_HEADER_TIMEOUT_S``, is 10 s by default).
    """
    import socket

    host, port = url.removeprefix("http://").split(":")

    def health_ms() -> list[float]:
        out = []
        with httpx.Client(base_url=url, timeout=30) as c:
            for _ in range(n_requests):
                t = time.perf_counter()
                ok = c.get("/health").status_code == 200
                out.append((time.perf_counter() - t) * 1000 if ok else float("inf"))
        return out

    quiet = health_ms()
    socks = []
    refused = 0
    for k in range(n_idle):
        try:
            sock = socket.create_connection((host, int(port)), timeout=5)
        except OSError:
            refused += 1
            continue
        if k % 2:
            sock.sendall(b"GET /health HTTP/1.1\r\nHost: 127.0.0.1\r\n")
        socks.append(sock)
    busy = health_ms()
    time.sleep(12)
    closed = 0
    for sock in socks:
        sock.setblocking(False)
        try:
            closed += sock.recv(1) == b""
        except BlockingIOError:
            pass
        except OSError:
            closed += 1
        sock.close()
    res = {
        "idle_connections": len(socks),
        "refused": refused,
        "health_p50_ms_quiet": statistics.median(quiet),
        "health_p99_ms_quiet": _percentile(quiet, 0.99),
        "health_p50_ms_idle_open": statistics.median(busy),
        "health_p99_ms_idle_open": _percentile(busy, 0.99),
        "idle_closed_by_server_after_12s": closed,
    }
    print(
        f"idle: /health p50/p99 {res['health_p50_ms_quiet']:.1f}/{res['health_p99_ms_quiet']:.1f}"
        f" ms quiet, {res['health_p50_ms_idle_open']:.1f}/{res['health_p99_ms_idle_open']:.1f} ms"
        f" with {len(socks)} idle connections open; {closed} of them closed by the server"
        " within 12 s",
        flush=True,
    )
    return res


def _memory_in_process(args: argparse.Namespace) -> dict[str, Any]:
    """The memory section against the app in this process, with tracemalloc on."""
    import tracemalloc

    from fastapi.testclient import TestClient

    from services.app import create_app
    from services.settings import Settings

    tracemalloc.start(12)
    with tempfile.TemporaryDirectory(prefix="vsl-sp-bench-") as d:
        settings = Settings(
            database_url=f"sqlite:///{Path(d) / 'bench.db'}",  # type: ignore[call-arg]
            artifacts_dir=Path(d) / "artifacts",
            teach_on_startup=False,
        )
        with TestClient(create_app(settings), base_url="http://127.0.0.1") as c:
            c.timeout = 300  # type: ignore[attr-defined]
            return bench_memory(
                "",
                os.getpid(),
                args.scenes,
                args.mixed,
                args.mark_every,
                client=_Unclosed(c),
                trace=True,
            )


class _Unclosed:
    """A client used as a context manager without closing it (the TestClient's owner does)."""

    def __init__(self, client: Any) -> None:
        self.client = client

    def __enter__(self) -> Any:
        return self.client

    def __exit__(self, *exc: object) -> None:
        return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=int, default=48, help="requests per kind and level")
    ap.add_argument("--clients", type=int, nargs="+", default=[1, 4, 16])
    ap.add_argument("--workers", type=int, default=1, help="vsl-sp serve --workers")
    ap.add_argument("--json", type=Path, help="write the results here")
    ap.add_argument("--jobs", action="store_true", help="benchmark executions as jobs instead")
    ap.add_argument("--executions", type=int, default=3, help="--jobs: executions per level")
    ap.add_argument("--video-pairs", type=int, default=4, help="--jobs: runs with/without video")
    ap.add_argument("--idle-plans", type=int, default=20, help="--jobs: plan requests, idle")
    ap.add_argument(
        "--busy-rounds", type=int, default=3, help="--jobs: rounds of two executions at once"
    )
    ap.add_argument("--redis-url", default="redis://127.0.0.1:6379/1", help="--jobs: the broker")
    ap.add_argument(
        "--database-url",
        help="--jobs: the shared database, an empty one (default: a fresh SQLite file)",
    )
    ap.add_argument(
        "--embedded",
        action="store_true",
        help="--jobs: the embedded worker pool of vsl-sp serve instead of RQ and vsl-sp worker",
    )
    args, _ = ap.parse_known_args(argv)  # the other sections' options come below
    if args.jobs:
        res = bench_jobs(args)
        _print_jobs(res)
        if args.json:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.write_text(json.dumps({"meta": {"cpus": os.cpu_count()}, **res}, indent=2))
        print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        return 0
    ap.add_argument(
        "--only",
        nargs="+",
        choices=["throughput", "memory", "idle"],
        default=["throughput", "memory", "idle"],
        help="sections to run",
    )
    ap.add_argument("--scenes", type=int, default=8, help="memory: live scenes to add")
    ap.add_argument("--mixed", type=int, default=1000, help="memory: mixed requests")
    ap.add_argument("--idle", type=int, default=500, help="idle: connections held open")
    ap.add_argument(
        "--mark-every",
        type=int,
        default=200,
        help="memory: RSS every N mixed requests (the first N are the warm-up)",
    )
    ap.add_argument(
        "--tracemalloc",
        action="store_true",
        help="memory: run the app in this process and diff tracemalloc snapshots",
    )
    args = ap.parse_args(argv)
    extra: dict[str, Any] = {}
    if args.tracemalloc:
        extra["memory"] = _memory_in_process(args)
        print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        if args.json:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.write_text(json.dumps(extra, indent=2))
        return 1 if extra["memory"]["errors"] else 0

    with tempfile.TemporaryDirectory(prefix="vsl-sp-bench-") as d:
        proc, url = start_server(Path(d), args.workers)
        try:
            prep = prepare(url)
            kinds: dict[str, Callable[[], tuple[str, dict[str, Any]]]] = {
                "demonstration": lambda: (
                    f"/tasks/{prep['demo_task']}/demonstrations",
                    {"operations": [prep["operation"]]},
                ),
                "plan_observation": lambda: (
                    f"/tasks/{prep['task']}/plans",
                    {"observation_png": prep["observation"]},
                ),
                "plan_scene": lambda: (
                    f"/tasks/{prep['task']}/plans",
                    {"scene_id": prep["scene3"]},
                ),
            }
            results: list[dict[str, Any]] = []
            for kind, make in kinds.items() if "throughput" in args.only else ():
                run_level(url, 1, 3, make)  # warm-up (not reported)
                for n in args.clients:
                    res = {"kind": kind, **run_level(url, n, args.requests, make)}
                    results.append(res)
                    print(
                        f"{kind:17s} clients={n:2d} requests={res['requests']:3d} "
                        f"errors={res['errors']} rps={res['rps']:7.1f} "
                        f"p50={res['p50_ms']:7.1f} ms p99={res['p99_ms']:7.1f} ms",
                        flush=True,
                    )
            if "memory" in args.only:
                extra["memory"] = bench_memory(url, proc.pid, args.scenes, args.mixed)
            if "idle" in args.only:
                extra["idle"] = bench_idle_connections(url, args.idle, 200)
        finally:
            stop_server(proc)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        meta = {
            "workers": args.workers,
            "requests_per_level": args.requests,
            "cpus": os.cpu_count(),
        }
        args.json.write_text(json.dumps({"meta": meta, "results": results, **extra}, indent=2))
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    n_err = sum(r["errors"] for r in results) + extra.get("memory", {}).get("errors", 0)
    if n_err:
        print(f"{n_err} errors; first: {next(r['first_error'] for r in results if r['errors'])}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
