#!/usr/bin/env python3
"""Extract the GPS columns of the real road logs into data/logs/*_gps.csv (route import tests).

Standard library only. Usage (from the repository root):

    python3 scripts/prepare_gps.py /work/shared/data data

The 2 Hz copies made by prepare_data.py drop latitude and longitude. This script keeps, from the
original logs, the time and the GPS columns under their original names, one row per distinct fix:
a row is written whenever latitude, longitude or elevation differs from the previous row (the
20 Hz BEV logs repeat each 1 Hz fix about 20 times). Values are copied as text, unchanged.
"""
import csv
import os
import sys

FILES = {
    "bev_motives_road_001_urban_20hz.csv": ("bev_motives_road_001_urban_gps.csv",
                                            ["t_s", "lat_deg", "lon_deg", "elevation_m"]),
    "bev_motives_road_027_expressway_20hz.csv": ("bev_motives_road_027_expressway_gps.csv",
                                                 ["t_s", "lat_deg", "lon_deg", "elevation_m"]),
    "truck_isuzu_class4_road_5hz.csv": ("truck_isuzu_class4_road_gps.csv",
                                        ["t_s", "gps_lat_deg", "gps_lon_deg", "gps_alt_m"]),
}


def main(src, dst):
    for name, (out, cols) in FILES.items():
        with open(os.path.join(src, "logs", name), newline="") as f:
            rows = list(csv.DictReader(f))
        kept, prev = [], None
        for r in rows:
            key = tuple(r[c] for c in cols[1:])
            if key != prev:
                kept.append([r[c] for c in cols])
                prev = key
        with open(os.path.join(dst, "logs", out), "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(cols)
            w.writerows(kept)
        print(f"{out}: {len(kept)} fixes of {len(rows)} rows")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
