"""The derivation-to-code pipeline: fresh, deterministic, checked, and sympy-free at import."""

import os
import subprocess
import sys

import pytest

from derivations import codegen

from .conftest import ROOT


def run(args, **env):
    return subprocess.run(
        [sys.executable, *args], cwd=ROOT, capture_output=True, text=True,
        env={**os.environ, **env},
    )


@pytest.fixture(scope="module")
def rendered():
    """quadlib/_generated.py and _generated_estimation.py as the derivations give them now, rendered
    once in this process."""
    return {"main": codegen.render(), "estimation": codegen.render(codegen.estimation_specs)}


def test_committed_files_are_fresh(rendered):
    assert rendered["main"] == codegen.TARGET.read_text(), "stale: run `python -m derivations.codegen`"
    assert rendered["estimation"] == codegen.ESTIMATION_TARGET.read_text(), "stale: run `python -m derivations.codegen`"


def test_output_is_identical_under_different_hash_seeds(rendered):
    """A process with another hash seed renders the same bytes (sets and dicts ordered by hash
    must not reach the output)."""
    seed = "1" if os.environ.get("PYTHONHASHSEED") == "0" else "0"
    script = ("import sys; from derivations.codegen import render, estimation_specs; "
              "sys.stdout.write(render() + '\\f' + render(estimation_specs))")
    proc = run(["-c", script], PYTHONHASHSEED=seed)
    assert proc.returncode == 0, proc.stderr
    main, estimation = proc.stdout.split("\f")
    assert main == rendered["main"]
    assert estimation == rendered["estimation"]


def test_check_fails_with_a_diff_on_a_stale_file(tmp_path, rendered, monkeypatch, capsys):
    """``--check`` on a stale file exits 1 with a unified diff of exactly the stale line."""
    texts = {codegen.specs: rendered["main"], codegen.estimation_specs: rendered["estimation"]}
    monkeypatch.setattr(codegen, "render", lambda make_specs=None: texts[make_specs or codegen.specs])
    fresh = tmp_path / "_generated_estimation.py"
    fresh.write_text(rendered["estimation"])
    rendered = rendered["main"]
    stale = tmp_path / "_generated.py"
    stale.write_text(rendered.replace("_c0*_c1", "_c0*_c0", 1))
    assert codegen.main(["--check", "--output", str(stale), "--estimation-output", str(fresh)]) == 1
    out, err = capsys.readouterr()
    removed = [ln for ln in out.splitlines() if ln.startswith("-") and not ln.startswith("---")]
    added = [ln for ln in out.splitlines() if ln.startswith("+") and not ln.startswith("+++")]
    assert "@@" in out
    assert len(removed) == len(added) == 1 and "_c0*_c0" in removed[0] and "_c0*_c1" in added[0], out[:2000]
    assert "stale" in err
    stale.write_text(rendered)
    assert codegen.main(["--check", "--output", str(stale), "--estimation-output", str(fresh)]) == 0
    fresh.write_text(texts[codegen.estimation_specs].replace("cos(", "sin(", 1))
    assert codegen.main(["--check", "--output", str(stale), "--estimation-output", str(fresh)]) == 1
    out, err = capsys.readouterr()
    assert "@@" in out and "_generated_estimation.py is stale" in err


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
