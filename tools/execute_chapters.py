# Execute the book's chapters once, in parallel, into the execution cache that jupyter-book reads.
"""Fill the book's jupyter-cache with every chapter that is not in it yet, a few at a time.

Usage: python tools/execute_chapters.py [ROOT] [--jobs N] [--report FILE]

``jupyter-book build`` (``execute_notebooks: cache``) executes each chapter whose code cells are
not in ``ROOT/_build/.jupyter_cache`` yet, one after another. This script executes the missing
ones first, ``--jobs`` at a time (default: the number of cores), and stores them in the same cache
under the same key (the hash of the code cells and the kernelspec, which jupytext's reader and
myst-nb's give alike), so that the build, the PDF, the student edition and the chapter tests
all use one execution. Each chapter runs with its folder as the working directory, as in the
build. A chapter that raises is reported with its traceback and left out of the cache, so the
build that follows fails on it as before. ``--report`` writes what happened to each chapter as
JSON (path, status, seconds, traceback) for the chapter tests. Exit status 1 if any chapter failed.
"""

import argparse
import json
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import jupytext
import yaml
from jupyter_cache import get_cache
from jupyter_cache.base import CacheBundleIn
from jupyter_cache.executors.utils import single_nb_execution

__all__ = ["Execution", "chapters", "execute_chapters"]

#: Seconds one chapter may take, as ``execute.timeout`` in _config.yml.
TIMEOUT = 600


@dataclass(frozen=True)
class Execution:
    """What happened to one chapter: ``status`` is "cached", "executed" or "failed"."""

    path: Path
    status: str
    seconds: float = 0.0
    error: str = ""


def chapters(root):
    """The MyST-notebook chapters of ``root/_toc.yml`` (files with a jupytext header), in order."""
    toc = yaml.safe_load((root / "_toc.yml").read_text())
    files = [toc["root"]] + [c["file"] for part in toc.get("parts", []) for c in part["chapters"]]
    paths = [root / f"{f}.md" for f in files]
    return [p for p in paths if p.read_text().startswith("---\njupytext:")]


def _cache(root):
    return get_cache(str(root / "_build" / ".jupyter_cache"))


def _execute(path):
    """Run one chapter in a fresh kernel; returns (path, notebook or None, seconds, traceback)."""
    nb = jupytext.read(path)
    result = single_nb_execution(nb, cwd=str(path.parent), allow_errors=False, timeout=TIMEOUT,
                                 meta_override=True)
    return path, (None if result.err else nb), result.time, result.exc_string or ""


def execute_chapters(root, jobs=None, log=print):
    """Execute every chapter of ``root`` missing from its cache; returns {path: Execution}.

    Parameters
    ----------
    root : pathlib.Path
        The book's root (the folder with _toc.yml).
    jobs : int, optional
        Chapters executed at once (default: ``os.cpu_count()``); must be at least 1.
    log : callable
        Receives one line per chapter.
    """
    root = Path(root).resolve()
    jobs = (os.cpu_count() or 1) if jobs is None else jobs
    if jobs < 1:
        raise ValueError(f"jobs must be at least 1, got {jobs}")
    cache = _cache(root)
    out, missing = {}, []
    for path in chapters(root):
        try:
            cache.match_cache_notebook(jupytext.read(path))
            out[path] = Execution(path, "cached")
        except KeyError:
            missing.append(path)
    # The longest chapters first keeps both workers busy to the end; source size is a fair proxy.
    missing.sort(key=lambda p: -p.stat().st_size)
    if missing:
        # Fresh interpreters, not forks: a fork of this process (its SQLite engine, its threads)
        # once left a chapter's client waiting for ever on an idle kernel.
        spawn = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(jobs, len(missing)), mp_context=spawn) as pool:
            for path, nb, seconds, error in pool.map(_execute, missing):
                if nb is None:
                    out[path] = Execution(path, "failed", seconds, error)
                else:  # the cache is written by this process alone (SQLite, one writer)
                    cache.cache_notebook_bundle(CacheBundleIn(nb, str(path), data={"execution_seconds": seconds}),
                                                check_validity=False, overwrite=True)
                    out[path] = Execution(path, "executed", seconds)
                log(f"{path.relative_to(root)}: {out[path].status} in {seconds:.1f} s")
    return {p: out[p] for p in chapters(root)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", nargs="?", type=Path, default=Path(__file__).resolve().parent.parent)
    parser.add_argument("--jobs", type=int, default=None, help="chapters executed at once (default: cores)")
    parser.add_argument("--report", type=Path, default=None, help="write each chapter's outcome here (JSON)")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    results = execute_chapters(args.root, args.jobs)
    if args.report:
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(json.dumps(
            {str(p.resolve()): {"status": r.status, "seconds": round(r.seconds, 2), "error": r.error}
             for p, r in results.items()}, indent=1))
    failed = [r for r in results.values() if r.status == "failed"]
    for r in failed:
        print(f"\n{r.path.name} failed:\n{r.error}", file=sys.stderr)
    counts = {s: sum(r.status == s for r in results.values()) for s in ("cached", "executed", "failed")}
    print(f"chapters: {counts['executed']} executed, {counts['cached']} cached, {counts['failed']} failed "
          f"in {time.perf_counter() - start:.1f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
