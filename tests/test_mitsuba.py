"""tmsnets.mitsuba against real Mitsuba 3: the integrator converges to Mitsuba's own `direct`, the point
sets keep what they promise, every name renders, the CLI and the experiment (quick)."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

mi = pytest.importorskip("mitsuba")
dr = pytest.importorskip("drjit")
if not dr.has_backend(dr.JitBackend.LLVM):
    pytest.skip("Dr.Jit's LLVM backend (libLLVM) is not available", allow_module_level=True)

from hypothesis import given, settings, strategies as st  # noqa: E402
from scipy import stats  # noqa: E402

import tmsnets as tn  # noqa: E402
import tmsnets.mitsuba as tm  # noqa: E402
from tmsnets.mitsuba import pointsets as ps  # noqa: E402
from reference import same_expectation, welch  # noqa: E402,F401

mi.set_log_level(mi.LogLevel.Error)
MITSUBA_DIRECT = {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0}


def renders(scene_dict_fn, integrator, n_renders, spp, seed0):
    sc = mi.load_dict(scene_dict_fn(integrator))
    return np.stack([np.asarray(mi.render(sc, spp=spp, seed=seed0 + k), dtype=np.float64) for k in range(n_renders)])


@pytest.fixture(scope="module")
def box16():
    return lambda integ: tm.scenes.cornell_box(16, 16, integ)


def test_independent_points_converge_to_mitsubas_direct(box16):
    # 32 independent renders of 128 spp (4096 spp in all) per integrator, 16x16 pixels, 768 comparisons.
    a = renders(box16, {"type": "tmsnets_direct", "points": "mitsuba:independent"}, 32, 128, 100)
    b = renders(box16, MITSUBA_DIRECT, 32, 128, 500)
    ok, p_min, chi_p = same_expectation(a, b)
    assert ok, (p_min, chi_p)
    # The test has power: a light 4 % brighter is detected.
    def brighter(integ):
        d = tm.scenes.cornell_box(16, 16, integ)
        d["light"]["emitter"]["radiance"]["value"] = [v * 1.04 for v in d["light"]["emitter"]["radiance"]["value"]]
        return d
    c = renders(brighter, MITSUBA_DIRECT, 32, 128, 900)
    assert not same_expectation(a, c)[0]


def test_every_point_set_is_unbiased_on_the_image_mean(box16):
    # Each set is a randomised estimator: the mean over 8 seeds of the image mean agrees with a long
    # independent render within 5 standard errors (computed from the seed spread, floor 0.2 %).
    ref = renders(box16, MITSUBA_DIRECT, 1, 4096, 7)[0].mean()
    for name in tm.available():
        imgs = renders(box16, {"type": "tmsnets_direct", "points": name}, 8, 16, 30)
        means = imgs.mean(axis=(1, 2, 3))
        se = max(means.std(ddof=1) / math.sqrt(len(means)), 2e-3 * ref)
        assert abs(means.mean() - ref) < 5 * se + 5e-3 * ref, (name, means.mean(), ref, se)
        assert np.all(np.isfinite(imgs)) and imgs.shape == (8, 16, 16, 3)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 12), st.integers(0, 2**32 - 1))
def test_permute_pow2_is_a_bijection(m, seed):
    n = 2**m
    i = dr.arange(mi.UInt32, n)
    out = np.asarray(ps.permute_pow2(i, dr.opaque(mi.UInt32, n - 1), mi.UInt32(seed)))
    assert sorted(out.tolist()) == list(range(n))


def _pixel_u32(fn, n_pixels, spp, *args):
    lanes = ps.Lanes(n_pixels, spp)
    x, y = fn(lanes, *args)
    return np.stack([np.asarray(x), np.asarray(y)], axis=1).astype(np.uint64).reshape(n_pixels, spp, 2)


@pytest.mark.parametrize("name,m", [("best", 6), ("gk08", 5), ("new", 4)])
def test_each_pixel_sees_a_toroidal_shift_of_the_table(name, m):
    table = ps.POINT_SETS[name].base_points(m).astype(np.uint64)
    arrays = ps.POINT_SETS[name].table_arrays(m, 1, 3)
    pts = _pixel_u32(ps._table_pair_u32, 5, 2**m, arrays, 3, 1)
    want = {tuple(p) for p in table.tolist()}
    for pix in pts:
        # some shift s maps the table onto the pixel's points: try the shifts that move point 0 onto one
        found = False
        for t in table:
            s = (pix[0] - t) % 2**32
            if {tuple(p) for p in ((pix - s) % 2**32).tolist()} == want:
                found = True
                break
        assert found
    # different pixels get different shifts
    assert len({tuple(p[0]) for p in pts}) > 1
    # and the d2 of the table (exact, on the 2^m grid) is the catalog's / the construction's
    d2 = tn.min_distance2((table >> (32 - m)).astype(np.uint32), m)
    expect = tn.catalog.best(m)["d2"] if name == "best" else tn.construction(name, m).d2()
    assert d2 == expect


@pytest.mark.parametrize("m", [3, 6])
def test_sobol_owen_points_of_a_pixel_are_a_0m2_net(m):
    pts = _pixel_u32(ps._owen_pair_u32, 3, 2**m, m, 11, 0)
    for pix in pts:
        assert tn.t_value((pix >> (32 - m)).astype(np.uint32), m) == 0
    # the digits below m are scrambled too (not all zero)
    assert np.any(pts & ((1 << (32 - m)) - 1))
    assert not np.array_equal(pts[0], pts[1])


def test_names_and_sample_counts():
    assert set(ps.POINT_SETS) >= {"best", "new", "gk08", "sobol-owen", "random", "jittered", "sequence", "pmj02bn",
                                  "mitsuba:independent", "mitsuba:stratified", "mitsuba:multijitter",
                                  "mitsuba:ldsampler", "mitsuba:orthogonal"}
    with pytest.raises(ValueError, match="unknown point set"):
        ps.get("halton")
    with pytest.raises(ValueError, match="power of two"):
        ps.get("best").sample_count(12)
    assert ps.get("jittered").sample_count(12) == 12
    assert ps.get("mitsuba:stratified").sample_count(8) == 9  # Mitsuba's own rounding, reported
    with pytest.raises(RuntimeError):
        mi.load_dict({"type": "scene", "integrator": {"type": "tmsnets_direct", "points": "nope"}})


class Result:
    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def run_cli(*args, env=None, capfd=None):
    """The CLI in a subprocess (a fresh Dr.Jit, needed for env), or in this process (faster) with capfd."""
    if capfd is None:
        e = dict(os.environ, **(env or {}))
        return subprocess.run([sys.executable, "-m", "tmsnets", *map(str, args)], capture_output=True, text=True, env=e)
    from tmsnets.cli import main

    capfd.readouterr()
    rc = main([str(a) for a in args])
    out, err = capfd.readouterr()
    return Result(rc, out, err)


def test_cli_render_outputs(tmp_path, capfd):
    r = run_cli("render", "--scene", "cornell-box", "--spp", 8, "--points", "best", "--size", "12x10",
                "--seed", 3, "-o", tmp_path / "a.npy", "--json")  # a real subprocess
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["spp"] == 8 and info["size"] == [12, 10] and info["points"] == "best" and info["seed"] == 3
    img = np.load(tmp_path / "a.npy")
    assert img.shape == (10, 12, 3) and img.mean() > 0
    # the same render through the API gives the same image
    sc = mi.load_dict(tm.scenes.cornell_box(12, 10, {"type": "tmsnets_direct", "points": "best"}))
    np.testing.assert_allclose(np.asarray(mi.render(sc, spp=8, seed=3)), img, rtol=1e-5, atol=1e-6)
    for ext in ("exr", "png"):
        r = run_cli("render", "--scene", "edges", "--spp", 4, "--size", 8, "-o", tmp_path / f"b.{ext}", capfd=capfd)
        assert r.returncode == 0, r.stderr
        assert (tmp_path / f"b.{ext}").stat().st_size > 0
    b = mi.Bitmap(str(tmp_path / "b.exr"))
    assert np.asarray(b).shape == (8, 8, 3)


def test_cli_render_xml_scene(tmp_path, capfd):
    (tmp_path / "s.xml").write_text("""<scene version="3.0.0">
  <integrator type="path"/>
  <sensor type="perspective"><float name="fov" value="45"/>
    <transform name="to_world"><lookat origin="0.5,0,8" target="0,0,0" up="0,1,0"/></transform>
    <film type="hdrfilm"><integer name="width" value="20"/><integer name="height" value="10"/>
      <rfilter type="gaussian"/></film></sensor>
  <shape type="rectangle"><bsdf type="diffuse"/></shape>
  <shape type="rectangle"><transform name="to_world"><rotate x="1" angle="180"/><scale value="0.3"/>
    <translate value="0,0,3"/></transform><emitter type="area"><rgb name="radiance" value="10"/></emitter></shape>
