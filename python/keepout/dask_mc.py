"""A keepout Monte Carlo campaign on a Dask cluster.

    python3 -m keepout.dask_mc SCENARIO --runs N [--seed S] [--scheduler ADDRESS]
        [--workers W] [--chunk C] [--set key.path=value ...] [-o DIR]

It writes the same ``DIR/runs.csv`` and ``DIR/summary.json`` as
``keepout montecarlo SCENARIO --runs N --seed S``, byte for byte. Runs
0..N-1 are cut into chunks of consecutive runs; each chunk is one Dask task,
which rebuilds the scenario from its TOML text (shipped with the task, so the
file need not exist on the workers) and calls :func:`keepout.montecarlo` on
its slice. The rows come back as :class:`keepout.McRows`, are merged in run
order, and are written by the C++ writers. Run k depends only on
(scenario, seed, k), so neither the chunking, nor the number of workers, nor
the order in which tasks finish, nor a task recomputed after a worker died,
changes a byte. See docs/montecarlo.md, "Distributed campaigns with Dask".

Without ``--scheduler`` it starts a ``LocalCluster`` on 127.0.0.1
(``--workers`` processes, one thread each, no dashboard) and closes it at
the end. With ``--scheduler tcp://host:8786`` it uses that cluster, whose
workers must have keepout installed (docs/python.md).

Exit codes, as the CLI's: 0 success; 5 some runs have status error (the
outputs are written, each such row's reason is its ``detail``); 2 bad input
(one line on stderr, nothing written); 1 any other failure (nothing written).

From Python: :func:`run_campaign`.
"""

from __future__ import annotations

import argparse
import functools
import logging
import math
import os
import re
import shlex
import sys
import time
from typing import Callable, List, Optional, Sequence, Tuple, Union

import keepout

from ._montecarlo import McRows, _check_seed, _run_range, montecarlo
from ._scenario import Scenario, ScenarioError, _override_args

PROG = "python3 -m keepout.dask_mc"

#: Default chunking: about this many chunks per worker thread, so that the
#: cluster stays busy while the last chunks finish.
CHUNKS_PER_THREAD = 4

#: The exit code when some runs have status error (the CLI's kExitRunErrors).
EXIT_RUN_ERRORS = 5

#: How long to wait for a remote scheduler's first worker [s].
WORKER_WAIT_S = 60.0

Progress = Callable[[int, int, int], None]  # (runs done, runs total, violated so far)


class BadInput(Exception):
    """Bad command-line input: exit 2, one line on stderr."""


class CampaignError(RuntimeError):
    """The cluster could not run the campaign (no cluster, a worker without keepout, a failed task)."""


# ---- what the workers run --------------------------------------------------------------


@functools.lru_cache(maxsize=8)
def _scenario(text: str, source: str, overrides: Tuple[str, ...]) -> Scenario:
    # The loader the CLI runs, on the file's text, with the file's path as its
    # source (the default name and the messages): the same Scenario.
    return Scenario(keepout._core.parse_text(text, source, list(overrides)))


def run_chunk(text: str, source: str, overrides: Sequence[str], seed: int, first: int, last: int,
              threads: int = 1) -> McRows:
    """One Dask task: runs ``first .. last-1`` of the campaign of the scenario (text, source, overrides)."""
    return montecarlo(_scenario(text, source, tuple(overrides)), range(first, last), seed, threads)


def _worker_version() -> str:
    return keepout.__version__


# ---- chunking --------------------------------------------------------------------------


def default_chunk(n_runs: int, threads: int) -> int:
    """The default chunk size: about CHUNKS_PER_THREAD chunks per worker thread, at least 1 run."""
    return max(1, math.ceil(n_runs / (CHUNKS_PER_THREAD * max(1, threads))))


def chunk_ranges(runs: range, chunk: int) -> List[range]:
    """``runs`` cut into consecutive ranges of ``chunk`` runs (the last one shorter)."""
    if chunk < 1:
        raise ValueError(f"chunk = {chunk}: must be >= 1")
    return [range(a, min(a + chunk, runs.stop)) for a in range(runs.start, runs.stop, chunk)]


# ---- the campaign ----------------------------------------------------------------------


