#!/usr/bin/python3
"""Runs navfuse.compare on many drives in parallel and writes one summary table.

    many_drives.py -o table.csv DRIVE...            (a process pool on this machine)
    many_drives.py --dask [ADDRESS] -o table.csv DRIVE...
                                                     (Dask: a LocalCluster, or the scheduler at
                                                      ADDRESS, e.g. tcp://host:8786)

Each DRIVE is a recording or a folder of recordings (what `navfuse compare` takes). The table
has a row per drive: the grade of the calibration verdict (summary.json "calibration_verdict"
"grade": good, marginal or poor; blank where the drive has no circles), the smoother's heading
error RMS against GPS course (deg) and its position error RMS in the GPS outages (m). A drive
that fails gets its error in the last column.
"""
import argparse
import csv
import os
import sys
from concurrent.futures import ProcessPoolExecutor

import navfuse


def summarize(path):
    """One row of the table for the drive at path (runs in a worker process)."""
    try:
        r = navfuse.compare(path)
    except (OSError, ValueError) as e:
        return {"drive": path, "error": str(e)}
    m = r.metrics
    return {
        "drive": path,
        "calibration_verdict": r.summary.get("calibration_verdict", {}).get("grade", ""),
        "heading_rms_deg": m.get("heading_error_deg", {}).get("smoother", {}).get("rms_deg"),
        "outage_rms_m": m.get("gps_outage", {}).get("smoother", {}).get("rms_m"),
        "error": "",
    }


def run_pool(drives, workers):
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(summarize, drives))


def run_dask(drives, address, workers):
    from dask.distributed import Client, LocalCluster
    cluster = None if address else LocalCluster(n_workers=workers, threads_per_worker=1,
                                                processes=True, dashboard_address=None)
    with Client(address or cluster) as client:
        rows = client.gather(client.map(summarize, drives, pure=False))
    if cluster:
        cluster.close()
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("drives", nargs="+", metavar="DRIVE")
    p.add_argument("-o", "--output", required=True, help="the summary table (CSV)")
    p.add_argument("--dask", nargs="?", const="", default=None, metavar="ADDRESS",
                   help="run on Dask: a LocalCluster, or the scheduler at ADDRESS")
    p.add_argument("--workers", type=int, default=os.cpu_count(), help="worker processes")
    a = p.parse_args(argv)
    rows = run_pool(a.drives, a.workers) if a.dask is None else \
        run_dask(a.drives, a.dask, a.workers)
    fields = ["drive", "calibration_verdict", "heading_rms_deg", "outage_rms_m", "error"]
    with open(a.output, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    failed = sum(1 for r in rows if r["error"])
    print(f"many_drives: {len(rows)} drives, {failed} failed: {a.output}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
