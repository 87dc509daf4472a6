"""navfuse.read and Drive: the arrays, rejects, notes and info() against `navfuse info --json`,
on the default drive and on real recordings of two formats (CSV, MATLAB .mat)."""
import pickle
import sqlite3
import struct

import numpy as np
import pytest

import navfuse
from conftest import DEFAULT_DRIVE, command_info, run_command, shared


def test_default_drive_arrays(default_drive):
    imu, gps = default_drive.imu, default_drive.gps
    n = len(imu)
    assert n > 1000
    for name in ("gyro", "accel", "mag", "ypr_deg"):
        assert imu[name].shape == (n, 3)
    assert imu.t.shape == (n,)
    assert np.all(np.diff(imu.t) >= 0)
    # At rest the accelerometer reads about -g on z (body z down), the field is ~0.5 gauss.
    assert abs(np.median(imu.accel[:40, 2]) + 9.8) < 0.5
    assert 0.2 < np.median(np.linalg.norm(imu.mag, axis=1)) < 1.0
    assert len(gps) > 100
    for name in ("t", "lat_deg", "lon_deg", "alt_m", "hdop", "speed_m_s", "course_deg"):
        assert gps[name].shape == (len(gps),)
    assert 42 < np.nanmedian(gps.lat_deg) < 43


def test_info_equals_command(default_drive):
    assert default_drive.info() == command_info(DEFAULT_DRIVE)
    assert default_drive.info(gap_s=2.0) == json_info_gap(DEFAULT_DRIVE, 2.0)


def json_info_gap(path, gap):
    import json
    return json.loads(run_command("info", "--json", "--gap", str(gap), path).stdout)


@pytest.mark.parametrize("rel", [
    ["nu-s24-freecode23/first_test/town_imu.csv", "nu-s24-freecode23/first_test/town_gps.csv"],
    ["nu-s19-makiseyuki/testdrive_imu.mat", "nu-s19-makiseyuki/testdrive_gps.mat"],
])
def test_real_recordings_equal_command(rel):
    paths = [shared(r) for r in rel]
    drive = navfuse.read(*paths)
    info = command_info(*paths)
    assert drive.info() == info
    assert len(drive.imu) == info["imu"]["count"]
    assert len(drive.gps) == info["gps"]["count"]
    assert len(drive.rejects) == info["rejected"]["count"]
    assert drive.sources == info["sources"]
    assert drive.notes == info["notes"]


def test_a_folder_of_several_recordings_is_refused_as_the_command_refuses_it():
    folder = shared("nu-s24-freecode23")
    with pytest.raises(ValueError) as e:
        navfuse.read(folder)
    assert "recordings that do not overlap in time; give one:" in str(e.value)
    p = run_command("compare", folder, "-o", "/nonexistent/never", check=False)
    assert p.returncode != 0
    # The same recordings, each line of the command's list but for its command lines.
    listed = [line for line in str(e.value).splitlines() if line.startswith("  ") and
              not line.startswith("     ")]
    assert listed and all(line in p.stderr for line in listed)


def test_missing_file_raises_oserror_with_command_message(tmp_path):
    missing = str(tmp_path / "nothing.log")
    with pytest.raises(OSError) as e:
        navfuse.read(missing)
    assert str(e.value) == command_error("info", missing)


