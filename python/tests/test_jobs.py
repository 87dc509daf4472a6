"""calibrate / filter / smooth / compare: the results equal the command's files for the same run
(to the printed precision), write() writes the command's files, options and errors."""
import csv
import filecmp
import json
import pathlib
import pickle

import numpy as np
import pytest

import navfuse
from conftest import DEFAULT_DRIVE, run_command, shared


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) if x not in ("", "nan") else np.nan for x in r]
                              for r in rows[1:]])


def assert_trajectory_equals_csv(columns, path):
    """Every column equals the CSV's to its printed precision."""
    header, values = read_csv(path)
    assert list(columns.keys()) == header
    assert len(columns) == len(values)
    for i, name in enumerate(header):
        printed = values[:, i]
        ours = columns[name]
        # trajectory.csv prints 4 to 9 decimals, or 9 significant digits for the extra columns.
        tol = np.maximum(1e-9 * np.abs(printed), 5.1e-5 if name in
                         ("east_m", "north_m", "heading_deg", "speed_m_s") else 5.1e-7)
        same = np.isnan(printed) == np.isnan(ours)
        assert same.all(), name
        ok = ~np.isnan(printed)
        assert np.all(np.abs(ours[ok] - printed[ok]) <= tol[ok]), name


def without_times(x):
    """summary.json without what the clock gives: solver.steps and every *seconds value."""
    if isinstance(x, dict):
        return {k: without_times(v) for k, v in x.items()
                if k != "steps" and not k.endswith("seconds")}
    if isinstance(x, list):
        return [without_times(v) for v in x]
    return x


def test_compare_equals_command(default_compare, command_compare):
    r = default_compare
    assert r.command == "compare"
    command = json.loads((command_compare / "summary.json").read_text())
    assert without_times(r.summary) == without_times(command)
    assert without_times(r.metrics) == without_times(command["metrics"])
    assert r.flags == command["flags"]
    sigma = command["calibration"].pop("sigma")
    assert r.calibration == command["calibration"] and r.sigma == sigma
    for name, columns in r.trajectories.items():
        assert_trajectory_equals_csv(columns, command_compare / name)
    np.testing.assert_array_equal(r.trajectory.time_s, r.trajectories["trajectory.csv"].time_s)


def test_write_writes_the_command_files(default_compare, command_compare, tmp_path):
    files = default_compare.write(tmp_path / "out")
    out = tmp_path / "out"
    ours = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    theirs = sorted(str(p.relative_to(command_compare)) for p in command_compare.rglob("*")
                    if p.is_file())
    assert ours == theirs
    # The files the command counts in "wrote N files" (it leaves out baseline/gps.csv and
    # vn100_mag_compensation.txt).
    assert set(files) <= set(theirs) and "summary.json" in files
    # Byte for byte but for the step times (summary.json) and the report (times, command line).
    for f in theirs:
        if f not in ("summary.json", "report.html"):
            assert filecmp.cmp(out / f, command_compare / f, shallow=False), f
    assert without_times(json.loads((out / "summary.json").read_text())) == \
        without_times(json.loads((command_compare / "summary.json").read_text()))


def test_calibrate_equals_command(tmp_path):
    r = navfuse.calibrate(DEFAULT_DRIVE, bootstrap_samples=50)
    run_command("calibrate", DEFAULT_DRIVE, "--bootstrap", "50", "-o", str(tmp_path))
    command = json.loads((tmp_path / "calibration.json").read_text())["calibration"]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert r.trajectory is None and r.trajectories == {}
    assert without_times(r.summary) == without_times(summary)
    assert r.options["bootstrap_samples"] == 50
    np.testing.assert_allclose(r.calibration["hard_iron_gauss"], command["hard_iron_gauss"],
                               atol=1e-9)
    assert r.sigma["hard_iron_gauss"][0] > 0


def test_filter_equals_command(tmp_path, default_drive):
    r = navfuse.filter(default_drive, crossover_hz=0.05)
    run_command("filter", DEFAULT_DRIVE, "--crossover", "0.05", "-o", str(tmp_path))
    assert_trajectory_equals_csv(r.trajectory, tmp_path / "trajectory.csv")
    assert without_times(r.summary) == \
        without_times(json.loads((tmp_path / "summary.json").read_text()))