def _import_distributed():
    try:
        import distributed
    except ImportError as e:  # pragma: no cover - python3-distributed is installed on the project's machines
        raise CampaignError(f"keepout.dask_mc needs Dask's distributed package ({e}); "
                            "Debian: apt-get install python3-distributed") from e
    return distributed


def local_cluster(workers: int = 2):
    """A ``LocalCluster`` as the CLI starts it: ``workers`` processes with one thread each, on 127.0.0.1,
    no dashboard, Dask's own log lines silenced below ERROR. The workers are spawned processes and get
    this interpreter's ``sys.path``, so they import the same keepout."""
    distributed = _import_distributed()
    try:
        return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                        host="127.0.0.1", dashboard_address=None,
                                        silence_logs=logging.ERROR)
    except Exception as e:
        raise CampaignError(f"cannot start a Dask LocalCluster ({type(e).__name__}: {e})") from e


def _check_workers(client, address: str) -> int:
    """Waits for a worker, checks that every worker runs this keepout version; returns the worker threads."""
    if not client.nthreads():
        try:
            client.wait_for_workers(1, timeout=WORKER_WAIT_S)
        except Exception:
            raise CampaignError(f"no Dask worker joined the scheduler at {address} within "
                                f"{WORKER_WAIT_S:.0f} s") from None
    try:
        versions = client.run(_worker_version)
    except Exception as e:
        raise CampaignError(f"the Dask workers cannot import keepout.dask_mc ({e}); install keepout, the same "
                            "build as here, on every worker (docs/python.md)") from e
    for worker, v in sorted(versions.items()):
        if v != keepout.__version__:
            raise CampaignError(f"Dask worker {worker} runs keepout {v}, this process {keepout.__version__}; "
                                "every worker needs the same build for identical results")
    return int(sum(client.nthreads().values()))


def run_campaign(scenario: Scenario, runs: Union[int, range], seed: int = 1, *, client=None,
                 chunk: Optional[int] = None, workers: int = 2,
                 progress: Optional[Progress] = None) -> McRows:
    """Runs ``runs`` of the scenario's campaign as Dask tasks and returns the merged rows.

    ``client``: a ``distributed.Client``, a scheduler address
    (``"tcp://host:8786"``), or None for a :func:`local_cluster` of
    ``workers`` processes that is closed afterwards. ``chunk``: runs per
    task (default :func:`default_chunk` of the cluster's worker threads).
    ``progress(done, total, violated)`` is called as chunks finish.
    The result equals ``keepout.montecarlo(scenario, runs, seed)``.
    Raises :class:`CampaignError` when the cluster cannot run it.
    """
    return _campaign(scenario, runs, seed, client, chunk, workers, progress)[0]


def _campaign(scenario, runs, seed, client, chunk, workers, progress) -> Tuple[McRows, str]:
    if not isinstance(scenario, Scenario):
        raise TypeError(f"run_campaign() needs a keepout.Scenario, not {type(scenario).__name__}")
    r = _run_range(runs)
    s = _check_seed(seed)
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1):
        raise ValueError(f"chunk = {chunk!r}: must be an int >= 1")
    distributed = _import_distributed()
    if client is None:
        with local_cluster(workers) as cluster, distributed.Client(cluster, set_as_default=False) as c:
            return _run_on(c, scenario, r, s, chunk, progress, "a LocalCluster")
    if isinstance(client, str):
        try:
            c = distributed.Client(client, set_as_default=False)
        except Exception as e:
            raise CampaignError(f"cannot connect to the Dask scheduler at {client} ({type(e).__name__}: {e})") \
                from e
        with c:
            return _run_on(c, scenario, r, s, chunk, progress, client)
    return _run_on(client, scenario, r, s, chunk, progress, str(client.scheduler.address))


