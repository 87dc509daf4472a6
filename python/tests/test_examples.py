"""The examples run: lab4.py writes its PNGs, many_drives.py writes a row per drive (a process
pool, and a local Dask cluster)."""
import csv
import os
import subprocess
import sys

import pytest

from conftest import DEFAULT_DRIVE, REPO, shared

EXAMPLES = REPO / "examples"


def run(script, *args, cwd=REPO):
    env = dict(os.environ)
    p = subprocess.run([sys.executable, str(EXAMPLES / script), *args], cwd=cwd, env=env,
                       capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout + p.stderr
    return p.stdout


def test_lab4_writes_the_figures(tmp_path):
    run("lab4.py", DEFAULT_DRIVE, DEFAULT_DRIVE, str(tmp_path))
    for name in ("mag_before_after", "headings", "forward_velocity", "trajectories"):
        png = tmp_path / (name + ".png")
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


def test_lab4_on_a_real_recording(tmp_path):
    circles = ",".join(shared(f"nu-s24-freecode23/circle/circle_{s}.csv") for s in ("imu", "gps"))
    drive = ",".join(shared(f"nu-s24-freecode23/first_test/town_{s}.csv") for s in ("imu", "gps"))
    run("lab4.py", circles, drive, str(tmp_path))
    assert (tmp_path / "headings.png").stat().st_size > 10000


def three_drives():
    return [DEFAULT_DRIVE, shared("nu-s24-freecode23/first_test"),
            shared("nu-s19-makiseyuki")]


@pytest.mark.parametrize("engine", [[], ["--dask"]])
def test_many_drives_writes_a_row_per_drive(tmp_path, engine):
    table = tmp_path / "table.csv"
    drives = three_drives()
    run("many_drives.py", *engine, "--workers", "2", "-o", str(table), *drives)
    with open(table) as f:
        rows = list(csv.DictReader(f))
    assert [r["drive"] for r in rows] == drives
    # The default drive's circles are good, makiseyuki's marginal; first_test has none.
    assert [r["calibration_verdict"] for r in rows] == ["good", "", "marginal"]
    for r in rows:
        assert r["error"] == ""
        assert 0 < float(r["heading_rms_deg"]) < 20
        assert 0 < float(r["outage_rms_m"]) < 500


def test_venv_install_offline(tmp_path):
    """The README's install: a venv with the system's packages, pip with no index."""
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(venv)],
                   check=True)
    p = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation",
                        "--no-index", str(REPO)], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout + p.stderr
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run([str(venv / "bin" / "python"), "-c",
                          "import navfuse; print(navfuse.__file__, len(navfuse.read("
                          f"{DEFAULT_DRIVE!r}).imu))"], capture_output=True, text=True,
                         env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert str(venv) in out.stdout and out.stdout.split()[-1] == "24000"