def test_bad_file_raises_valueerror_with_command_message(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("not a recording\n")
    with pytest.raises(ValueError) as e:
        navfuse.read(str(bad))
    assert str(e.value) == command_error("info", str(bad))


def command_error(*args):
    p = run_command(*args, check=False)
    assert p.returncode != 0
    return p.stderr.strip().removeprefix("navfuse: ")


def test_drive_pickles(default_drive):
    back = pickle.loads(pickle.dumps(default_drive))
    assert back.info() == default_drive.info()
    np.testing.assert_array_equal(back.imu.mag, default_drive.imu.mag)
    np.testing.assert_array_equal(back.gps.lat_deg, default_drive.gps.lat_deg)
    assert back.rejects == default_drive.rejects
    assert back.notes == default_drive.notes


def test_columns_by_attribute_and_key(default_drive):
    imu = default_drive.imu
    assert list(imu.keys()) == ["t", "gyro", "accel", "mag", "ypr_deg"]
    assert imu.t is not None and "gyro" in imu and "nothing" not in imu
    with pytest.raises(AttributeError):
        imu.nothing
    with pytest.raises(KeyError):
        imu["nothing"]


def test_simulate_gives_drive_and_truth():
    drive, truth = navfuse.simulate(seed=3, duration_s=300)
    assert len(drive.imu) > 300 * 35 and len(drive.gps) > 250
    assert set(truth["calibration"]) >= {"hard_iron_gauss", "soft_iron", "x_c_m"}
    assert truth["options"]["seed"] == 3
    assert len(truth["trajectory"].time_s) == len(truth["trajectory"])
    again, _ = navfuse.simulate(seed=3, duration_s=300)
    np.testing.assert_array_equal(again.imu.gyro, drive.imu.gyro)
    with pytest.raises(ValueError):
        navfuse.simulate(duration_s=-1)


def test_simulate_options_by_truth_names():
    drive, truth = navfuse.simulate(seed=4, duration_s=200, x_c_m=0.7, gps_dropout_s=0,
                                    hard_iron_gauss=[0.1, 0.0, -0.1])
    assert truth["options"]["x_c_m"] == 0.7 and truth["noise"]["gps_dropout_s"] == 0
    assert truth["calibration"]["hard_iron_gauss"] == [0.1, 0.0, -0.1]
    with pytest.raises(TypeError, match="x_c_meters"):
        navfuse.simulate(x_c_meters=1)


def test_columns_by_hand_as_string_or_dict():
    from conftest import REPO
    path = str(REPO / "datasets" / "testdata" / "csv" / "unknown_dialect.csv")
    spec = {"t": "t_unix", "gyro_x": "wx", "gyro_y": "wy", "gyro_z": "wz", "accel_x": "fx",
            "accel_y": "fy", "accel_z": "fz", "mag_x": "bx", "mag_y": "by", "mag_z": "bz",
            "mag_unit": "gauss"}
    with pytest.raises(ValueError, match="--columns"):
        navfuse.read(path)
    by_dict = navfuse.read(path, columns=spec)
    by_text = navfuse.read(path, columns=",".join(f"{k}={v}" for k, v in spec.items()))
    assert len(by_dict.imu) > 2
    np.testing.assert_array_equal(by_dict.imu.accel, by_text.imu.accel)
    assert by_dict.imu.accel[0].tolist() == [0.107, 0.545, -9.926]
    assert by_dict.info() == command_info("--columns", ",".join(f"{k}={v}" for k, v in
                                                                spec.items()), path)
    with pytest.raises(ValueError, match="--columns"):
        navfuse.read(path, columns="nonsense")


def _cdr_string(buf, text):
    while (len(buf) - 4) % 4:
        buf += b"\0"
    data = text.encode() + b"\0"
    return buf + struct.pack("<I", len(data)) + data


def _vn_message(i):
    """CDR of imu_raw_msgs/VnRaw (std_msgs/Header header, string raw) holding a $VNYMR line."""
    t_ns = 1763553910000000000 + i * 25000000
    body = ("VNYMR,-041.000,-007.302,+000.690,-00.1044,-00.1471,+00.4662,-01.305,-00.128,"
            "-10.355,+00.000058,+00.000441,+00.012300")
    cs = 0
    for c in body:
        cs ^= ord(c)
    buf = b"\x00\x01\x00\x00" + struct.pack("<iI", t_ns // 10**9, t_ns % 10**9)
    buf = _cdr_string(buf, "imu")
    return t_ns, _cdr_string(buf, "$%s*%02X" % (body, cs))


def test_msg_path_reads_a_custom_type_as_the_command_does(tmp_path):
    bag = tmp_path / "bag" / "bag_0.db3"
    bag.parent.mkdir()
    db = sqlite3.connect(str(bag))
    db.executescript(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT,"
        " serialization_format TEXT, offered_qos_profiles TEXT);"
        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER,"
        " data BLOB);"
        "INSERT INTO topics VALUES(1, '/imu', 'imu_raw_msgs/msg/VnRaw', 'cdr', '');")
    for i in range(40):
        t_ns, data = _vn_message(i)
        db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES(1, ?, ?)",
                   (t_ns, data))
    db.commit()
    db.close()
    msg = tmp_path / "defs" / "imu_raw_msgs" / "msg"
    msg.mkdir(parents=True)
    (msg / "VnRaw.msg").write_text("std_msgs/Header header\nstring raw\n")

    without = navfuse.read(bag)
    assert len(without.imu) == 40
    assert any("has no definition" in n for n in without.notes)
    for given in (tmp_path / "defs", [str(tmp_path / "defs")]):
        drive = navfuse.read(bag, msg_path=given)
        assert len(drive.imu) == 40
        assert not any("has no definition" in n for n in drive.notes)
        assert any("definition from" in n for n in drive.notes)
