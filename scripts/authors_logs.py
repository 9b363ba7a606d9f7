#!/usr/bin/env python3
"""Measure the authors' logged Webots runs (docs/authors.md).

Usage:
    python3 scripts/authors_logs.py --turn TURN.csv --climb CLIMB0.csv CLIMB1.csv [--json]

A log has one row per world step and no header: time (ms), x, y, z (m) of the robot node,
then roll, pitch, yaw (rad, extrinsic x-y-z: yaw about world z, counter-clockwise
positive seen from above, as in wheg; negative pitch is nose up). Blank lines and CRLF
endings are accepted; a malformed row stops the script with the file and line.

Figures (the windows and thresholds are options, defaults below):

  turn run
    straight phase [1.5, 3] s: path speed, yaw rate (least-squares slope) and yaw change
    turn window [4 s, end of log]: yaw rate (least-squares slope of the unwrapped yaw),
      path speed (sum of chords between samples 0.25 s apart, over the window's duration),
      radius = path speed / |yaw rate|, and a least-squares circle fit as a cross-check
  climbs (block: near face x = 0.5 m, far face x = 1.2 m, top z = 0.12 m)
    wheel centres: the anchors (x, y) = (0.15, 0.24), (0.15, -0.24), (-0.15, 0.24),
      (-0.16, -0.24) m, 0.02 m below the node, rotated by roll, pitch, yaw
    climb start: first sample with pitch <= -0.1 rad (nose up >= 0.1 rad)
    all on top: first sample after the start from which, for 0.5 s, every wheel centre is
      past the near face (x > 0.5 m) and at least 0.065 m (the plates' radius) above the top
    on-top window: from all-on-top to the first of: 23 s (command change), a wheel centre
      reaching the far face (x >= 1.2 m), the on-top condition failing, the end of the log
    speed on top: least-squares slope of the node's x over the on-top window
    wheel-centre height: the four wheel centres' mean z minus the top, over that window
    max nose-up: the largest -pitch from the log's start to the end of the on-top window
    level again (cross-check of all-on-top): first sample after the max nose-up with
      |pitch| <= 0.01 rad
  spread of the climbs: min, max and max - min of each figure

Python 3 standard library only.
"""

import argparse
import json
import math
import sys

FIELDS = 7


class LogError(Exception):
    pass


def read_log(path):
    """Rows (t s, x, y, z, roll, pitch, yaw) of a log; LogError names file and line."""
    rows = []
    with open(path, "r", newline="") as f:
        text = f.read()
    for n, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line:
            continue
        parts = [p.strip() for p in line.split(",")]
        if len(parts) != FIELDS:
            raise LogError("%s:%d: expected %d comma-separated numbers, got %d: %r"
                           % (path, n, FIELDS, len(parts), line[:80]))
        try:
            values = [float(p) for p in parts]
        except ValueError:
            raise LogError("%s:%d: not a number in %r" % (path, n, line[:80]))
        if not all(math.isfinite(v) for v in values):
            raise LogError("%s:%d: non-finite value in %r" % (path, n, line[:80]))
        values[0] /= 1000.0
        if rows and values[0] <= rows[-1][0]:
            raise LogError("%s:%d: time %.3f s does not increase (previous %.3f s)"
                           % (path, n, values[0], rows[-1][0]))
        rows.append(tuple(values))
    if len(rows) < 2:
        raise LogError("%s: fewer than two rows" % path)
    return rows


def gaps(rows):
    """Steps longer than 1.5 x the median step, as (t_before, t_after)."""
    steps = sorted(b[0] - a[0] for a, b in zip(rows, rows[1:]))
    median = steps[len(steps) // 2]
    return median, [(a[0], b[0]) for a, b in zip(rows, rows[1:]) if b[0] - a[0] > 1.5 * median]


def unwrap(angles):
    out = [angles[0]]
    for a in angles[1:]:
        d = a - out[-1]
        d -= 2 * math.pi * round(d / (2 * math.pi))
        out.append(out[-1] + d)
    return out


def slope(ts, vs):
    n = len(ts)
    mt = sum(ts) / n
    mv = sum(vs) / n
    stt = sum((t - mt) ** 2 for t in ts)
    if stt == 0:
        return float("nan")
    return sum((t - mt) * (v - mv) for t, v in zip(ts, vs)) / stt


def window(rows, t0, t1):
    w = [r for r in rows if t0 - 1e-9 <= r[0] <= t1 + 1e-9]
    if len(w) < 2:
        raise LogError("window [%.3f, %.3f] s holds fewer than two samples" % (t0, t1))
    return w


def path_speed(rows, chord):
    """Sum of chords between samples about `chord` s apart, over the duration."""
    picked = [rows[0]]
    for r in rows[1:]:
        if r[0] - picked[-1][0] >= chord - 1e-9:
            picked.append(r)
    if picked[-1] is not rows[-1]:
        picked.append(rows[-1])
    length = sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(picked, picked[1:]))
    return length / (rows[-1][0] - rows[0][0])


