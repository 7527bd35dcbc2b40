"""The derivation-to-code pipeline: fresh, deterministic, checked, and sympy-free at import."""

import os
import subprocess
import sys

from derivations import codegen

from .conftest import ROOT


def run(args, **env):
    return subprocess.run(
        [sys.executable, *args], cwd=ROOT, capture_output=True, text=True,
        env={**os.environ, **env},
    )


def test_committed_file_is_fresh():
    proc = run(["-m", "derivations.codegen", "--check"])
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_output_is_identical_under_different_hash_seeds():
    script = ("import sys; from derivations.codegen import render, estimation_specs; "
              "sys.stdout.write(render() + '\\f' + render(estimation_specs))")
    outs = {run(["-c", script], PYTHONHASHSEED=seed).stdout for seed in ("0", "1", "4242")}
    assert len(outs) == 1
    main, estimation = outs.pop().split("\f")
    assert main == codegen.TARGET.read_text()
    assert estimation == codegen.ESTIMATION_TARGET.read_text()


def test_check_fails_on_a_stale_estimation_file(tmp_path):
    stale = tmp_path / "_generated_estimation.py"
    stale.write_text(codegen.ESTIMATION_TARGET.read_text().replace("cos(", "sin(", 1))
    proc = run(["-m", "derivations.codegen", "--check", "--estimation-output", str(stale)])
    assert proc.returncode == 1 and "stale" in proc.stderr and "@@" in proc.stdout


def test_check_fails_with_a_diff_on_a_stale_file(tmp_path):
    stale = tmp_path / "_generated.py"
    stale.write_text(codegen.TARGET.read_text().replace("_c0*_c1", "_c0*_c0", 1))
    proc = run(["-m", "derivations.codegen", "--check", "--output", str(stale)])
    assert proc.returncode == 1
    removed = [ln for ln in proc.stdout.splitlines() if ln.startswith("-") and not ln.startswith("---")]
    added = [ln for ln in proc.stdout.splitlines() if ln.startswith("+") and not ln.startswith("+++")]
    assert "@@" in proc.stdout
    assert len(removed) == len(added) == 1 and "_c0*_c0" in removed[0] and "_c0*_c1" in added[0], proc.stdout[:2000]
    assert "stale" in proc.stderr


def test_header_says_generated_and_do_not_edit():
    for target in (codegen.TARGET, codegen.ESTIMATION_TARGET):
        head = target.read_text().splitlines()[:3]
        assert "derivations.codegen" in head[0]
        assert "Do not edit" in head[1]


def test_quadlib_imports_without_sympy():
    script = (
        "import sys; sys.modules['sympy'] = None\n"
        "import quadlib\n"
        "print(quadlib.rotation_matrix(0.1, 0.2, 0.3)[2, 0])"
    )
    proc = run(["-c", script])
    assert proc.returncode == 0, proc.stderr
    assert float(proc.stdout) == __import__("math").sin(-0.2)
