"""pytest tests of tools/results_table.py on small-plate runs written by the pdimpact binary.

The binary is $PDIMPACT_BIN, else target/debug/pdimpact or target/release/pdimpact of this checkout.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from results_table import RunError, main, run_missing, table  # noqa: E402


def binary():
    env = os.environ.get("PDIMPACT_BIN")
    if env:
        return env
    for profile in ("debug", "release"):
        path = HERE.parent / "target" / profile / "pdimpact"
        if path.exists():
            return str(path)
    pytest.skip("no pdimpact binary: run `cargo build` first or set PDIMPACT_BIN")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """A run of small-plate as shipped (20 µs, a fraction of a second), made by the script itself."""
    folder = tmp_path_factory.mktemp("results")
    run_missing(folder, binary(), 1, presets=["small-plate"])
    return folder


def test_the_row_holds_the_summary_and_the_note_names_the_commit(runs):
    text, note = table(runs, presets=["small-plate"])
    summary = json.loads((runs / "small-plate" / "summary.json").read_text())
    commit = json.loads((runs / "small-plate" / "manifest.json").read_text())["program"]["git_commit"]
    header, rule, row = text.splitlines()
    assert header.startswith("| preset | steps |")
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert len(cells) == len(header.strip("|").split("|"))
    d = summary["damage"]
    assert cells[0] == "`small-plate`"
    assert cells[1] == str(summary["steps"])
    assert cells[4] == summary["projectile"]["outcome"]
    top = float(cells[5].split(" ")[0])
    assert top == d["top_area_mm2"], "areas are multiples of 0.25 mm² and shown exactly"
    assert cells[8] == "–", "an isotropic plate has no interfaces"
    assert f"pdimpact `{commit}`" in note


def test_a_run_of_another_case_is_refused(runs, tmp_path):
    (tmp_path / "iso-60").symlink_to(runs / "small-plate")
    with pytest.raises(RunError, match="not the preset iso-60 as shipped"):
        table(tmp_path, presets=["iso-60"])


def test_runs_of_two_commits_are_refused(runs, tmp_path):
    (tmp_path / "small-plate").symlink_to(runs / "small-plate")
    copy = tmp_path / "small-plate-2"
    subprocess.run(["cp", "-r", str(runs / "small-plate"), str(copy)], check=True)
    manifest = json.loads((copy / "manifest.json").read_text())
    manifest["program"]["git_commit"] = "0000000"
    (copy / "manifest.json").write_text(json.dumps(manifest))
    summary = json.loads((copy / "summary.json").read_text())
    summary["preset"] = "small-plate-2"
    (copy / "summary.json").write_text(json.dumps(summary))
    with pytest.raises(RunError, match="different binaries"):
        table(tmp_path, presets=["small-plate", "small-plate-2"])


def test_a_missing_run_exits_2_with_its_folder(tmp_path, capsys):
    assert main(["--runs", str(tmp_path)]) == 2
    assert "iso-60" in capsys.readouterr().err