def solve3(a, b):
    """Gaussian elimination with partial pivoting for a 3 x 3 system."""
    m = [list(a[i]) + [b[i]] for i in range(3)]
    for c in range(3):
        p = max(range(c, 3), key=lambda r: abs(m[r][c]))
        if abs(m[p][c]) < 1e-300:
            return None
        m[c], m[p] = m[p], m[c]
        for r in range(c + 1, 3):
            f = m[r][c] / m[c][c]
            for k in range(c, 4):
                m[r][k] -= f * m[c][k]
    x = [0.0] * 3
    for r in (2, 1, 0):
        x[r] = (m[r][3] - sum(m[r][k] * x[k] for k in range(r + 1, 3))) / m[r][r]
    return x


def circle_fit(rows):
    """Least-squares (Kasa) circle through the (x, y) points: (cx, cy, radius) or None."""
    mx = sum(r[1] for r in rows) / len(rows)
    my = sum(r[2] for r in rows) / len(rows)
    ata = [[0.0] * 3 for _ in range(3)]
    atb = [0.0] * 3
    for r in rows:
        x, y = r[1] - mx, r[2] - my
        row = (x, y, 1.0)
        rhs = x * x + y * y
        for i in range(3):
            atb[i] += row[i] * rhs
            for j in range(3):
                ata[i][j] += row[i] * row[j]
    s = solve3(ata, atb)
    if s is None:
        return None
    cx, cy = s[0] / 2, s[1] / 2
    rr = s[2] + cx * cx + cy * cy
    if rr <= 0:
        return None
    return cx + mx, cy + my, math.sqrt(rr)


def analyse_turn(rows, straight, turn, chord):
    end = rows[-1][0]
    s0, s1 = straight
    t0, t1 = turn[0], (turn[1] if turn[1] is not None else end)
    out = {"log_start_s": rows[0][0], "log_end_s": end}
    sw = window(rows, s0, s1)
    syaw = unwrap([r[6] for r in sw])
    out["straight"] = {
        "window_s": [sw[0][0], sw[-1][0]],
        "path_speed_m_s": path_speed(sw, chord),
        "yaw_rate_rad_s": slope([r[0] for r in sw], syaw),
        "yaw_change_rad": syaw[-1] - syaw[0],
    }
    tw = window(rows, t0, t1)
    tyaw = unwrap([r[6] for r in tw])
    rate = slope([r[0] for r in tw], tyaw)
    speed = path_speed(tw, chord)
    fit = circle_fit(tw)
    out["turn"] = {
        "window_s": [tw[0][0], tw[-1][0]],
        "yaw_rate_rad_s": rate,
        "direction": "clockwise" if rate < 0 else "counter-clockwise",
        "yaw_change_rad": tyaw[-1] - tyaw[0],
        "path_speed_m_s": speed,
        "radius_m": speed / abs(rate) if rate else float("inf"),
        "circle_fit_radius_m": fit[2] if fit else None,
        "circle_fit_centre_m": [fit[0], fit[1]] if fit else None,
    }
    return out


def wheel_centres(r, anchors, drop):
    """World positions of the wheel centres for the row r = (t, x, y, z, roll, pitch, yaw)."""
    _, x, y, z, a, b, g = r
    ca, sa, cb, sb, cg, sg = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(g), math.sin(g)
    out = []
    for px, py in anchors:
        pz = -drop
        # R = Rz(yaw) Ry(pitch) Rx(roll) (extrinsic x-y-z)
        qx, qy, qz = px, ca * py - sa * pz, sa * py + ca * pz
        wx, wy, wz = cb * qx + sb * qz, qy, -sb * qx + cb * qz
        out.append((x + cg * wx - sg * wy, y + sg * wx + cg * wy, z + wz))
    return out