def _run_on(client, scenario: Scenario, runs: range, seed: int, chunk: Optional[int],
            progress: Optional[Progress], address: str) -> Tuple[McRows, str]:
    distributed = _import_distributed()
    threads = _check_workers(client, address)
    n_workers = len(client.nthreads())
    size = chunk if chunk is not None else default_chunk(len(runs), threads)
    parts = chunk_ranges(runs, size)
    # The scenario travels as its text: the file need not exist on the workers.
    payload = (scenario.text, scenario.source, list(scenario.overrides))
    futures = [client.submit(run_chunk, *payload, seed, p.start, p.stop, 1, pure=False) for p in parts]
    results: List[McRows] = []
    done = violated = 0
    try:
        if progress:
            progress(0, len(runs), 0)
        for fut in distributed.as_completed(futures, loop=client.loop):
            try:
                rows = fut.result()
            except Exception as e:
                raise CampaignError(f"a Dask task failed ({type(e).__name__}: {e})") from e
            results.append(rows)
            done += len(rows)
            violated += rows.status_counts()["violated"]
            if progress:
                progress(done, len(runs), violated)
    finally:
        client.cancel([f for f in futures if not f.done()])
    merged = McRows.merge(results, seed=seed)
    if len(merged) != len(runs) or (len(runs) and (int(merged.runs[0]), int(merged.runs[-1]))
                                    != (runs.start, runs.stop - 1)):
        raise CampaignError(f"the cluster returned {len(merged)} rows for {len(runs)} runs")
    where = (f"{len(parts)} chunks of <= {size} runs on {address}: {n_workers} workers, "
             f"{threads} threads")
    return merged, where


# ---- the command line --------------------------------------------------------------------


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as the CLI
        raise BadInput(message)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description=(
        "Run a keepout Monte Carlo campaign on a Dask cluster and write DIR/runs.csv and DIR/summary.json, "
        "byte-identical to `keepout montecarlo` with the same scenario, --set overrides, --runs and --seed "
        "(docs/montecarlo.md)."),
        epilog="Exit codes: 0 success, 2 bad input (one-line error, nothing written), 5 some runs have status "
               "error: see their detail (outputs written), 1 other failure.")
    p.add_argument("scenario", help="scenario file (TOML); read here, its text is shipped to the workers")
    p.add_argument("--runs", required=True, metavar="N", help="number of runs (run indices 0..N-1)")
    p.add_argument("--seed", default="1", metavar="S", help="campaign seed (default 1, as the CLI)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler, e.g. tcp://host:8786 (default: start a LocalCluster)")
    p.add_argument("--workers", metavar="W",
                   help="worker processes of the LocalCluster, one thread each (default 2; not with --scheduler)")
    p.add_argument("--chunk", metavar="C",
                   help=f"runs per Dask task (default: about {CHUNKS_PER_THREAD} tasks per worker thread)")
    p.add_argument("--set", action="append", default=[], metavar="key.path=value", dest="sets",
                   help="override a scenario key, as the CLI's --set (repeatable)")
    p.add_argument("-o", "--out", metavar="DIR", help="output directory (default: out/<scenario stem>_mc)")
    return p


def _int_arg(name: str, text: Optional[str], lo: int, hi: Optional[int] = None) -> Optional[int]:
    if text is None:
        return None
    ok = re.fullmatch(r"[+-]?[0-9]+", text.strip()) is not None
    v = int(text) if ok else None
    if v is None or v < lo or (hi is not None and v > hi):
        allowed = f"an integer >= {lo}" if hi is None else f"an integer in [{lo}, {hi}]"
        raise BadInput(f"{name} = {text}: must be {allowed}")
    return v


