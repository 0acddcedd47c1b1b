"""pytest tests of the pdimpact Python package (`pip install ./python`, then `python -m pytest python/tests`).

Runs are tiny: the small plate shrunk to R 4 mm (17 × 17 × 3 nodes), 6 µs sampled every step, so
31 frames, more than one key-frame group (16). The tests that need the command-line binary (a sweep
folder, the comparison with `pdimpact run`) take it from $PDIMPACT_BIN, else target/debug or
target/release of this checkout, and are skipped without one.
"""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import pdimpact

ROOT = Path(__file__).resolve().parents[2]
TINY = {
    "geometry.radius_m": 0.004,
    "projectile.radius_m": 0.002,
    "run.end_time_s": 6e-6,
    "run.sample_every_steps": 1,
}
# The same case as `--set` strings, for the binary.
TINY_SET = [f"{k}={v!r}" for k, v in TINY.items()]


def binary():
    env = os.environ.get("PDIMPACT_BIN")
    if env:
        return env
    for profile in ("debug", "release"):
        path = ROOT / "target" / profile / "pdimpact"
        if path.exists():
            return str(path)
    pytest.skip("no pdimpact binary: run `cargo build` first or set PDIMPACT_BIN")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("py") / "run"
    return pdimpact.run("small-plate", set=TINY, threads=1, out=out)


def bits(a):
    return np.ascontiguousarray(a).view(np.uint32)


def copy_with(run, tmp_path, change):
    """A copy of the run's frames.bin, changed by `change(bytes) -> bytes`, in a folder of its own."""
    d = tmp_path / "changed"
    d.mkdir()
    data = (Path(run.path) / "frames.bin").read_bytes()
    (d / "frames.bin").write_bytes(change(data))
    return d


# --- the package ----------------------------------------------------------------------------


def test_the_type_stubs_describe_the_module():
    """Every name and member of the stubs is in the module, and every public one of the module in them."""
    import ast

    folder = Path(pdimpact.__file__).parent
    assert (folder / "py.typed").exists()
    tree = ast.parse((folder / "__init__.pyi").read_text())
    stubbed = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            stubbed[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.FunctionDef):
            stubbed[node.name] = None
    assert set(pdimpact.__all__) - {"__version__"} == set(stubbed)
    for name, members in stubbed.items():
        obj = getattr(pdimpact, name)
        assert obj.__doc__, name
        if members is None:
            continue
        public = {m for m in dir(obj) if not m.startswith("_")}
        if issubclass(obj, Exception):
            continue
        assert public == {m for m in members if not m.startswith("_")}, name
    assert pdimpact.__version__ == "0.1.0"


# --- presets and resolve ---------------------------------------------------------------------


def test_presets_lists_the_embedded_presets():
    names = pdimpact.presets()
    assert "small-plate" in names and "lam45-100" in names
    assert len(names) == len(set(names))


def test_resolve_gives_the_whole_case_with_overrides_and_defaults():
    case = pdimpact.resolve("small-plate", set={"projectile.velocity_m_s": 60})
    assert case["projectile"]["velocity_m_s"] == 60.0
    # small-plate's file says only kind = "isotropic": the resolved case has the material's values.
    assert case["material"]["kind"] == "isotropic" and len(case["material"]) > 1
    assert case["run"]["end_time_s"] == 2e-5  # presets/small-plate.toml
    # The list form of `set` is the command line's `--set KEY=VALUE`.
    same = pdimpact.resolve("small-plate", set=["projectile.velocity_m_s=60"])
    assert same == case


def test_a_bad_key_or_value_is_a_value_error_naming_the_field():
    with pytest.raises(ValueError, match="velocty_m_s.*expected one of.*velocity_m_s"):
        pdimpact.resolve("small-plate", set={"projectile.velocty_m_s": 60})
    with pytest.raises(ValueError, match="run.end_time_s"):
        pdimpact.run("small-plate", set={"run.end_time_s": -1.0})
    with pytest.raises(ValueError, match="no-such-preset"):
        pdimpact.resolve("no-such-preset")
    with pytest.raises(TypeError, match="set:"):
        pdimpact.resolve("small-plate", set={"projectile.velocity_m_s": object()})
    with pytest.raises(ValueError, match="threads"):
        pdimpact.run("small-plate", set=TINY, threads=0)


