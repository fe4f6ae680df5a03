"""The Python module `ffd` (python/), checked against an independent NumPy evaluation of the Bernstein map and
against the `ffd` program's own --json output on the same inputs.

Run by CTest (tests/CMakeLists.txt) with PYTHONPATH at the built module and FFD_BIN at the built program; by hand:
    PYTHONPATH=build/python FFD_BIN=build/bin/ffd python3 -m unittest discover -s tests/python -v
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np

import ffd

FFD_BIN = os.environ.get("FFD_BIN", "ffd")
DATA = os.environ.get("FFD_TEST_DATA_DIR", os.path.join(os.path.dirname(__file__), "..", "data"))

# The kernel evaluates the same sum in another order (de Casteljau-free lane-major Horner, SIMD): agreement to a
# few ulps of the coordinates, scaled by the lattice size.
MAP_TOL = 1e-12
# Central differences of step 1e-5 on a cubic: truncation ~ h^2 |F'''| ~ 1e-9 plus rounding eps/h ~ 1e-11.
JAC_FD_TOL = 1e-7


def run_cli(*args, expect=0):
    r = subprocess.run([FFD_BIN, *args], capture_output=True, text=True)
    if r.returncode != expect:
        raise AssertionError(f"ffd {' '.join(args)}: exit {r.returncode}, expected {expect}\n{r.stderr}")
    return r


def cli_error_line(stderr):
    """The program's failure line without its 'ffd: ' prefix (warnings come before it)."""
    lines = [l for l in stderr.splitlines() if l.startswith("ffd: ") and not l.startswith("ffd: warning:")]
    return lines[-1][len("ffd: "):]


def same_pair(message):
    """Which intersecting pair a self-intersecting mesh's message names varies from run to run (the program's too:
    CGAL's parallel self-intersection test reports whichever pair it finds first); the rest must agree."""
    return re.sub(r"triangles \d+ and \d+ near \([^)]*\)", "triangles I and J near (...)", message)


def without_seconds(report):
    """A report without its timings (boundary_embedding.seconds), which differ from run to run."""
    if isinstance(report, dict):
        return {k: without_seconds(v) for k, v in report.items() if k != "seconds"}
    if isinstance(report, list):
        return [without_seconds(v) for v in report]
    return report


def bernstein(n, i, x):
    return math.comb(n, i) * x**i * (1.0 - x) ** (n - i)


def numpy_ffd(points, origin, axes, degree, control_points):
    """F(x) = sum_ijk B_i^l(s) B_j^m(t) B_k^n(u) P_ijk inside the box, x outside (Sederberg & Parry eq. 1), written
    directly: local coordinates by solving M stu = x - X0, the triple sum over all control points."""
    l, m, n = degree
    M = np.asarray(axes, dtype=float).T  # columns S, T, U
    stu = np.linalg.solve(M, (points - np.asarray(origin)).T).T
    P = np.asarray(control_points).reshape(l + 1, m + 1, n + 1, 3)
    s, t, u = stu[:, 0], stu[:, 1], stu[:, 2]
    out = np.zeros_like(points)
    for i in range(l + 1):
        bi = bernstein(l, i, s)
        for j in range(m + 1):
            bj = bernstein(m, j, t)
            for k in range(n + 1):
                out += (bi * bj * bernstein(n, k, u))[:, None] * P[i, j, k]
    inside = np.all((stu >= 0.0) & (stu <= 1.0), axis=1)
    out[~inside] = points[~inside]
    return out


