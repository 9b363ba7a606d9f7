#!/usr/bin/env python3
"""Print the tables of docs/paper.md from a `wheg run` summary.json.

Usage:
    wheg run assets/scenarios/paper --jobs 2 --out out/paper
    python3 scripts/paper_tables.py out/paper/summary.json

Prints markdown rows for Table III (flat ground, straight line), the turning-in-place
figures (Fig. 4 e-f), Table IV (variance of the final position on Perlin terrain) and the
obstacles (Fig. 6), next to the paper's values where the paper gives any. The metrics are
the ones docs/paper.md defines:

    h avg, h S.D.  height_mean_m, height_sd_m of the scenario (means over the trials), cm
    v avg          speed_mean_m_s: distance along the start heading over the window, cm/s
    100 Y/X        largest and smallest y_over_x over the trials, x 100
    variance       final_position_variance_m2 of the scenario (about y = 0 for straight
                   lines, about the mean end point for turns), x 1e4 for cm^2

A scenario missing from the summary prints as "-". Standard library only.
"""
import json
import math
import sys

# Table III of the paper: h avg (cm), h S.D. (cm), v avg (cm/s), 100 Y/X (as printed).
TABLE_III = [
    ("direct", "Direct drive", 11.4, 1.20, 16.1, "+1.85 / -9.91"),
    ("kuramoto", "Kuramoto", 10.9, 0.60, 13.6, "+13.3 / -4.44"),
    ("hopf", "Hopf", 10.2, 0.58, 13.9, "+7.15 / -2.66"),
    ("vanderpol", "Van der Pol", 9.4, 0.47, 9.3, "-2.5 / -4.34"),
]

# Table IV of the paper (cm^2); its three "wavy 1" rows are wavy 1, 2 and 3.
TABLE_IV_COLUMNS = ["straight-kuramoto", "straight-hopf", "straight-vanderpol",
                    "turn-kuramoto", "turn-hopf"]
TABLE_IV = {
    "uniform-1": [122.14, 96.65, 138.75, 22.43, 28.17],
    "uniform-2": [265.00, 158.64, 145.04, 47.00, 35.32],
    "uniform-3": [494.26, 204.58, 412.85, 113.51, 57.09],
    "wavy-1": [121.59, 74.22, 60.26, 38.41, 17.94],
    "wavy-2": [94.43, 68.07, 85.51, 54.08, 19.17],
    "wavy-3": [29.81, 64.41, 84.12, 63.30, 14.45],
}

TURN_IN_PLACE_COMMANDED_RAD = 0.3 * 19.5  # w = 0.3 rad/s from t = 0.5 s to 20 s
OBSTACLES = [("step", "15 cm step"), ("pipe", "10 cm pipe"), ("rocks", "rocks"),
             ("pipe-rocks", "pipe + rocks")]


def spread(s, metric):
    """(min, max) of a per-trial metric over the trials that have it."""
    values = [t[metric] for t in s["trials"] if t.get(metric) is not None]
    return min(values), max(values)


def table_iii(by_name):
    print("## Table III: flat ground, straight line")
    print("| oscillator | h avg (cm) paper / ours | h S.D. (cm) paper / ours "
          "| v avg (cm/s) paper / ours | 100 Y/X max / min: paper; ours |")
    print("| --- | --- | --- | --- | --- |")
    for key, label, h, h_sd, v, yx in TABLE_III:
        s = by_name.get("flat-straight-" + key)
        if s is None:
            print(f"| {label} | {h} / - | {h_sd:.2f} / - | {v} / - | {yx}; - |")
            continue
        lo, hi = spread(s, "y_over_x")
        print(f"| {label} | {h} / {100 * s['height_mean_m']:.2f} "
              f"| {h_sd:.2f} / {100 * s['height_sd_m']:.2f} "
              f"| {v} / {100 * s['speed_mean_m_s']:.1f} "
              f"| {yx}; {100 * hi:+.1f} / {100 * lo:+.1f} |")
    print()
    print("path speed - speed (cm/s): " + ", ".join(
        f"{key} {100 * (s['path_speed_m_s'] - s['speed_mean_m_s']):.1f}"
        for key, *_ in TABLE_III if (s := by_name.get("flat-straight-" + key))))
    print()


def turn_in_place(by_name):
    print("## Turning in place (Fig. 4 e-f), "
          f"{TURN_IN_PLACE_COMMANDED_RAD:.2f} rad commanded")
    for key in ("kuramoto", "hopf"):
        s = by_name.get("flat-turn-" + key)
        if s is None:
            continue
        lo, hi = spread(s, "yaw_change_rad")
        mean = s["yaw_change_rad"]
        off = max(math.hypot(t["final_x_m"], t["final_y_m"]) for t in s["trials"])
        print(f"- {key}: turned {mean:.2f} rad on average ({lo:.2f}-{hi:.2f}), "
              f"{100 * mean / TURN_IN_PLACE_COMMANDED_RAD:.0f} % of the command; "
              f"centre within {100 * off:.1f} cm of the start")
    print()


def table_iv(by_name):
    print("## Table IV: variance of the final position (cm^2), paper / ours")
    print("| terrain | straight Kura paper / ours | straight Hopf | straight V.d.P. "
          "| turn Kura | turn Hopf |")
    print("| --- | --- | --- | --- | --- | --- |")
    for terrain, paper in TABLE_IV.items():
        cells = []
        for column, ref in zip(TABLE_IV_COLUMNS, paper):
            s = by_name.get(f"{terrain}-{column}")
            ours = "-" if s is None else f"{1e4 * s['final_position_variance_m2']:.0f}"
            cells.append(f"{ref:.0f} / {ours}")
        print(f"| {terrain.replace('-', ' ')} | " + " | ".join(cells) + " |")
    print()


def obstacles(by_name):
    print("## Obstacles (Fig. 6)")
    print("| obstacle | crossed | notes |")
    print("| --- | --- | --- |")
    for key, label in OBSTACLES:
        s = by_name.get(key + "-climb-hopf")
        if s is None:
            print(f"| {label} | - | - |")
            continue
        crossed = sum(1 for t in s["trials"] if t.get("obstacle_crossed"))
        ends = ", ".join(f"({t['final_x_m']:.2f}, {t['final_y_m']:+.2f})"
                         for t in s["trials"])
        verdict = "passed" if s["passed"] else "expectation fails"
        print(f"| {label} | {crossed} of {len(s['trials'])} "
              f"| end points (x, y) m: {ends}; {verdict} |")
    print()


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        summary = json.load(f)
    by_name = {s["name"]: s for s in summary["scenarios"]}
    table_iii(by_name)
    turn_in_place(by_name)
    table_iv(by_name)
    obstacles(by_name)


if __name__ == "__main__":
    main()
