"""The hostile corpus (issue 13): >= 1,000 mutated files over every format,
each through `toonshade info` under a 3 GB address-space limit and a timeout:
exit 0, or exit 2 with one line on stderr. See tests/hostile_corpus.py."""
from __future__ import annotations

import json
import resource
import subprocess
import sys
from pathlib import Path

import hostile_corpus

ROOT = Path(__file__).resolve().parents[1]
TOONSHADE = Path(sys.executable).with_name("toonshade")


def corpus_run(tmp_path, *args: str) -> dict:
    """tests/hostile_corpus.py with ``args`` (2 jobs): its summary, checked for no failure, the
    cases both ending well and refused, and every case under the peak RSS and the time limit."""
    run = subprocess.run([sys.executable, str(ROOT / "tests" / "hostile_corpus.py"), "--dir", str(tmp_path / "c"),
                          "--jobs", "2", "--json", *args], capture_output=True, text=True, timeout=600)
    print(run.stdout)
    facts = json.loads(run.stdout.strip().splitlines()[-1])
    assert facts["failures"] == 0 and run.returncode == 0, run.stdout + run.stderr
    assert facts["exit_0"] > 0 and facts["exit_2"] > 0
    assert 0 < facts["peak_mb"] < hostile_corpus.PEAK_MB and facts["slowest_s"] < hostile_corpus.TIMEOUT_S
    return facts


def test_hostile_corpus_every_case_exits_0_or_2_with_one_line(tmp_path):
    facts = corpus_run(tmp_path)
    assert facts["cases"] >= 1000 and len(facts["formats"]) == 14


def test_the_corpus_special_cases_rendered_exit_0_or_2_with_one_line(tmp_path):
    """Each format's file and every special case (bombs, cycles, huge numbers...) through
    `toonshade render` (a PNG with the default style: the GL upload, the lines): the same bar."""
    assert corpus_run(tmp_path, "--per-base", "0", "--command", "render")["cases"] >= 150


def test_the_corpus_special_cases_through_batch(tmp_path):
    """Each format's file and every special case as a one-model `toonshade batch` (in its own
    process): exit 0, or a failed row (exit 1 and the batch's two summary lines), never more."""
    assert corpus_run(tmp_path, "--per-base", "0", "--command", "batch")["cases"] >= 150


def test_the_gltf_cases_through_animate(tmp_path):
    """The glTF, GLB and skinned-GLB mutations through `toonshade animate`: a clip, or one line."""
    facts = corpus_run(tmp_path, "--per-base", "70", "--command", "animate", "--bases", "gltf,glb,glb-skinned")
    assert facts["cases"] >= 200 and facts["formats"] == ["glb", "glb-skinned", "gltf"]


def _limited():
    resource.setrlimit(resource.RLIMIT_AS, (hostile_corpus.ADDRESS_SPACE, hostile_corpus.ADDRESS_SPACE))


def test_the_real_toonshade_command_on_a_sample(tmp_path):
    """The runner calls the CLI's main() in forked children; the installed
    `toonshade` script, one process per file, behaves the same."""
    cases = hostile_corpus.corpus(per_base=2)
    wanted = {"unmodified", "20MB-number-v", "20-digit-index", "deep-100000", "amplified", "node-cycle",
              "list-uint", "texture-stream-2", "huge-coordinates"}
    sample = [c for c in cases if c[1] in wanted or c[1].startswith(("flip", "truncate"))]
    assert len(sample) >= 30
    for base, label, path in hostile_corpus.write_cases(sample, tmp_path):
        run = subprocess.run([str(TOONSHADE), "info", str(path)], capture_output=True, text=True,
                             timeout=hostile_corpus.TIMEOUT_S, preexec_fn=_limited)
        lines = run.stderr.splitlines()
        assert run.returncode == 0 or (run.returncode == 2 and len(lines) == 1), (base, label, run.stderr)
        assert "Traceback" not in run.stderr