</scene>""")
    r = run_cli("render", "--scene", tmp_path / "s.xml", "--spp", 16, "-o", tmp_path / "s.npy", "--json", capfd=capfd)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["size"] == [20, 10]
    assert np.load(tmp_path / "s.npy").max() > 0


@pytest.mark.parametrize("args,env,msg", [
    (["--scene", "missing.xml", "--spp", 4], None, "not found"),
    (["--scene", "nowhere", "--spp", 4], None, "unknown scene"),
    (["--scene", "cornell-box", "--spp", 4, "--points", "halton"], None, "unknown point set"),
    (["--scene", "cornell-box", "--spp", 12, "--points", "best"], None, "power of two"),
    (["--scene", "cornell-box", "--spp", 4, "--size", "0"], None, "at least 1"),
    (["--scene", "cornell-box", "--spp", 4, "--size", "4x"], None, "WxH"),
    (["--scene", "cornell-box", "--spp", 4], {"DRJIT_LIBLLVM_PATH": "/nonexistent/libLLVM.so"}, "libLLVM"),
])
def test_cli_render_errors(tmp_path, capfd, args, env, msg):
    r = run_cli("render", *args, "-o", tmp_path / "x.npy", env=env, capfd=None if env else capfd)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tmsnets: error:") and msg in lines[0], r.stderr
    assert "Traceback" not in r.stderr


def test_experiment_quick(tmp_path):
    from tmsnets.paper import render as paper_render

    res = paper_render.run(tmp_path, quick=True, progress=False, spps=[4, 8], size=8)
    for f in ("render_mse.png", "render_crops.png", "render_table.md", "render_results.json"):
        assert (tmp_path / f).stat().st_size > 0
    md = (tmp_path / "render_table.md").read_text()
    assert "mitsuba:independent" in md and "Conclusion" in md
    assert "Progressive (0,2)-sequences against pmj02bn" in md
    for scene, c in res["conclusion"].items():  # every family of ours shipped here, at every spp
        fams = [f for f in paper_render.SEQUENCES if f in tm.available()]
        assert "sequence" in fams and list(c["sequences"]) == fams
        assert all(set(row) == {"4", "8"} and all(v["mse_ratio"] > 0 for v in row.values()) for row in c["sequences"].values())
    for scene, sr in res["scenes"].items():
        assert set(sr["sets"]) == set(tm.available())
        assert sr["reference_mse"] < sr["min_mse"]
        ind = sr["sets"]["mitsuba:independent"]
        assert ind["spp"] == [4, 8] and all(v > 0 for v in ind["mse"])
    # resuming from the checkpoint gives the same numbers
    again = paper_render.run(tmp_path, quick=True, progress=False, spps=[4, 8], size=8)
    assert again["scenes"] == res["scenes"]


@pytest.mark.parametrize("name", ["random", "jittered", "best"])
def test_consecutive_samples_and_pixels_are_uncorrelated(name):
    # The hashes behind random points, jitter, shifts and bijections must not correlate neighbours:
    # lag-1 correlation of the first coordinate over 2^14 pixels x 4 samples stays within noise.
    lanes = ps.Lanes(2**14, 4)
    p = np.asarray(ps.get(name).stream(lanes, 5).next_2d())
    x = p[0] if p.shape[0] == 2 else p[:, 0]
    # same sample of the next pixel; for random points also the next sample of the same pixel (in the
    # stratified sets samples of one pixel are meant to be correlated)
    for lag in (4, 1) if name == "random" else (4,):
        r = np.corrcoef(x[:-lag], x[lag:])[0, 1]
        assert abs(r) < 0.05, (name, lag, r)


def test_sequence_point_sets_need_their_sets(tmp_path, monkeypatch):
    # sequence and sequence-full are offered only where their 2^16-point sets 0 and 1 are in the data folder
    import shutil
    from tmsnets.sequence import sets as ss

    monkeypatch.setenv(ss.ENV, str(tmp_path))
    names = tm.available()
    assert "sequence" not in names and "sequence-full" not in names and "pmj02bn" in names
    for k in (0, 1):
        shutil.copy(ss.DATA_DIR / f"m16-set{k}.npy", tmp_path)
    names = tm.available()
    assert "sequence" in names and "sequence-full" not in names
    shutil.copy(ss.DATA_DIR / "full-m16-set0.npy", tmp_path)
    assert "sequence-full" not in tm.available()  # one set is not enough for two dimension pairs
    shutil.copy(ss.DATA_DIR / "full-m16-set1.npy", tmp_path)
    assert "sequence-full" in tm.available() and "sequence-early" not in tm.available()
    for k in (0, 1):
        np.save(tmp_path / f"early-m16-set{k}.npy", np.load(ss.DATA_DIR / f"m16-set{k}.npy"))  # stand-ins
    assert "sequence-early" in tm.available()
