#!/usr/bin/env python3
"""Regenerate the small real-data copies in data/logs and data/routes from the shared data set.

Standard library only. Usage (from the repository root):

    python3 scripts/prepare_data.py /work/shared/data data

* BEV car logs (20 Hz): block means over 0.5 s (10 samples) -> 2 Hz. A block mean is a boxcar
  anti-alias filter followed by decimation; it keeps the energy integral of every channel exactly
  (mean over the block x 0.5 s = sum x 0.05 s). Row k has t = 0.5 k and averages the 20 Hz samples
  with t in [0.5 k - 0.25, 0.5 k + 0.25). Only the columns later tests need are kept, with their
  original names.
* Truck log (5 Hz): copied row by row, keeping a column subset.
* Long-haul grade route (20 m grid): one point every 100 m; grade is the mean over the five 20 m
  samples centred on the point (x - 40 ... x + 40 m), elevation and observed speed are the values
  at the point.
* Singapore bus 185 profile, events, measured run: copied unchanged.
"""
import csv
import os
import shutil
import sys

CAR = {
    "bev_motives_road_001_urban_20hz.csv": "bev_motives_road_001_urban_2hz.csv",
    "bev_motives_road_027_expressway_20hz.csv": "bev_motives_road_027_expressway_2hz.csv",
    "bev_motives_dyno_udds_20hz.csv": "bev_motives_dyno_udds_2hz.csv",
    "bev_motives_dyno_hwfet_20hz.csv": "bev_motives_dyno_hwfet_2hz.csv",
}
CAR_KEEP = ["speed_kmh", "sched_speed_kmh", "batt_current_A", "batt_voltage_V",
            "batt_current2_A", "batt_voltage2_V", "batt_power_W", "elevation_m"]
DIGITS = {"speed_kmh": 3, "sched_speed_kmh": 3, "batt_current_A": 3, "batt_voltage_V": 3,
          "batt_current2_A": 3, "batt_voltage2_V": 3, "batt_power_W": 2, "elevation_m": 2}
TRUCK_KEEP = ["t_s", "wheel_speed_kmh", "gps_speed_kmh", "gps_alt_m", "accel_pedal_pct",
              "eng_speed_rpm", "eng_torque_actual_pct", "eng_torque_actual_Nm", "fuel_rate_Lph"]


def read(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        return header, [row for row in r if row]


def fmt(x, d):
    s = f"{x:.{d}f}"
    return "0" if s.strip("-0.") == "" else s.rstrip("0").rstrip(".") if "." in s else s


def car(src, dst, period=0.5):
    header, rows = read(src)
    it = header.index("t_s")
    keep = [c for c in CAR_KEEP if c in header]
    idx = [header.index(c) for c in keep]
    blocks = {}
    for row in rows:
        t = float(row[it])
        k = int((t + period / 2) // period + 1e-9)
        blocks.setdefault(k, []).append([float(row[i]) for i in idx])
    with open(dst, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t_s"] + keep)
        for k in sorted(blocks):
            b = blocks[k]
            means = [sum(r[j] for r in b) / len(b) for j in range(len(keep))]
            w.writerow([fmt(k * period, 2)] + [fmt(m, DIGITS[c]) for m, c in zip(means, keep)])


def truck(src, dst):
    header, rows = read(src)
    idx = [header.index(c) for c in TRUCK_KEEP]
    with open(dst, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(TRUCK_KEEP)
        for row in rows:
            w.writerow([row[i] for i in idx])


def longhaul(src, dst, step=100.0):
    header, rows = read(src)
    ix, ig, ie, iv = (header.index(c) for c in
                      ("distance_m", "grade", "elevation_rel_m", "observed_speed_kmh"))
    pts = [(float(r[ix]), float(r[ig]), r[ie], r[iv]) for r in rows]
    with open(dst, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["distance_m", "grade", "elevation_rel_m", "observed_speed_kmh"])
        n = len(pts)
        for i, (x, _, e, v) in enumerate(pts):
            last = i == n - 1
            if abs(x / step - round(x / step)) > 1e-6 and not last:
                continue
            win = [p[1] for p in pts[max(0, i - 5):i + 6] if abs(p[0] - x) <= 0.4 * step + 1e-6]
            w.writerow([fmt(x, 1), fmt(sum(win) / len(win), 6), e, v])


def speed_column(src, dst):
    """The recorded bus run's `v_mps` column alone (1 Hz from t = 0): the built-in case embeds
    it, and its positions are the trapezoidal integral (the source's `distance_m` to 1e-10 m)."""
    with open(src, newline="") as f:
        rows = list(csv.DictReader(f))
    for i, r in enumerate(rows):
        if abs(float(r["t_s"]) - i) > 1e-9:
            raise SystemExit(f"{src}: row {i + 2} is not at t = {i} s")
    with open(dst, "w", newline="") as f:
        f.write("v_mps\n")
        for r in rows:
            f.write(r["v_mps"] + "\n")


def main():
    src, dst = (sys.argv[1:3] + ["/work/shared/data", "data"][len(sys.argv[1:3]):])[:2]
    os.makedirs(os.path.join(dst, "logs"), exist_ok=True)
    os.makedirs(os.path.join(dst, "routes"), exist_ok=True)
    for a, b in CAR.items():
        car(os.path.join(src, "logs", a), os.path.join(dst, "logs", b))
    truck(os.path.join(src, "logs", "truck_isuzu_class4_road_5hz.csv"),
          os.path.join(dst, "logs", "truck_isuzu_class4_road_5hz.csv"))
    longhaul(os.path.join(src, "routes", "us_longhaul_truck_fastsim_grade.csv"),
             os.path.join(dst, "routes", "us_longhaul_truck_fastsim_grade_100m.csv"))
    for name in ("singapore_bus185_tum_profile.csv", "singapore_bus185_tum_events.csv",
                 "singapore_bus185_tum_measured.csv"):
        shutil.copyfile(os.path.join(src, "routes", name), os.path.join(dst, "routes", name))
    speed_column(os.path.join(src, "routes", "singapore_bus185_tum_measured.csv"),
                 os.path.join(dst, "routes", "singapore_bus185_tum_measured_speed.csv"))


if __name__ == "__main__":
    main()