def unit_cube(lo=(0.0, 0.0, 0.0), hi=(1.0, 1.0, 1.0)):
    """A closed, outward box mesh: 8 vertices, 12 triangles."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    V = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float) * (hi - lo) + lo
    F = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]], dtype=np.int64)
    return V, F


def displaced_stack(seed=1, degree=(3, 2, 4), lo=(-1.0, -2.0, 0.0), hi=(3.0, 2.0, 1.5), scale=0.05):
    """A lattice whose interior control points moved by up to `scale` of the box (det J stays positive)."""
    rng = np.random.default_rng(seed)
    s = ffd.Stack()
    s.add_lattice(lo, hi, degree)
    P = s.control_points()
    free = s.free_points()
    P[free] += rng.uniform(-scale, scale, size=(len(free), 3)) * (np.asarray(hi) - np.asarray(lo))
    s.set_control_points(P)
    return s


class TestStack(unittest.TestCase):
    def test_simd_target_is_one_of_the_supported(self):
        self.assertIn(ffd.simd_target(), ffd.supported_simd_targets())

    def test_building_and_listing(self):
        s = ffd.Stack()
        self.assertEqual(len(s), 0)
        self.assertEqual(s.add_lattice((0, 0, 0), (10, 4, 2), (3, 3, 3), name="bar"), 0)
        self.assertEqual(len(s), 1)
        self.assertEqual(s.types, ["bernstein"])
        st = s.stages[0]
        self.assertEqual((st["name"], st["degree"], st["control_points"], st["global"]), ("bar", [3, 3, 3], 64, False))
        np.testing.assert_array_equal(s.control_points(), s.rest_positions())
        self.assertEqual(s.index(1, 2, 3), (1 * 4 + 2) * 4 + 3)
        self.assertEqual(len(s.free_points()), 64 - 56)  # one rest layer per face: the 2x2x2 interior

    def test_save_load_round_trip_is_bit_exact(self):
        s = displaced_stack()
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "s.json")
            s.save(path)
            self.assertEqual(s.path, path)
            t = ffd.Stack.load(path)
            self.assertEqual(t.path, path)
            np.testing.assert_array_equal(t.control_points(), s.control_points())
            self.assertEqual(t.to_json(), s.to_json())
            self.assertEqual(ffd.Stack.from_json(s.to_json()).to_json(), s.to_json())

    def test_set_control_points_checks_the_count(self):
        s = ffd.Stack()
        s.add_lattice((0, 0, 0), (1, 1, 1), (2, 2, 2))
        with self.assertRaisesRegex(ValueError, "has 5 rows; the lattice of degree \\(2, 2, 2\\) has 27"):
            s.set_control_points(np.zeros((5, 3)))

    def test_edit_does_not_change_a_copy_in_use(self):
        s = displaced_stack()
        x = np.random.default_rng(3).uniform([-1, -2, 0], [3, 2, 1.5], size=(100, 3))
        before = s.map(x)
        t = ffd.Stack.from_json(s.to_json())
        s.set_control_points(s.rest_positions())
        np.testing.assert_array_equal(t.map(x), before)
        np.testing.assert_array_equal(s.map(x), x)


class TestMap(unittest.TestCase):
    def test_map_agrees_with_a_numpy_bernstein_sum(self):
        s = displaced_stack()
        rng = np.random.default_rng(7)
        x = rng.uniform([-2, -3, -0.5], [4, 3, 2], size=(5000, 3))  # some outside the box: identity there
        st = s.stages[0]
        ref = numpy_ffd(x, st["origin"], st["axes"], st["degree"], s.control_points())
        np.testing.assert_allclose(s.map(x), ref, rtol=0, atol=MAP_TOL * 5.0)

    def test_map_of_a_sheared_frame_agrees_with_numpy(self):
        s = ffd.Stack()
        origin, axes = [1.0, 0.5, -1.0], [[2.0, 0.3, 0.0], [0.4, 1.5, 0.2], [0.0, -0.3, 1.2]]
        s.add_lattice(degree=(2, 3, 2), origin=origin, axes=axes)
        P = s.control_points()
        rng = np.random.default_rng(11)
        P += rng.uniform(-0.05, 0.05, size=P.shape)  # every point moves: a global lattice
        s.set_control_points(P)
        self.assertTrue(s.stages[0]["global"])
        stu = rng.uniform(-0.1, 1.1, size=(3000, 3))
        x = np.asarray(origin) + stu @ np.asarray(axes)
        np.testing.assert_allclose(s.map(x), numpy_ffd(x, origin, axes, (2, 3, 2), P), rtol=0, atol=MAP_TOL * 4.0)

    def test_map_uses_the_array_in_place_and_accepts_strided_views(self):
        s = displaced_stack()
        x = np.random.default_rng(5).uniform([-1, -2, 0], [3, 2, 1.5], size=(1000, 3))
        ref = s.map(x)
        out = np.empty_like(x)
        self.assertIs(s.map(x, out=out), out)
        np.testing.assert_array_equal(out, ref)
        y = x.copy()
        self.assertIs(s.map(y, out=y), y)  # in place
        np.testing.assert_array_equal(y, ref)
        wide = np.zeros((1000, 6))
        wide[:, ::2] = x  # a strided view: copied once, same result
        np.testing.assert_array_equal(s.map(wide[:, ::2]), ref)
        np.testing.assert_array_equal(s.map(x.tolist()), ref)

    def test_jacobian_agrees_with_finite_differences_of_the_numpy_map(self):
        s = displaced_stack(degree=(2, 3, 2))
        st = s.stages[0]
        x = np.random.default_rng(9).uniform([-0.9, -1.9, 0.1], [2.9, 1.9, 1.4], size=(200, 3))
        J = s.jacobian(x)
        self.assertEqual(J.shape, (200, 3, 3))
        h = 1e-5
        for c in range(3):
            e = np.zeros(3)
            e[c] = h
            d = (numpy_ffd(x + e, st["origin"], st["axes"], st["degree"], s.control_points())
                 - numpy_ffd(x - e, st["origin"], st["axes"], st["degree"], s.control_points())) / (2 * h)
            np.testing.assert_allclose(J[:, :, c], d, rtol=0, atol=JAC_FD_TOL)

    def test_inverse_round_trip_and_status(self):
        s = displaced_stack()
        x = np.random.default_rng(13).uniform([-1, -2, 0], [3, 2, 1.5], size=(2000, 3))
        y = s.map(x)
        back, status = s.inverse(y, return_status=True)
        self.assertTrue(np.all((status == 0) | (status == 1)))
        np.testing.assert_allclose(back, x, rtol=0, atol=1e-9)
        # A global lattice: a point far outside its deformed box has no preimage (NaN, status no_preimage).
        g = ffd.Stack()
        g.add_lattice((0, 0, 0), (1, 1, 1), (1, 1, 1))
        g.set_control_points(g.control_points() * 1.1)
        pts, st = g.inverse(np.array([[0.5, 0.5, 0.5], [5.0, 5.0, 5.0]]), return_status=True)
        self.assertEqual(ffd.INVERSE_STATUS[st[1]], "no_preimage")
        self.assertTrue(np.all(np.isnan(pts[1])))
        np.testing.assert_allclose(pts[0], [0.5 / 1.1] * 3, atol=1e-12)

    def test_map_and_inverse_equal_the_program_bit_for_bit(self):
        s = displaced_stack()
        x = np.random.default_rng(17).uniform([-1.5, -2.5, -0.2], [3.5, 2.5, 1.7], size=(300, 3))
        with tempfile.TemporaryDirectory() as d:
            sp, pp = os.path.join(d, "s.json"), os.path.join(d, "p.txt")
            s.save(sp)
            np.savetxt(pp, x, fmt="%.17g")
            xs = np.loadtxt(pp)  # the program reads the text: the same doubles
            cli = json.loads(run_cli("map", sp, pp, "--json").stdout)
            np.testing.assert_array_equal(np.array(cli["points"]), s.map(xs))
            np.savetxt(pp, s.map(xs), fmt="%.17g")
            cli = json.loads(run_cli("inverse", sp, pp, "--json").stdout)
            np.testing.assert_array_equal(np.array(cli["points"]), s.inverse(np.loadtxt(pp)))

    def test_wrong_arrays_are_value_errors_that_name_the_argument_and_shape(self):
        s = displaced_stack()
        with self.assertRaisesRegex(ValueError, r"map: points must be an \(N, 3\) float64 array; got shape \(5, 2\)"):
            s.map(np.zeros((5, 2)))
        with self.assertRaisesRegex(ValueError, r"got shape \(3,\)"):
            s.map(np.zeros(3))
        with self.assertRaisesRegex(ValueError, r"inverse: points .* got dtype float32"):
            s.inverse(np.zeros((4, 3), dtype=np.float32))
        with self.assertRaisesRegex(ValueError, r"jacobian: points .* got dtype int64"):
            s.jacobian(np.zeros((4, 3), dtype=np.int64))
        with self.assertRaisesRegex(ValueError, r"map: out has 4 rows for 5 points"):
            s.map(np.zeros((5, 3)), out=np.zeros((4, 3)))
        with self.assertRaisesRegex(ValueError, r"map: out must be C-contiguous"):
            s.map(np.zeros((5, 3)), out=np.zeros((5, 6))[:, ::2])
        V, F = unit_cube()
        with self.assertRaisesRegex(ValueError, r"mass_properties: solid: F must be an \(M, 3\) integer .* got dtype float64"):
            ffd.mass_properties((V, F.astype(float)))
        with self.assertRaisesRegex(ValueError, r"mass_properties: solid: F: face 2 refers to vertex 8; there are 8 vertices"):
            ffd.mass_properties((V, F + 1))

    def test_the_gil_is_released_during_a_batch(self):
        s = displaced_stack()
        # Long enough (about 0.3 s here) that a stall of half of it is no scheduling hiccup of a loaded machine.
        x = np.random.default_rng(1).uniform([-1, -2, 0], [3, 2, 1.5], size=(1_200_000, 3))
        t0 = time.perf_counter()
        s.jacobian(x)
        alone = time.perf_counter() - t0
        done = threading.Event()
        ticks = []

        def work():
            s.jacobian(x)
            done.set()

        th = threading.Thread(target=work)
        th.start()
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)
        th.join()
        gaps = np.diff(ticks) if len(ticks) > 1 else [alone]
        # With the GIL held the loop would stall for the whole call; released, it keeps ticking.
        self.assertGreater(len(ticks), 5)
        self.assertLess(max(gaps), 0.5 * max(alone, 0.05), f"longest stall {max(gaps):.3f} s of a {alone:.3f} s call")


class TestReports(unittest.TestCase):
    def test_certify_is_the_check_report(self):
        with tempfile.TemporaryDirectory() as d:
            sp = os.path.join(d, "s.json")
            displaced_stack().save(sp)
            s = ffd.Stack.load(sp)
            cli = json.loads(run_cli("check", sp, "--json").stdout)
            self.assertEqual(without_seconds(s.certify()), without_seconds(cli))
            self.assertEqual(cli["verdict"], "valid")
            # A fold: the same report, and the program exits 3.
            f = ffd.Stack()
            f.add_lattice((0, 0, 0), (1, 1, 1), (2, 2, 2))
            P = f.control_points()
            P[f.index(1, 1, 1)] = [3.0, 0.5, 0.5]  # far past the far face: dF_x/ds < 0 near it
            f.set_control_points(P)
            fp = os.path.join(d, "fold.json")
            f.save(fp)
            cli = json.loads(run_cli("check", fp, "--json", expect=3).stdout)
            self.assertEqual(without_seconds(f.certify()), without_seconds(cli))
            self.assertEqual(cli["verdict"], "fold")

    def test_certify_with_a_solid(self):
        V, F = unit_cube((0.2, 0.2, 0.2), (0.8, 0.8, 0.8))
        g = ffd.Stack()
        g.add_lattice((0, 0, 0), (1, 1, 1), (1, 1, 1))
        g.set_control_points(g.control_points() * 1.1)
        r = g.certify(solid=(V, F))
        self.assertEqual(r["verdict"], "valid")
        self.assertTrue(r["stages"][0]["solid_fit"]["fits"])
        r = g.certify(solid=unit_cube((0.5, 0.5, 0.5), (1.5, 1.5, 1.5)))
        self.assertEqual(r["verdict"], "solid_outside_lattice")

    def test_mass_properties_equal_the_program(self):
        part = os.path.join(DATA, "mesh", "freecad_part_bin.stl")
        with tempfile.TemporaryDirectory() as d:
            sp = os.path.join(d, "fit.json")
            s = ffd.lattice_fit(part, degree=(2, 2, 2), margin=0.1)
            P = s.control_points()
            P[s.index(1, 1, 1)] += [0.5, -0.3, 0.8]
            s.set_control_points(P)
            s.save(sp)
            cli = json.loads(run_cli("mass", part, "--stack", sp, "--json").stdout)
            self.assertEqual(ffd.mass_properties(part, sp), cli)
            self.assertEqual(ffd.mass_properties(part, ffd.Stack.load(sp)), cli)
            plain = json.loads(run_cli("mass", part, "--json").stdout)
            self.assertEqual(ffd.mass_properties(part), plain)

    def test_mass_of_an_affine_stack_is_the_closed_form(self):
        V, F = unit_cube((0.25, 0.25, 0.25), (0.75, 0.75, 0.75))
        A = np.array([[1.2, 0.1, 0.0], [0.0, 0.9, 0.2], [0.05, 0.0, 1.1]])
        b = np.array([0.1, -0.2, 0.3])
        s = ffd.Stack()
        s.add_lattice((0, 0, 0), (1, 1, 1), (1, 1, 1))
        s.set_control_points(s.control_points() @ A.T + b)
        m = ffd.mass_properties((V, F), s)
        self.assertAlmostEqual(m["volume"], 0.125 * np.linalg.det(A), delta=1e-14)
        np.testing.assert_allclose(m["centroid"], A @ [0.5, 0.5, 0.5] + b, atol=1e-14)
        self.assertIsNone(m["input"])

    def test_classify_equals_the_program(self):
        part = os.path.join(DATA, "mesh", "freecad_part_bin.stl")
        with tempfile.TemporaryDirectory() as d:
            sp, pp = os.path.join(d, "fit.json"), os.path.join(d, "p.txt")
            s = ffd.lattice_fit(part, degree=(2, 2, 2))
            P = s.control_points()
            P[s.index(1, 1, 1)] += [0.5, -0.3, 0.8]
            s.set_control_points(P)
            s.save(sp)
            lo, hi = np.array(s.stages[0]["origin"]), np.array(s.stages[0]["origin"]) + np.diag(s.stages[0]["axes"])
            x = np.random.default_rng(2).uniform(lo, hi, size=(400, 3))
            np.savetxt(pp, x, fmt="%.17g")
            x = np.loadtxt(pp)
            cli = json.loads(run_cli("classify", part, "--stack", sp, pp, "--json").stdout)
            labels = ffd.classify(part, x, stack=s)
            self.assertEqual([ffd.CLASS_NAMES[c] for c in labels], cli["labels"])
            self.assertGreater(cli["inside"], 0)
            self.assertGreater(cli["outside"], 0)

    def test_warp_returns_a_closed_mesh_and_the_report(self):
        V, F = unit_cube((0.2, 0.2, 0.2), (0.8, 0.8, 0.8))
        s = ffd.Stack()
        s.add_lattice((0, 0, 0), (1, 1, 1), (3, 3, 3))
        P = s.control_points()
        P[s.index(1, 1, 2)] += [0.1, 0.0, 0.15]
        s.set_control_points(P)
        V2, F2, rep = ffd.warp(V, F, s)
        self.assertTrue(rep["closed"] and rep["manifold"] and rep["outward"])
        self.assertEqual(rep["self_intersections"], 0)
        self.assertEqual(rep["triangles_out"], len(F2))
        self.assertGreater(len(F2), len(F))  # refined: the faces bend
        self.assertAlmostEqual(rep["volume_exact"], ffd.mass_properties((V, F), s)["volume"], delta=1e-13)
        # The warped mesh is itself a solid whose volume is the report's volume_mesh.
        self.assertAlmostEqual(ffd.mass_properties((V2, F2))["volume"], rep["volume_mesh"], delta=1e-12)

    def test_drag_and_preserve_volume_equal_the_program(self):
        part = os.path.join(DATA, "mesh", "freecad_part_bin.stl")
        with tempfile.TemporaryDirectory() as d:
            fit = os.path.join(d, "fit.json")
            s = ffd.lattice_fit(part, degree=(3, 3, 3), margin=0.05)
            s.save(fit)
            c = np.mean(np.array(s.stages[0]["origin"]) + 0.5 * np.diag(s.stages[0]["axes"]))
            centre = np.array(s.stages[0]["origin"]) + 0.5 * np.diag(s.stages[0]["axes"])
            frm, to = centre, centre + [0.3, 0.2, 0.4]
            out = os.path.join(d, "drag.json")
            cli = json.loads(run_cli("lattice", "drag", fit, "--from", *map(repr, frm), "--to", *map(repr, to),
                                     "--preserve-volume", part, "-o", out, "--json").stdout)
            t, rep = ffd.drag(ffd.Stack.load(fit), [frm], [to], preserve_volume=part)
            np.testing.assert_array_equal(t.control_points(), ffd.Stack.load(out).control_points())
            cli["output"] = None
            cli["certificate"]["solid"] = rep["certificate"]["solid"]
            self.assertEqual(rep, cli)
            self.assertAlmostEqual(rep["volume_after"], rep["volume_before"], delta=1e-10 * rep["volume_before"])
            # preserve_volume after a plain drag gives the volume back, as the program does.
            t2, _ = ffd.drag(s, [frm], [to])
            kept, rep2 = ffd.preserve_volume(t2, part)
            before = ffd.mass_properties(part)["volume"]
            self.assertAlmostEqual(ffd.mass_properties(part, kept)["volume"], before, delta=1e-10 * before)
            t2.save(os.path.join(d, "t2.json"))
            cli2 = json.loads(run_cli("lattice", "preserve-volume", os.path.join(d, "t2.json"), part,
                                      "-o", os.path.join(d, "kept.json"), "--json").stdout)
            np.testing.assert_array_equal(kept.control_points(),
                                          ffd.Stack.load(os.path.join(d, "kept.json")).control_points())
            self.assertEqual(rep2["volume_after"], cli2["volume_after"])

    def test_a_folding_drag_raises_invalid_result_with_the_report(self):
        s = ffd.Stack()
        s.add_lattice((0, 0, 0), (1, 1, 1), (3, 3, 3))
        with self.assertRaises(ffd.InvalidResult) as e:
            ffd.drag(s, [[0.4, 0.5, 0.5]], [[1.6, 0.5, 0.5]])
        self.assertEqual(e.exception.code, 3)
        self.assertIn("the move is not certified (fold)", str(e.exception))
        self.assertEqual(e.exception.report["verdict"], "fold")
        t, rep = ffd.drag(s, [[0.4, 0.5, 0.5]], [[1.6, 0.5, 0.5]], clamp=True)
        self.assertLess(rep["t_written"], 1.0)


class TestErrors(unittest.TestCase):
    def test_messages_are_those_of_the_program(self):
        with open(os.path.join(DATA, "bad", "manifest.json")) as f:
            cases = json.load(f)["cases"]
        checked = 0
        for case in cases:
            cmd = case["command"].split()
            if cmd not in (["check", "{file}"], ["mass", "{file}"]):
                continue
            path = os.path.join(DATA, "bad", case["file"])
            r = run_cli(*[path if a == "{file}" else a for a in cmd], "--json", expect=case["exit"])
            with self.subTest(case=case["file"]):
                if cmd[0] == "check" and case["exit"] == 3:
                    # A stack that loads but is not certified: the certificate is the report.
                    self.assertEqual(without_seconds(ffd.Stack.load(path).certify()), without_seconds(json.loads(r.stdout)))
                    checked += 1
                    continue
                exc = ffd.InvalidResult if case["exit"] == 3 else ffd.InvalidInput
                with self.assertRaises(exc) as e:
                    if cmd[0] == "check":
                        ffd.Stack.load(path)
                    else:
                        ffd.mass_properties(path)
                self.assertEqual(same_pair(str(e.exception)), same_pair(cli_error_line(r.stderr)))
                self.assertEqual(e.exception.code, case["exit"])
            checked += 1
        self.assertGreater(checked, 20)

    def test_an_invalid_stack_for_a_solid_is_the_program_message(self):
        part = os.path.join(DATA, "mesh", "freecad_part_bin.stl")
        with tempfile.TemporaryDirectory() as d:
            sp = os.path.join(d, "small.json")
            s = ffd.Stack()
            s.add_lattice((0, 0, 0), (1, 1, 1), (1, 1, 1))
            s.set_control_points(s.control_points() * 1.1)  # global, and the part is not inside its box
            s.save(sp)
            r = run_cli("mass", part, "--stack", sp, expect=3)
            with self.assertRaises(ffd.InvalidResult) as e:
                ffd.mass_properties(part, sp)
            self.assertEqual(str(e.exception), cli_error_line(r.stderr))
            self.assertIsInstance(e.exception, ffd.Error)

    def test_a_missing_file(self):
        r = run_cli("check", "/nonexistent/s.json", expect=1)
        with self.assertRaises(ffd.InvalidInput) as e:
            ffd.Stack.load("/nonexistent/s.json")
        self.assertEqual(str(e.exception), cli_error_line(r.stderr))
        self.assertEqual(e.exception.file, "/nonexistent/s.json")
        self.assertIsInstance(e.exception, ValueError)


if __name__ == "__main__":
    unittest.main()