def test_verdict_thresholds_by_summary_name(default_drive, tmp_path):
    """The verdict's thresholds as summary.json prints them: options.verdict (calibrate) and
    options.calibration.verdict (smooth, compare), the same as the command's flags."""
    r = navfuse.calibrate(DEFAULT_DRIVE, bootstrap_samples=20, verdict={"good_turns": 50})
    run_command("calibrate", DEFAULT_DRIVE, "--bootstrap", "20", "--good-turns", "50", "-o",
                str(tmp_path))
    assert without_times(r.summary) == \
        without_times(json.loads((tmp_path / "summary.json").read_text()))
    assert r.options["verdict"]["good_turns"] == 50
    assert r.summary["calibration_verdict"]["checks"][0]["grade"] != "good"
    s = navfuse.smooth(default_drive, outage=None, smoother={"max_iterations": 2},
                       calibration_options={"verdict": {"good_turns": 50}})
    assert s.options["calibration"]["verdict"]["good_turns"] == 50
    assert s.summary["calibration_verdict"]["grade"] != "good"
    with pytest.raises(TypeError, match="verdict: unknown option 'good_turnz'"):
        navfuse.calibrate(default_drive, verdict={"good_turnz": 3})


def test_a_job_refuses_a_drive_without_what_it_needs():
    gps = shared("nu-s24-freecode23/first_test/town_gps.csv")
    p = run_command("smooth", gps, "-o", "/nonexistent/never", check=False)
    with pytest.raises(ValueError) as e:
        navfuse.smooth(gps)
    assert "smooth needs both IMU and GPS" in str(e.value)
    assert p.returncode != 0 and str(e.value) == p.stderr.strip().removeprefix("navfuse: ")


def test_smooth_options_prior_and_progress(default_drive, tmp_path):
    cal = navfuse.calibrate(default_drive, bootstrap_samples=20)
    calls = []
    r = navfuse.smooth(default_drive, calibration=cal, outage=None, knot_interval_s=0.5,
                       filter={"crossover_hz": 0.05},
                       progress=lambda stage, it, cost: calls.append((stage, it, cost)))
    assert r.options["smoother"]["knot_interval_s"] == 0.5
    assert r.options["filter"]["crossover_hz"] == 0.05
    assert r.options["outage"] == "off" and "outage/trajectory.csv" not in r.trajectories
    assert r.summary["solver"]["calibration_prior"] == "navfuse.calibrate result"
    assert calls and all(isinstance(s, str) and isinstance(i, int) for s, i, _ in calls)
    # The same prior from the calibration.json the command writes gives the same smoother.
    cal.write(tmp_path / "cal")
    from_file = navfuse.smooth(default_drive, calibration=tmp_path / "cal" / "calibration.json",
                               outage=None, knot_interval_s=0.5, filter={"crossover_hz": 0.05})
    assert from_file.calibration == r.calibration


def test_progress_exception_is_raised(default_drive):
    def stop(stage, iteration, cost):
        raise RuntimeError("stop here")
    with pytest.raises(RuntimeError, match="stop here"):
        navfuse.smooth(default_drive, outage=None, progress=stop)


def test_unknown_option_raises_typeerror_naming_it(default_drive):
    with pytest.raises(TypeError, match="knot_intervall_s"):
        navfuse.smooth(default_drive, knot_intervall_s=0.5)
    with pytest.raises(TypeError, match="nothing"):
        navfuse.smooth(default_drive, smoother={"nothing": 1})
    with pytest.raises(TypeError, match="min_turnz"):
        navfuse.calibrate(default_drive, min_turnz=2)
    with pytest.raises(TypeError, match="calibration"):  # calibrate takes no prior
        navfuse.calibrate(default_drive, calibration="calibration.json")
    with pytest.raises(TypeError, match="level_from_gyro"):  # in smoother, filter, calibration
        navfuse.smooth(default_drive, level_from_gyro=False)
    with pytest.raises(TypeError, match="max_iterations: expected an integer"):
        navfuse.smooth(default_drive, max_iterations="many")
    with pytest.raises(ValueError, match="outage"):
        navfuse.smooth(default_drive, outage="sometimes")