class _ProgressLine:
    """The CLI's progress line: "[####   ]  45% 450/1000 runs, 0 violated, ETA 5 s", redrawn in place."""

    def __init__(self) -> None:
        self.t0 = time.monotonic()

    def __call__(self, done: int, total: int, violated: int) -> None:
        if done == 0:
            self.t0 = time.monotonic()  # the first report: the tasks are submitted
        elapsed = time.monotonic() - self.t0
        f = done / total if total > 0 else 1.0
        width, n = 30, int(f * 30)
        eta = f"{elapsed * (1.0 - f) / f:.0f} s" if done > 0 else "-"
        sys.stderr.write(f"\r[{'#' * n}{' ' * (width - n)}] {100.0 * f:3.0f}% {done}/{total} runs, "
                         f"{violated} violated, ETA {eta}   ")
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _print_report(args, sc: Scenario, rows: McRows, seed: int, where: str, wall: float, out_dir: str) -> None:
    j = rows.summary(sc, seed)
    c = j["status_counts"]
    print(f"scenario        {sc.name}")
    print(f"runs            {len(rows)} (seed {seed}, {where}, {wall:.2f} s wall)")
    print(f"status          ok {c['ok']}, violated {c['violated']}, not_settled {c['not_settled']}, "
          f"error {c['error']}")
    for e in j["errors"]:
        print(f"error           {e['runs']} runs (the first: run {e['first_run']}): {e['detail']}")
    if j["errors_unlisted"] > 0:
        print(f"error           {j['errors_unlisted']} runs more, with other details (runs.csv)")
    for key, unit in (("min_margin_deg", "deg"), ("settle_time_s", "s"), ("peak_torque_Nm", "N*m"),
                      ("effort_Nms", "N*m*s")):
        m = j["metrics"][key]
        if m["n"] == 0:
            continue
        print(f"{key:<20} min {m['min']:.4g}  p50 {m['p50']:.4g}  p95 {m['p95']:.4g}  p99 {m['p99']:.4g}  "
              f"max {m['max']:.4g} {unit} (worst run {m['worst_run']})")
    print(f"wrote           {out_dir}/runs.csv, {out_dir}/summary.json")
    sets = "".join(f" --set {shlex.quote(s)}" for s in args.sets)
    print(f"replay run K    keepout simulate {shlex.quote(args.scenario)}{sets} --mc-run K --seed {seed} "
          f"--scenario-hash {j['scenario_hash']}")


def main(argv: Optional[Sequence[str]] = None) -> int:
    """The command line; returns the exit code."""
    try:
        args = _parser().parse_args(argv)
        # The CLI's order: the scenario (and its --set overrides) first, then the counts.
        sc = keepout.load_scenario(args.scenario, _override_args(args.sets))
        n_runs = _int_arg("--runs", args.runs, 1, keepout._core.MAX_CAMPAIGN_RUNS)
        seed = _int_arg("--seed", args.seed, 0, 2**64 - 1)
        chunk = _int_arg("--chunk", args.chunk, 1)
        workers = _int_arg("--workers", args.workers, 1)
        if workers is not None and args.scheduler:
            raise BadInput("--workers = {}: only for the LocalCluster; the cluster at --scheduler {} has its own "
                           "workers".format(args.workers, args.scheduler))
    except (BadInput, ScenarioError) as e:
        print(f"keepout: error: {e}", file=sys.stderr)
        return 2
    for w in sc.warnings:
        print(f"keepout: warning: {w}", file=sys.stderr)
    out_dir = args.out or os.path.join("out", os.path.splitext(os.path.basename(args.scenario))[0] + "_mc")
    progress = _ProgressLine() if sys.stderr.isatty() else None
    try:
        t0 = time.monotonic()
        if args.scheduler:
            rows, where = _campaign(sc, n_runs, seed, args.scheduler, chunk, 2, progress)
        else:
            rows, where = _campaign(sc, n_runs, seed, None, chunk, workers if workers is not None else 2, progress)
        wall = time.monotonic() - t0
        rows.write(out_dir, sc, seed)
    except KeyboardInterrupt:
        print("keepout: error: interrupted; nothing written", file=sys.stderr)
        return 130
    except Exception as e:
        msg = str(e) if isinstance(e, CampaignError) else f"{type(e).__name__}: {e}"
        print(f"keepout: error: {' '.join(msg.split())}", file=sys.stderr)
        return 1
    _print_report(args, sc, rows, seed, where, wall, out_dir)
    errors = rows.status_counts()["error"]
    if errors > 0:
        print(f"keepout: montecarlo: {errors} of {len(rows)} runs have status error (runs.csv detail, "
              "summary.json errors)", file=sys.stderr)
        return EXIT_RUN_ERRORS
    return 0


if __name__ == "__main__":
    # Run the importable module's main, not this __main__ copy: the tasks must
    # name keepout.dask_mc.run_chunk, which the workers import, not functions
    # of a __main__ module that only this process has.
    from keepout.dask_mc import main as _main

    sys.exit(_main())
