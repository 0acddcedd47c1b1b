"""pytest tests of tools/read_frames.py against a frames.bin written by the pdimpact binary.

The binary is $PDIMPACT_BIN, else target/debug/pdimpact or target/release/pdimpact of this checkout
(`cargo test` builds the first). Run: `python3 -m pytest tools/` (numpy and pytest; .ci/run installs them
in a fresh venv).
"""

import csv
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from read_frames import FramesError, main, read_frames  # noqa: E402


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
def run_dir(tmp_path_factory):
    """A small plate run of 6 µs sampled every step: 31 frames, more than one key-frame group (16)."""
    out = tmp_path_factory.mktemp("frames") / "run"
    subprocess.run(
        [binary(), "run", "-q", "--no-vtu", "--out", str(out), "--preset", "small-plate",
         "--set", "geometry.radius_m=0.004", "--set", "projectile.radius_m=0.002",
         "--set", "run.end_time_s=6e-6", "--set", "run.sample_every_steps=1"],
        check=True,
    )
    return out


def copy_with(run_dir, tmp_path, change):
    """A copy of the run's frames.bin, changed by `change(bytes) -> bytes`, in a folder of its own."""
    d = tmp_path / "changed"
    d.mkdir()
    data = (run_dir / "frames.bin").read_bytes()
    (d / "frames.bin").write_bytes(change(data))
    return d


def test_samples_match_the_time_series(run_dir):
    f = read_frames(run_dir)
    with open(run_dir / "timeseries.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(f) == len(rows) > f.key_every
    t = np.array([float(r["t_s"]) for r in rows])
    np.testing.assert_allclose(f.times_s, t, rtol=1e-12, atol=1e-18)
    # The maps are drawn from the same damage field as the areas: a damaged run has damaged cells.
    assert np.nanmax(f.grids(-1)["top"]) > 0


def test_iteration_equals_random_access_and_negative_indices_count_from_the_end(run_dir):
    f = read_frames(run_dir)
    seen = 0
    for i, grids in enumerate(f):
        one = f[i]
        assert one.keys() == grids.keys()
        for name in grids:
            assert np.array_equal(grids[name].view(np.uint32), one[name].view(np.uint32)), (i, name)
        seen += 1
    assert seen == len(f)
    last = f.grids(-1)
    for name, g in f.grids(len(f) - 1).items():
        assert np.array_equal(g.view(np.uint32), last[name].view(np.uint32))
    for bad in (len(f), -len(f) - 1):
        with pytest.raises(IndexError, match=rf"there is no frame {bad}: the file holds {len(f)}"):
            f.grids(bad)


def test_a_damaged_record_names_the_file_and_the_frame(run_dir, tmp_path):
    def flip(data):
        data = bytearray(data)
        data[len(data) - 8 - 3] ^= 0x5A  # inside the last frame's compressed record
        return bytes(data)

    f = read_frames(copy_with(run_dir, tmp_path, flip))
    last = len(f) - 1
    with pytest.raises(FramesError, match=rf"changed/frames.bin: frame {last} is damaged"):
        f.grids(last)
    f.grids(0)  # the others still read
    with pytest.raises(FramesError):
        list(f)


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d[: len(d) // 2], "truncated"),
        (lambda d: d[:-1], "truncated"),
        (lambda d: d + b"\0" * 100, "100 bytes follow the end marker"),
        (lambda d: b"X" + d[1:], "not a pdimpact frames file"),
        (lambda d: d[:8] + (2).to_bytes(4, "little") + d[12:], "version 2"),
    ],
)
def test_truncated_padded_and_foreign_files_are_refused_with_a_reason(run_dir, tmp_path, change, message):
    with pytest.raises(FramesError, match=message) as e:
        read_frames(copy_with(run_dir, tmp_path, change))
    assert "changed/frames.bin: " in str(e.value)


def test_a_fifo_or_a_device_is_not_read(tmp_path):
    fifo = tmp_path / "fifo"
    fifo.mkdir()
    os.mkfifo(fifo / "frames.bin")
    with pytest.raises(FramesError, match="not a regular file"):
        read_frames(fifo)
    dev = tmp_path / "dev"
    dev.mkdir()
    os.symlink("/dev/zero", dev / "frames.bin")
    with pytest.raises(FramesError, match="not a regular file"):
        read_frames(dev)


def test_the_command_line_prints_a_frame_and_refuses_a_missing_one(run_dir, capsys):
    assert main([str(run_dir), "--frame", "-1"]) == 0
    assert "frame -1 top" in capsys.readouterr().out
    assert main([str(run_dir), "--frame", "999"]) == 2
    assert "there is no frame 999" in capsys.readouterr().err
    assert main([str(run_dir / "nowhere")]) == 2
    assert "No such file" in capsys.readouterr().err


def test_iterating_is_one_pass(run_dir, monkeypatch):
    """Iteration inflates each record once; random access inflates from the key frame on."""
    f = read_frames(run_dir)
    calls = []
    inner = f._words
    monkeypatch.setattr(f, "_words", lambda i: calls.append(i) or inner(i))
    list(f)
    assert calls == list(range(len(f)))
    calls.clear()
    f.grids(f.key_every - 1)
    assert calls == list(range(f.key_every))


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
