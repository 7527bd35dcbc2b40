# Build speed of the book: a cold build that executes every chapter, then a rebuild from the cache.
"""Time ``jupyter-book build`` on a scratch copy of the repository.

Run: .venv/bin/python benchmarks/bench_book.py
The cold build executes every chapter; the second build changes nothing and should reuse the
execution cache and the Sphinx environment. The ratio of the two is printed as well.
"""

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def build(src):
    jb = Path(sys.executable).with_name("jupyter-book")
    start = time.perf_counter()
    proc = subprocess.run([str(jb), "build", str(src), "-W", "-n", "--keep-going"], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(src)})
    elapsed = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit(proc.stdout[-3000:] + proc.stderr[-3000:])
    return elapsed


def main():
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "src"
        shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns("_build", ".venv", ".git", "__pycache__", ".pytest_cache",
                                                                 ".hypothesis"))
        cold = build(src)
        warm = build(src)
        touched = src / "book" / "lqr.md"
        touched.write_text(touched.read_text() + "\n")
        one = build(src)
    print(f"cold build, executing every chapter: {cold:6.1f} s")
    print(f"rebuild from the cache, nothing changed: {warm:6.1f} s  (cold/rebuild = {cold / warm:.1f}x)")
    print(f"rebuild after touching one chapter (lqr): {one:6.1f} s")


if __name__ == "__main__":
    main()
