"""Jobs spread over fresh worker processes, with progress ticks and per-job crash reports.

`handover simulate` (one session per job) and `handover benchmark` (one object x
receiver per job) share this loop. Workers are spawned, never forked: a fork of a
process whose thread pools (torch, BLAS) are running can hang. A job's exception is
logged and reported with its key; the other jobs' results are kept.
"""
from __future__ import annotations

import logging
import multiprocessing as mp
from concurrent.futures import ProcessPoolExecutor, wait
from typing import Any, Callable, Hashable, Sequence

logger = logging.getLogger(__name__)


def run_spawned(
    jobs: Sequence[tuple[Hashable, tuple]],
    run: Callable[..., Any],
    *,
    workers: int,
    initializer: Callable[..., None],
    initargs: tuple,
    on_tick: Callable[[int], None] | None = None,
    poll_s: float = 0.05,
) -> tuple[list[tuple[Hashable, Any]], list[tuple[Hashable, str]]]:
    """Run `run(*args, queue)` for every `(key, args)` of `jobs` on `workers` spawned processes.

    A job puts one item on `queue` per unit of progress (e.g. a trial); each becomes an
    `on_tick(1)`. Returns the (key, result) of the jobs that finished, in completion
    order, and the (key, "Type: message") of those that raised.
    """
    results: list[tuple[Hashable, Any]] = []
    errors: list[tuple[Hashable, str]] = []
    ctx = mp.get_context("spawn")
    with ctx.Manager() as manager:
        queue = manager.Queue()
        with ProcessPoolExecutor(workers, mp_context=ctx, initializer=initializer, initargs=initargs) as pool:
            futures = {pool.submit(run, *args, queue): key for key, args in jobs}

            def drain() -> None:
                while not queue.empty():
                    queue.get()
                    if on_tick is not None:
                        on_tick(1)

            pending = set(futures)
            while pending:
                done, pending = wait(pending, timeout=poll_s)
                drain()
                for f in done:
                    try:
                        results.append((futures[f], f.result()))
                    except Exception as exc:  # one job's crash must not lose the others
                        logger.exception("job %s stopped", futures[f])
                        errors.append((futures[f], f"{type(exc).__name__}: {exc}"))
            drain()
    return results, errors
