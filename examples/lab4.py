#!/usr/bin/python3
"""The lab in twenty lines: calibrate on circles, smooth a drive, draw the lab's figures as PNGs.
    lab4.py [CIRCLES DRIVE [OUTDIR]]     default: datasets/default/drive.log for both, into out/lab4
A recording given as a,b (comma-separated) is read as one (e.g. an IMU and a GPS CSV)."""
import os, sys
import matplotlib; matplotlib.use("Agg")
import matplotlib.pyplot as plt, numpy as np, navfuse

args = sys.argv[1:] or ["datasets/default/drive.log"] * 2
circles, drive = (navfuse.read(*p.split(",")) for p in args[:2])
out = args[2] if len(args) > 2 else "out/lab4"; os.makedirs(out, exist_ok=True)
cal = navfuse.calibrate(circles)                     # hard/soft iron with sigma
r = navfuse.smooth(drive, calibration=cal)           # smoother, filter beside it
s, b = r.trajectory, r.trajectories["baseline/trajectory.csv"]
h, S = (np.array(cal.calibration[k]) for k in ("hard_iron_gauss", "soft_iron"))
raw = circles.imu.mag; fixed = (raw - h) @ S.T       # corrected = S (m - b)
wrap = lambda deg: (deg + 180) % 360 - 180            # headings in [-180, 180)
k = np.pi / 180 * 6378137.0                           # GPS in the smoother's east/north (m)
ge = s.east_m[0] + (drive.gps.lon_deg - s.lon_deg[0]) * k * np.cos(np.radians(s.lat_deg[0]))
gn = s.north_m[0] + (drive.gps.lat_deg - s.lat_deg[0]) * k
def figure(name, xlabel, ylabel, *lines, equal=False):
    plt.figure(figsize=(8, 5)); [plt.plot(x, y, lw=0.8, label=l) for x, y, l in lines]
    plt.xlabel(xlabel); plt.ylabel(ylabel); plt.legend(); equal and plt.axis("equal")
    plt.savefig(os.path.join(out, name + ".png"), dpi=100); plt.close()
figure("mag_before_after", "mag x (gauss)", "mag y (gauss)", (raw[:, 0], raw[:, 1], "raw"), (fixed[:, 0], fixed[:, 1], "calibrated"), equal=True)
figure("headings", "time (s)", "heading (deg)", *[(b.time_s - s.time_s[0], wrap(b[k]), l) for k, l in [("mag_heading_cal_deg", "calibrated magnetometer"), ("gyro_heading_deg", "gyro"), ("heading_deg", "complementary filter")]], (s.time_s - s.time_s[0], wrap(s.heading_deg), "smoother"))
figure("forward_velocity", "time (s)", "speed (m/s)", (b.time_s - s.time_s[0], b.speed_m_s, "integrated accel"), (b.time_s - s.time_s[0], b.speed_gps_m_s, "GPS"), (s.time_s - s.time_s[0], s.speed_m_s, "smoother"))
figure("trajectories", "east (m)", "north (m)", (ge, gn, "GPS"), (b.east_m, b.north_m, "dead reckoning"), (s.east_m, s.north_m, "smoother"), equal=True)
print("lab4: wrote", ", ".join(os.path.join(out, n + ".png") for n in ("mag_before_after", "headings", "forward_velocity", "trajectories")))