# --- run -------------------------------------------------------------------------------------


def test_a_run_has_its_summary_time_series_and_frames(run):
    assert run.summary["preset"] == "small-plate"
    assert run.summary["interrupted"] is False
    assert run.summary["steps"] == 30  # 6 µs / Δt 0.2 µs (presets/small-plate.toml)
    t = run.timeseries["t_s"]
    assert len(run.frames) == len(t) == 31 > run.frames.key_every
    np.testing.assert_array_equal(run.frames.times_s, t)  # timeseries.csv writes round-trip floats
    np.testing.assert_array_equal(run.frames.samples["t_s"], t)
    np.testing.assert_array_equal(run.frames.samples["damage.top_area_mm2"], run.timeseries["top_area_mm2"])
    # The maps are drawn from the same damage field as the areas: a damaged run has damaged cells.
    assert run.summary["damage"]["top_damage_sum_mm2"] > 0
    assert np.nanmax(run.frames[-1]["top"]) > 0
    assert run.manifest["case"]["name"] == "small-plate"


def test_a_run_without_out_lives_in_a_temporary_folder_that_goes_with_it():
    r = pdimpact.run("small-plate", set=TINY, threads=1)
    folder = Path(r.path).parent
    assert (Path(r.path) / "summary.json").is_file()
    frames = r.frames
    del r
    import gc

    gc.collect()
    assert folder.exists()  # the frames still read from it
    assert len(list(frames)) == 31
    del frames
    gc.collect()
    assert not folder.exists()


def test_threads_do_not_change_the_bits(run, tmp_path):
    other = pdimpact.run("small-plate", set=TINY, threads=2, out=tmp_path / "two")
    for a, b in zip(run.frames, other.frames):
        for name in a:
            assert np.array_equal(bits(a[name]), bits(b[name])), name
    assert other.summary["damage"] == run.summary["damage"]


def test_the_folder_is_the_one_the_command_line_writes(run, tmp_path):
    out = tmp_path / "cli"
    subprocess.run(
        [binary(), "run", "-q", "--threads", "1", "--out", str(out), "--preset", "small-plate"]
        + [a for s in TINY_SET for a in ("--set", s)],
        check=True,
    )
    cli = pdimpact.open(out)
    assert sorted(os.listdir(out)) == sorted(os.listdir(run.path))
    assert cli.summary["damage"] == run.summary["damage"]
    assert cli.summary["projectile"] == run.summary["projectile"]
    for a, b in zip(run.frames, cli.frames):
        for name in a:
            assert np.array_equal(bits(a[name]), bits(b[name])), name


def test_an_out_folder_pdimpact_did_not_write_is_refused(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="did not write"):
        pdimpact.run("small-plate", set=TINY, out=out)
    assert (out / "notes.txt").read_text() == "mine"


def ctrl_c_when(ready, timeout=120):
    """SIGINT to this process, as Ctrl-C in a terminal sends it, once `ready()` is true."""

    def wait_and_send():
        end = time.monotonic() + timeout
        while not ready() and time.monotonic() < end:
            time.sleep(0.02)
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Thread(target=wait_and_send)
    t.start()
    return t


