#!/usr/bin/env python3
"""Tests of scripts/authors_logs.py on synthetic logs with known figures.

Run: python3 -m unittest discover -s tests/scripts   (or python3 tests/scripts/test_authors_logs.py)
Python 3 standard library only.
"""

import io
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest
from contextlib import redirect_stdout

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "authors_logs.py")
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))

import authors_logs  # noqa: E402

STEP_MS = 5


def rows_to_text(rows, newline="\n", trailing=True):
    lines = [",".join(repr(v) for v in r) for r in rows]
    return newline.join(lines) + (newline if trailing else "")


def turn_log(v_straight=0.05, v_turn=0.064, radius=0.8, clockwise=True, yaw0=0.0,
             t_turn=3.0, t_end=10.6):
    """Straight along yaw0 at v_straight until t_turn, then a circle of the given radius."""
    rows = []
    sign = -1.0 if clockwise else 1.0
    rate = sign * v_turn / radius
    x = y = 0.0
    ms = 1005
    # position at t_turn, then the circle's centre to the side of the heading
    xt = v_straight * (t_turn - 1.005) * math.cos(yaw0)
    yt = v_straight * (t_turn - 1.005) * math.sin(yaw0)
    cx = xt - sign * radius * math.sin(yaw0)
    cy = yt + sign * radius * math.cos(yaw0)
    while ms <= t_end * 1000 + 1e-6:
        t = ms / 1000.0
        if t <= t_turn:
            d = v_straight * (t - 1.005)
            x, y, yaw = d * math.cos(yaw0), d * math.sin(yaw0), yaw0
        else:
            yaw = yaw0 + rate * (t - t_turn)
            x = cx + sign * radius * math.sin(yaw)
            y = cy - sign * radius * math.cos(yaw)
        wrapped = math.atan2(math.sin(yaw), math.cos(yaw))
        rows.append((ms, x, y, 0.1, 0.0, 0.0, wrapped))
        ms += STEP_MS
    return rows


def climb_log(shift=0.0, bump=0.3, v=0.05, t_end=25.0):
    """A climb: nose-up bump -bump sin(pi (t - 5 - shift) / 10) over [5, 15] + shift s, the
    node rising from 0.12 to 0.25 m meanwhile, x = 0.66 + v (t - 16 - shift): the right
    rear wheel centre (x - 0.16 at zero pitch) passes the face x = 0.5 at 16 + shift s."""
    rows = []
    ms = 1005
    while ms <= t_end * 1000 + 1e-6:
        t = ms / 1000.0
        s = t - shift
        pitch = -bump * math.sin(math.pi * (s - 5) / 10) if 5 <= s <= 15 else 0.0
        z = 0.12 + 0.13 * min(1.0, max(0.0, (s - 5) / 10))
        x = 0.66 + v * (s - 16)
        rows.append((ms, x, 0.0, z, 0.0, pitch, 0.0))
        ms += STEP_MS
    return rows