def analyse_climb(rows, g):
    out = {"log_start_s": rows[0][0], "log_end_s": rows[-1][0]}
    centres = [wheel_centres(r, g.anchors, g.drop) for r in rows]

    def on_top(i):
        return all(c[0] > g.face and c[2] >= g.top + g.clearance for c in centres[i])

    start = next((i for i, r in enumerate(rows) if r[5] <= -g.start_pitch), None)
    out["climb_start_s"] = rows[start][0] if start is not None else None
    out["climb_start_x_m"] = rows[start][1] if start is not None else None
    out["climb_start_front_wheel_x_m"] = (max(c[0] for c in centres[start])
                                          if start is not None else None)
    top = None
    if start is not None:
        i = start
        while i < len(rows):
            if on_top(i):
                j = i
                while j < len(rows) and rows[j][0] - rows[i][0] < g.hold - 1e-9 and on_top(j):
                    j += 1
                if j < len(rows) and rows[j][0] - rows[i][0] >= g.hold - 1e-9:
                    top = i
                    break
                i = j + 1
            else:
                i += 1
    out["all_on_top_s"] = rows[top][0] if top is not None else None
    out["climb_duration_s"] = (rows[top][0] - rows[start][0]) if top is not None else None
    end = None
    reason = None
    if top is not None:
        end = top
        while end + 1 < len(rows):
            k = end + 1
            if rows[k][0] > g.command_change:
                reason = "command change"
                break
            if max(c[0] for c in centres[k]) >= g.far_face:
                reason = "far face"
                break
            if not on_top(k):
                reason = "left the top"
                break
            end = k
        else:
            reason = "end of log"
    upto = end if end is not None else len(rows) - 1
    k = max(range(upto + 1), key=lambda i: -rows[i][5])
    out["max_nose_up_rad"] = -rows[k][5]
    out["max_nose_up_deg"] = math.degrees(-rows[k][5])
    out["max_nose_up_at_s"] = rows[k][0]
    level = next((i for i in range(k, len(rows)) if abs(rows[i][5]) <= g.level_pitch), None)
    out["level_after_max_s"] = rows[level][0] if level is not None else None
    if top is not None and end > top:
        w = range(top, end + 1)
        heights = [sum(c[2] for c in centres[i]) / len(centres[i]) - g.top for i in w]
        out["top_window_s"] = [rows[top][0], rows[end][0]]
        out["top_window_end"] = reason
        out["top_window_length_s"] = rows[end][0] - rows[top][0]
        out["speed_on_top_m_s"] = slope([rows[i][0] for i in w], [rows[i][1] for i in w])
        out["wheel_height_above_top_m"] = sum(heights) / len(heights)
        out["wheel_height_above_top_min_m"] = min(heights)
        out["wheel_height_above_top_max_m"] = max(heights)
    else:
        out["top_window_s"] = None
        out["top_window_end"] = reason
        out["top_window_length_s"] = None
        out["speed_on_top_m_s"] = None
        out["wheel_height_above_top_m"] = None
        out["wheel_height_above_top_min_m"] = None
        out["wheel_height_above_top_max_m"] = None
    return out


SPREAD_KEYS = ["climb_start_s", "all_on_top_s", "climb_duration_s", "max_nose_up_rad",
               "speed_on_top_m_s", "wheel_height_above_top_m"]


def spread(climbs):
    out = {}
    for key in SPREAD_KEYS:
        vals = [c[key] for c in climbs if c.get(key) is not None]
        if len(vals) == len(climbs) and vals:
            out[key] = {"min": min(vals), "max": max(vals), "range": max(vals) - min(vals)}
        else:
            out[key] = None
    return out


def fmt(v, unit="", digits=3):
    if v is None:
        return "-"
    return ("%." + str(digits) + "f%s") % (v, unit)


