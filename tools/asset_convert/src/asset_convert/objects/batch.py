"""Convert many objects: skip unchanged ones, a progress bar, optionally in parallel processes.

A batch goes on past an object that fails (its reason is kept in its `Outcome`); the caller
reports the failures at the end. Each run first removes the temporary folders that killed
conversions left in the library (`asset_convert.atomic.remove_stale_folders`: a pid rule)."""

from __future__ import annotations

import multiprocessing
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from asset_convert.atomic import remove_stale_folders
from asset_convert.errors import AssetConvertError
from asset_convert.objects.manifest import hash_files, is_current
from asset_convert.objects.options import ConvertOptions
from asset_convert.objects.pipeline import convert_object
from asset_convert.objects.prepared import PreparedObject


@dataclass(frozen=True)
class Job:
    """One object to convert: its name, the files its content hash covers, how to load it."""

    name: str
    files: tuple[Path, ...]
    prepare: Callable[[], PreparedObject]  # picklable (a module-level function or partial)
    key: str = ""  # source facts outside the files (a given mass), part of the content hash


@dataclass(frozen=True)
class Outcome:
    """What happened to one job."""

    name: str
    skipped: bool
    seconds: float
    parts: int | None
    error: str | None = None  # why it failed (one line); None: converted or skipped

    def __str__(self) -> str:
        if self.error is not None:
            return f"{self.name}: FAILED: {self.error}"
        if self.skipped:
            return f"{self.name}: unchanged, skipped ({self.seconds:.1f} s)"
        plural = "" if self.parts == 1 else "s"
        return f"{self.name}: {self.parts} collision part{plural} ({self.seconds:.1f} s)"


def scale_key(scale: float | None) -> str:
    """The part of a job's hash key that a given --scale adds (none without one)."""
    return "" if scale is None else f",scale={scale!r}"


def failure(name: str, exc: Exception, seconds: float = 0.0) -> Outcome:
    """The outcome of a job that raised `exc`: its message on one line."""
    text = str(exc) if isinstance(exc, AssetConvertError) else f"{type(exc).__name__}: {exc}"
    return Outcome(name, skipped=False, seconds=seconds, parts=None, error=" ".join(text.split()))


def attempt(job: Job, library: Path, options: ConvertOptions) -> Outcome:
    """`run_job`, with an error of this object turned into its failed outcome."""
    start = time.perf_counter()
    try:
        return run_job(job, library, options)
    except Exception as exc:  # one bad object must not stop the batch; reported at the end
        return failure(job.name, exc, time.perf_counter() - start)


def run_job(job: Job, library: Path, options: ConvertOptions) -> Outcome:
    """Convert one job unless the library already holds it from the same source and options."""
    start = time.perf_counter()
    source_hash = hash_files(list(job.files), job.key)
    if is_current(library, job.name, source_hash, options.digest()):
        return Outcome(job.name, skipped=True, seconds=time.perf_counter() - start, parts=None)
    entry = convert_object(job.prepare(), options, library, source_hash)
    return Outcome(
        job.name, skipped=False, seconds=time.perf_counter() - start, parts=entry["parts"]
    )


def run_jobs(
    jobs: list[Job], library: Path, options: ConvertOptions, n_jobs: int = 1
) -> list[Outcome]:
    """Run `jobs` into `library` with a progress bar (on a terminal) and a line per finished
    object (always, flushed, so that logs show progress too), `n_jobs` processes at a time; every
    job is tried, failed ones included in the outcomes."""
    for path in remove_stale_folders(Path(library)):
        print(f"removed {path.name}, left by a killed conversion")
    outcomes: list[Outcome] = []

    def done(outcome: Outcome, bar: tqdm) -> None:
        outcomes.append(outcome)
        bar.write(str(outcome))
        sys.stdout.flush()
        bar.update()

    with tqdm(total=len(jobs), desc="objects", unit="obj", disable=None) as bar:
        if n_jobs <= 1:
            for job in jobs:
                bar.set_postfix_str(job.name)
                done(attempt(job, library, options), bar)
            return outcomes
        context = multiprocessing.get_context("spawn")  # CoACD / MuJoCo threads do not survive fork
        with ProcessPoolExecutor(max_workers=n_jobs, mp_context=context) as pool:
            futures = {pool.submit(attempt, job, library, options): job for job in jobs}
            for future in as_completed(futures):
                try:
                    outcome = future.result()
                except Exception as exc:  # the worker process died (killed, out of memory)
                    outcome = failure(futures[future].name, exc)
                done(outcome, bar)
    return outcomes