class Tmp(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def write(self, name, text):
        path = os.path.join(self.dir.name, name)
        with open(path, "w", newline="") as f:
            f.write(text)
        return path

    def measure(self, *argv):
        out = io.StringIO()
        with redirect_stdout(out):
            rc = authors_logs.main(list(argv) + ["--json"])
        self.assertEqual(rc, 0)
        return json.loads(out.getvalue())


class TurnTest(Tmp):
    def test_straight_and_circle(self):
        path = self.write("turn.csv", rows_to_text(turn_log()))
        r = self.measure("--turn", path)["turn"]
        s = r["straight"]
        self.assertAlmostEqual(s["path_speed_m_s"], 0.05, places=6)
        self.assertAlmostEqual(s["yaw_rate_rad_s"], 0.0, places=9)
        self.assertAlmostEqual(s["yaw_change_rad"], 0.0, places=9)
        u = r["turn"]
        self.assertEqual(u["window_s"], [4.0, 10.6])
        self.assertAlmostEqual(u["yaw_rate_rad_s"], -0.08, places=6)
        self.assertEqual(u["direction"], "clockwise")
        self.assertAlmostEqual(u["path_speed_m_s"], 0.064, places=5)
        self.assertAlmostEqual(u["radius_m"], 0.8, places=3)
        self.assertAlmostEqual(u["circle_fit_radius_m"], 0.8, places=4)

    def test_counter_clockwise_across_the_wrap(self):
        # heading starts near +pi: the logged yaw wraps to -pi during the turn
        path = self.write("turn.csv", rows_to_text(turn_log(clockwise=False, yaw0=3.0, radius=0.5)))
        u = self.measure("--turn", path)["turn"]["turn"]
        self.assertEqual(u["direction"], "counter-clockwise")
        self.assertAlmostEqual(u["yaw_rate_rad_s"], 0.128, places=6)
        self.assertAlmostEqual(u["radius_m"], 0.5, places=3)

    def test_window_options(self):
        path = self.write("turn.csv", rows_to_text(turn_log()))
        r = self.measure("--turn", path, "--turn-start", "5", "--turn-end", "8",
                         "--straight-window", "1.2", "2.8")["turn"]
        self.assertEqual(r["turn"]["window_s"], [5.0, 8.0])
        self.assertEqual(r["straight"]["window_s"], [1.2, 2.8])
        self.assertAlmostEqual(r["turn"]["radius_m"], 0.8, places=3)


class ClimbTest(Tmp):
    def test_one_climb(self):
        path = self.write("climb.csv", rows_to_text(climb_log()))
        r = self.measure("--climb", path)
        self.assertNotIn("climb_spread", r)
        c = r["climbs"][0]
        start = 5 + 10 * math.asin(1 / 3.0) / math.pi
        self.assertAlmostEqual(c["climb_start_s"], start, delta=0.006)
        self.assertAlmostEqual(c["all_on_top_s"], 16.0, delta=0.006)
        self.assertAlmostEqual(c["climb_duration_s"], 16.0 - start, delta=0.011)
        self.assertAlmostEqual(c["max_nose_up_rad"], 0.3, places=4)
        self.assertAlmostEqual(c["max_nose_up_at_s"], 10.0, delta=0.006)
        self.assertEqual(c["top_window_end"], "command change")
        self.assertAlmostEqual(c["top_window_s"][1], 23.0, delta=0.006)
        self.assertAlmostEqual(c["speed_on_top_m_s"], 0.05, places=6)
        self.assertAlmostEqual(c["wheel_height_above_top_m"], 0.11, places=6)

    def test_far_face_ends_the_top_window(self):
        # faster: the front wheel centres (x + 0.15) reach x = 1.2 at 16 + 0.39 / 0.1 = 19.9 s
        path = self.write("climb.csv", rows_to_text(climb_log(v=0.1)))
        c = self.measure("--climb", path)["climbs"][0]
        self.assertEqual(c["top_window_end"], "far face")
        self.assertAlmostEqual(c["top_window_s"][1], 19.9, delta=0.006)
        self.assertAlmostEqual(c["speed_on_top_m_s"], 0.1, places=6)

    def test_no_climb(self):
        rows = [(ms, 0.001 * ms, 0.0, 0.1, 0.0, 0.0, 0.0) for ms in range(1005, 5000, 5)]
        c = self.measure("--climb", self.write("flat.csv", rows_to_text(rows)))["climbs"][0]
        self.assertIsNone(c["climb_start_s"])
        self.assertIsNone(c["all_on_top_s"])
        self.assertIsNone(c["speed_on_top_m_s"])

    def test_spread_of_two_climbs(self):
        a = self.write("a.csv", rows_to_text(climb_log()))
        b = self.write("b.csv", rows_to_text(climb_log(shift=1.0, bump=0.35)))
        s = self.measure("--climb", a, b)["climb_spread"]
        self.assertAlmostEqual(s["climb_start_s"]["range"], 1.0 + 10 * (math.asin(0.1 / 0.35) - math.asin(1 / 3.0)) / math.pi, delta=0.011)
        self.assertAlmostEqual(s["all_on_top_s"]["range"], 1.0, delta=0.011)
        self.assertAlmostEqual(s["max_nose_up_rad"]["min"], 0.3, places=4)
        self.assertAlmostEqual(s["max_nose_up_rad"]["max"], 0.35, places=4)
        self.assertAlmostEqual(s["speed_on_top_m_s"]["range"], 0.0, places=6)
        self.assertAlmostEqual(s["wheel_height_above_top_m"]["range"], 0.0, places=6)


class ParseTest(Tmp):
    def test_crlf_blank_lines_no_trailing_newline(self):
        rows = climb_log(t_end=3.0)
        text = rows_to_text(rows[:10], "\r\n") + "\r\n\r\n   \r\n" + rows_to_text(rows[10:], "\r\n", trailing=False)
        got = authors_logs.read_log(self.write("x.csv", text))
        self.assertEqual(len(got), len(rows))
        self.assertAlmostEqual(got[-1][0], rows[-1][0] / 1000.0)

    def test_malformed_row_names_file_and_line(self):
        path = self.write("bad.csv", "1005,0,0,0,0,0,0\n\n1010,0,0,0\n")
        with self.assertRaises(authors_logs.LogError) as e:
            authors_logs.read_log(path)
        self.assertIn("bad.csv:3:", str(e.exception))
        path = self.write("nan.csv", "1005,0,0,0,0,0,0\n1010,0,zero,0,0,0,0\n")
        with self.assertRaises(authors_logs.LogError) as e:
            authors_logs.read_log(path)
        self.assertIn("nan.csv:2:", str(e.exception))

    def test_time_must_increase(self):
        path = self.write("back.csv", "1005,0,0,0,0,0,0\n1010,0,0,0,0,0,0\n1010,0,0,0,0,0,0\n")
        with self.assertRaises(authors_logs.LogError) as e:
            authors_logs.read_log(path)
        self.assertIn("back.csv:3:", str(e.exception))

    def test_gaps_are_reported(self):
        rows = [r for r in climb_log(t_end=3.0) if not 2000 < r[0] < 2100]
        c = self.measure("--climb", self.write("gap.csv", rows_to_text(rows)))["climbs"][0]
        self.assertAlmostEqual(c["step_s"], 0.005)
        self.assertEqual(len(c["gaps"]), 1)
        self.assertAlmostEqual(c["gaps"][0][0], 2.0)
        self.assertAlmostEqual(c["gaps"][0][1], 2.1)

    def test_command_line(self):
        good = self.write("turn.csv", rows_to_text(turn_log()))
        out = subprocess.run([sys.executable, SCRIPT, "--turn", good], capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("radius 0.800 m", out.stdout)
        bad = self.write("bad.csv", "1005,0,0\n")
        out = subprocess.run([sys.executable, SCRIPT, "--turn", bad], capture_output=True, text=True)
        self.assertEqual(out.returncode, 1)
        self.assertIn("bad.csv:1:", out.stderr)


if __name__ == "__main__":
    unittest.main()