def test_ctrl_c_stops_a_run_and_leaves_a_whole_folder_marked_interrupted(tmp_path):
    out = tmp_path / "long"
    # The run builds its folder beside `out` once its setup is done (a stop during the setup
    # writes nothing): Ctrl-C then. 10 ms of simulated time is 50 000 steps, far longer than that.
    building = lambda: any(p.name.startswith(".long.") for p in tmp_path.iterdir())  # noqa: E731
    timer = ctrl_c_when(lambda: building() and time.sleep(0.5) is None)
    with pytest.raises(KeyboardInterrupt):
        pdimpact.run("small-plate", set={**TINY, "run.end_time_s": 1e-2, "run.sample_every_steps": 50},
                     threads=1, out=out)
    timer.join()
    r = pdimpact.open(out)
    assert r.summary["interrupted"] is True
    # Stopped where it was (at the first step at the earliest, on a machine too busy to step in 0.5 s).
    assert 0 <= r.summary["time_s"] < 1e-2
    assert r.summary["steps"] == round(r.summary["time_s"] / r.summary["dt_s"])
    assert len(r.frames) == len(r.timeseries["t_s"])
    # Nothing half-built is left beside the folder.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long"]


def test_the_gil_is_released_while_it_steps_and_ctrl_c_stops_a_step():
    sim = pdimpact.Simulation("small-plate", set={**TINY, "run.end_time_s": 1e-2}, threads=1)
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    ticker = threading.Thread(target=tick)
    ticker.start()
    timer = ctrl_c_when(lambda: len(ticks) > 50)
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.step(10**9)
    finally:
        done.set()
        ticker.join()
        timer.join()
    # The other thread ran while the steps did (a held GIL would have stopped it before the
    # 50 ticks that send the Ctrl-C, and the step would never end).
    assert len(ticks) > 50
    taken = sim.step_count
    assert 0 < taken < 50_000
    # The simulation goes on from where it stopped.
    assert sim.step(3) == 3 and sim.step_count == taken + 3


# --- Frames ----------------------------------------------------------------------------------


def test_iteration_equals_random_access_and_negative_indices_count_from_the_end(run):
    f = run.frames
    seen = 0
    for i, grids in enumerate(f):
        one = f[i]
        assert one.keys() == grids.keys() == {"top", "bottom", "edge", "cross_section"}
        for name in grids:
            assert grids[name].ndim == 2 and grids[name].dtype == np.float32
            assert np.array_equal(bits(grids[name]), bits(one[name])), (i, name)
        seen += 1
    assert seen == len(f)
    last = f[-1]
    for name, g in f[len(f) - 1].items():
        assert np.array_equal(bits(g), bits(last[name]))
    n = len(f)
    for bad in (n, -n - 1):
        with pytest.raises(IndexError, match=rf"there is no frame {bad}: the file holds {n}"):
            f[bad]
    with pytest.raises(TypeError):
        f["0"]
    # Grid shapes are the layouts'.
    for layout in f.layouts:
        assert last[layout["name"]].shape == (layout["height"], layout["width"])


def test_frames_open_a_folder_or_the_file(run):
    a = pdimpact.Frames(run.path)
    b = pdimpact.Frames(Path(run.path) / "frames.bin")
    assert len(a) == len(b) == len(run.frames)
    with pytest.raises(FileNotFoundError, match="nowhere/frames.bin"):
        pdimpact.Frames(Path(run.path) / "nowhere")


def test_a_damaged_record_names_the_file_and_the_frame(run, tmp_path):
    def flip(data):
        data = bytearray(data)
        data[len(data) - 8 - 3] ^= 0x5A  # inside the last frame's compressed record
        return bytes(data)

    f = pdimpact.Frames(copy_with(run, tmp_path, flip))
    last = len(f) - 1
    with pytest.raises(pdimpact.FramesError, match=rf"changed/frames.bin: frame {last} is damaged"):
        f[last]
    f[0]  # the others still read
    with pytest.raises(pdimpact.FramesError):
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
def test_truncated_padded_and_foreign_files_are_refused_with_a_reason(run, tmp_path, change, message):
    with pytest.raises(pdimpact.FramesError, match=message) as e:
        pdimpact.Frames(copy_with(run, tmp_path, change))
    assert "changed/frames.bin: " in str(e.value)
    assert isinstance(e.value, ValueError)