def print_text(result):
    if "turn" in result:
        t = result["turn"]
        print("turn: %s (%s to %s s, step %.3f s, gaps %d)"
              % (t["file"], fmt(t["log_start_s"]), fmt(t["log_end_s"]), t["step_s"], len(t["gaps"])))
        s = t["straight"]
        print("  straight %s-%s s: path speed %s m/s, yaw rate %s rad/s, yaw change %s rad"
              % (fmt(s["window_s"][0], "", 2), fmt(s["window_s"][1], "", 2),
                 fmt(s["path_speed_m_s"], "", 4), fmt(s["yaw_rate_rad_s"], "", 4),
                 fmt(s["yaw_change_rad"], "", 4)))
        u = t["turn"]
        print("  turn %s-%s s: yaw rate %s rad/s (%s), path speed %s m/s, radius %s m,"
              " circle fit %s m, yaw change %s rad"
              % (fmt(u["window_s"][0], "", 2), fmt(u["window_s"][1], "", 2),
                 fmt(u["yaw_rate_rad_s"], "", 4), u["direction"], fmt(u["path_speed_m_s"], "", 4),
                 fmt(u["radius_m"]), fmt(u["circle_fit_radius_m"]), fmt(u["yaw_change_rad"], "", 4)))
    for c in result.get("climbs", []):
        print("climb: %s (%s to %s s, step %.3f s, gaps %d)"
              % (c["file"], fmt(c["log_start_s"]), fmt(c["log_end_s"]), c["step_s"], len(c["gaps"])))
        print("  start %s s (node x %s m, front wheel x %s m), all on top %s s, duration %s s"
              % (fmt(c["climb_start_s"]), fmt(c["climb_start_x_m"]),
                 fmt(c["climb_start_front_wheel_x_m"]), fmt(c["all_on_top_s"]),
                 fmt(c["climb_duration_s"])))
        print("  max nose-up %s rad (%s deg) at %s s; level again (|pitch| <= %s) at %s s"
              % (fmt(c["max_nose_up_rad"]), fmt(c["max_nose_up_deg"], "", 1),
                 fmt(c["max_nose_up_at_s"]), c["level_pitch_rad"], fmt(c["level_after_max_s"])))
        w = c["top_window_s"]
        print("  on top %s-%s s (%s s, ends: %s): speed %s m/s, wheel centres %s m above the top"
              " (min %s, max %s)"
              % (fmt(w[0] if w else None), fmt(w[1] if w else None),
                 fmt(c["top_window_length_s"]), c["top_window_end"],
                 fmt(c["speed_on_top_m_s"], "", 4), fmt(c["wheel_height_above_top_m"], "", 4),
                 fmt(c["wheel_height_above_top_min_m"], "", 4),
                 fmt(c["wheel_height_above_top_max_m"], "", 4)))
    if "climb_spread" in result:
        print("climb spread (min / max / range):")
        for key, v in result["climb_spread"].items():
            if v is None:
                print("  %s: -" % key)
            else:
                print("  %s: %s / %s / %s" % (key, fmt(v["min"], "", 4), fmt(v["max"], "", 4),
                                             fmt(v["range"], "", 4)))


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--turn", metavar="PATH")
    p.add_argument("--climb", metavar="PATH", nargs="+", default=[])
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--straight-window", type=float, nargs=2, default=[1.5, 3.0], metavar=("T0", "T1"))
    p.add_argument("--turn-start", type=float, default=4.0, help="s; the window runs to --turn-end")
    p.add_argument("--turn-end", type=float, default=None, help="s (default: end of log)")
    p.add_argument("--chord", type=float, default=0.25, help="s between samples for the path length")
    p.add_argument("--face", type=float, default=0.5, help="block near face x, m")
    p.add_argument("--far-face", type=float, default=1.2, help="block far face x, m")
    p.add_argument("--top", type=float, default=0.12, help="block top z, m")
    p.add_argument("--clearance", type=float, default=0.065, help="wheel centre above the top, m")
    p.add_argument("--drop", type=float, default=0.02, help="wheel-centre plane below the node, m")
    p.add_argument("--start-pitch", type=float, default=0.1, help="nose-up angle of the climb start, rad")
    p.add_argument("--level-pitch", type=float, default=0.01,
                   help="rad; |pitch| of the cross-check 'level again after the max nose-up'")
    p.add_argument("--hold", type=float, default=0.5, help="s the on-top condition must last")
    p.add_argument("--command-change", type=float, default=23.0, help="s; the on-top window ends here")
    a = p.parse_args(argv)
    a.anchors = [(0.15, 0.24), (0.15, -0.24), (-0.15, 0.24), (-0.16, -0.24)]
    if not a.turn and not a.climb:
        p.error("give --turn PATH and/or --climb PATH...")
    return a


def run(argv):
    a = parse_args(argv)
    result = {}
    if a.turn:
        rows = read_log(a.turn)
        t = analyse_turn(rows, a.straight_window, (a.turn_start, a.turn_end), a.chord)
        t["file"] = a.turn
        t["step_s"], t["gaps"] = gaps(rows)
        result["turn"] = t
    climbs = []
    for path in a.climb:
        rows = read_log(path)
        c = analyse_climb(rows, a)
        c["file"] = path
        c["level_pitch_rad"] = a.level_pitch
        c["step_s"], c["gaps"] = gaps(rows)
        climbs.append(c)
    if climbs:
        result["climbs"] = climbs
    if len(climbs) > 1:
        result["climb_spread"] = spread(climbs)
    return a, result


def main(argv=None):
    try:
        a, result = run(sys.argv[1:] if argv is None else argv)
    except (LogError, OSError) as e:
        print("authors_logs: %s" % e, file=sys.stderr)
        return 1
    if a.json:
        print(json.dumps(result, indent=2, sort_keys=True))
    else:
        print_text(result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