def test_job_errors_carry_the_command_message(tmp_path):
    with pytest.raises(OSError, match="no such file or folder"):
        navfuse.smooth(str(tmp_path / "missing.log"))
    with pytest.raises(OSError, match="cannot read"):
        navfuse.smooth(DEFAULT_DRIVE, calibration=str(tmp_path / "missing.json"))
    # Circles the drive cannot give: calibrate fails with the command's message.
    p = run_command("calibrate", DEFAULT_DRIVE, "--min-turns", "50", "-o", str(tmp_path / "c"),
                    check=False)
    with pytest.raises(ValueError) as e:
        navfuse.calibrate(DEFAULT_DRIVE, min_turns=50)
    assert p.returncode != 0 and str(e.value) == p.stderr.strip().removeprefix("navfuse: ")


def test_result_pickles_and_writes_after(default_drive, tmp_path):
    r = navfuse.filter(default_drive)
    back = pickle.loads(pickle.dumps(r))
    assert back.summary == r.summary and back.command == "filter"
    np.testing.assert_array_equal(back.trajectory.heading_deg, r.trajectory.heading_deg)
    back.write(tmp_path / "a")
    r.write(tmp_path / "b")
    assert filecmp.cmp(tmp_path / "a" / "trajectory.csv", tmp_path / "b" / "trajectory.csv",
                       shallow=False)


@pytest.mark.parametrize("circles,drive", [
    (["nu-s24-freecode23/circle/circle_imu.csv", "nu-s24-freecode23/circle/circle_gps.csv"],
     ["nu-s24-freecode23/first_test/town_imu.csv", "nu-s24-freecode23/first_test/town_gps.csv"]),
    (["nu-f22-rahulkumar/imucircle1.mat"],
     ["nu-s19-makiseyuki/testdrive_imu.mat", "nu-s19-makiseyuki/testdrive_gps.mat"]),
])
def test_real_recordings_equal_command(circles, drive, tmp_path):
    circles = [shared(c) for c in circles]
    drive = [shared(d) for d in drive]
    cal = navfuse.calibrate(circles)
    run_command("calibrate", *circles, "-o", str(tmp_path / "cal"))
    assert without_times(cal.summary) == \
        without_times(json.loads((tmp_path / "cal" / "summary.json").read_text()))
    r = navfuse.smooth(drive, calibration=tmp_path / "cal" / "calibration.json")
    run_command("smooth", *drive, "--calibration", str(tmp_path / "cal" / "calibration.json"),
                "-o", str(tmp_path / "smooth"))
    for name, columns in r.trajectories.items():
        assert_trajectory_equals_csv(columns, tmp_path / "smooth" / name)
    command = json.loads((tmp_path / "smooth" / "summary.json").read_text())
    assert without_times(r.metrics) == without_times(command["metrics"])


def test_every_function_and_class_has_a_docstring():
    for name in ("read", "calibrate", "filter", "smooth", "compare", "simulate", "Drive",
                 "Result", "Columns"):
        assert len(getattr(navfuse, name).__doc__ or "") > 40, name
    for cls, names in ((navfuse.Drive, ("imu", "gps", "rejects", "notes", "info")),
                       (navfuse.Result, ("summary", "calibration", "sigma", "metrics", "flags",
                                         "trajectory", "write"))):
        for n in names:
            assert getattr(cls, n).__doc__, f"{cls.__name__}.{n}"
    stub = pathlib.Path(navfuse.__file__).with_name("navfuse.pyi")
    assert stub.exists()


def test_solves_release_the_gil(default_drive):
    """Python threads run while the smoother solves."""
    import threading
    import time
    done = threading.Event()
    ticks = []

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)
    t = threading.Thread(target=tick)
    t.start()
    start = time.monotonic()
    navfuse.smooth(default_drive, outage=None)
    elapsed = time.monotonic() - start
    done.set()
    t.join()
    during = [x for x in ticks if start <= x <= start + elapsed]
    assert len(during) > 0.1 * elapsed / 0.01  # held GIL: none


def test_write_error_raises_oserror(default_drive, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    with pytest.raises(OSError, match="cannot create"):
        navfuse.calibrate(default_drive, bootstrap_samples=10).write(blocker / "out")


def filter_in_worker(drive):
    return navfuse.filter(drive, crossover_hz=0.05)


def test_process_pool_takes_drives_and_returns_results(default_drive):
    from concurrent.futures import ProcessPoolExecutor
    here = navfuse.filter(default_drive, crossover_hz=0.05)
    with ProcessPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(filter_in_worker, [default_drive, DEFAULT_DRIVE]))
    for r in results:
        assert without_times(r.summary) == without_times(here.summary)
        np.testing.assert_array_equal(r.trajectory.heading_deg, here.trajectory.heading_deg)