def test_a_fifo_or_a_device_is_not_read(tmp_path):
    fifo = tmp_path / "fifo"
    fifo.mkdir()
    os.mkfifo(fifo / "frames.bin")
    with pytest.raises(OSError, match="FIFO"):
        pdimpact.Frames(fifo)
    dev = tmp_path / "dev"
    dev.mkdir()
    os.symlink("/dev/zero", dev / "frames.bin")
    with pytest.raises(OSError, match="device"):
        pdimpact.Frames(dev)


# --- open ------------------------------------------------------------------------------------


def test_open_reads_a_run_folder_as_the_run_returned(run):
    again = pdimpact.open(run.path)
    assert isinstance(again, pdimpact.Run)
    assert again.summary == run.summary
    for name, column in run.timeseries.items():
        np.testing.assert_array_equal(again.timeseries[name], column)


def test_open_names_what_is_missing(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such folder"):
        pdimpact.open(tmp_path / "gone")
    (tmp_path / "notes.txt").write_text("hello")
    with pytest.raises(ValueError, match="was not written by pdimpact"):
        pdimpact.open(tmp_path)


def test_open_reads_a_sweep_as_its_table_and_runs(tmp_path):
    out = tmp_path / "sweep"
    subprocess.run(
        [binary(), "sweep", "-q", "--threads", "1", "--no-vtu", "--preset", "small-plate",
         "--velocities", "60,100", "--out", str(out)]
        + [a for s in TINY_SET for a in ("--set", s)],
        check=True,
    )
    s = pdimpact.open(out)
    assert isinstance(s, pdimpact.Sweep)
    np.testing.assert_array_equal(s.table["velocity_m_s"], [60.0, 100.0])
    assert s.table["perforated"].dtype == bool
    assert [p["velocity_m_s"] for p in s.info["points"]] == [60.0, 100.0]
    runs = s.runs
    assert [r.summary["projectile"]["v0_m_s"] for r in runs] == [60.0, 100.0]
    # The table's areas are the points' summaries (sweep.csv is built from them).
    np.testing.assert_array_equal(s.table["top_area_mm2"], [r.summary["damage"]["top_area_mm2"] for r in runs])


# --- Simulation ------------------------------------------------------------------------------


def test_a_simulation_steps_and_shows_its_state():
    sim = pdimpact.Simulation("small-plate", set=TINY, threads=1)
    x0 = sim.positions()
    n = sim.nodes
    assert x0.shape == (n, 3) and sim.damage().shape == (n,)
    assert np.all(sim.displacements() == 0) and sim.step_count == 0
    assert sim.step(5) == 5
    assert sim.step_count == 5
    assert sim.time_s == pytest.approx(5 * sim.dt_s, rel=1e-12)
    # x = X + u: positions minus displacements stay the reference positions (to rounding).
    np.testing.assert_allclose(sim.positions() - sim.displacements(), x0, rtol=0, atol=1e-15)
    assert np.all(sim.displacements() == 0)  # the ball has not reached the plate's nodes yet
    # It starts 50 µm above the plate (projectile.gap_m) and the top nodes sit a/2 = 0.25 mm below
    # the face: at 100 m/s it reaches them after 3 µs (15 steps); by 4 µs the plate has moved.
    sim.step(15)
    assert np.abs(sim.displacements()).max() > 0
    np.testing.assert_allclose(sim.positions() - sim.displacements(), x0, rtol=0, atol=1e-15)
    d = sim.damage()
    assert np.all((d >= 0) & (d <= 1))


def test_a_simulation_run_to_its_end_is_the_run(run):
    sim = pdimpact.Simulation("small-plate", set=TINY, threads=1)
    while not sim.is_finished:
        sim.step(7)
    assert sim.step_count == run.summary["steps"]
    frame = sim.snapshot()
    last = run.frames[-1]
    assert frame.keys() == last.keys()
    for name in frame:
        assert np.array_equal(bits(frame[name]), bits(last[name])), name
    history = sim.history()
    np.testing.assert_array_equal(history["t_s"], run.frames.samples["t_s"])
    np.testing.assert_array_equal(history["damage.top_area_mm2"], run.frames.samples["damage.top_area_mm2"])
    assert sim.step(10) == 0  # nothing past the end


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
