"""The Python API against the CLI (docs/python.md): the same bits, numbers and messages.

Every equality here compares relray's module with the relray binary run as a subprocess,
and EXRs are read with OpenImageIO's Python binding (not relray's reader).
"""

import csv
import json
import math
import os
import pathlib
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import OpenImageIO as oiio
import pytest

import relray
from conftest import BUILD, RELRAY, SOURCE, cli_error, run_cli

DEFAULT = str(SOURCE / "scenes" / "default.json")  # the same path string for the module and the CLI
SMALL = {"camera.resolution": [32, 18], "camera.velocity.beta": 0.9, "output.aovs": ["doppler", "depth", "normal", "object_id"]}


def cli_sets(sets):
    out = []
    for s in sets:
        out += ["--set", s]
    return out


def read_exr(path):
    """Channels by name (float32 H x W) and the spec, through OpenImageIO."""
    inp = oiio.ImageInput.open(str(path))
    assert inp, oiio.geterror()
    spec = inp.spec()
    pixels = inp.read_image("float")
    inp.close()
    return {n: np.ascontiguousarray(pixels[:, :, i]) for i, n in enumerate(spec.channelnames)}, spec


def same_bits(a, b):
    a, b = np.ascontiguousarray(a, dtype=np.float32), np.ascontiguousarray(b, dtype=np.float32)
    return a.shape == b.shape and np.array_equal(a.view(np.uint32), b.view(np.uint32))


# --- render ---------------------------------------------------------------------------


@pytest.mark.parametrize("threads", [1, 2])
def test_render_equals_cli_exr_bit_for_bit(tmp_path, threads):
    scene = relray.load_scene(DEFAULT, set=SMALL)
    assert scene.sets[0] == "camera.resolution=[32,18]"  # the CLI's --set, as one types it
    image = relray.render(scene, spp=4, seed=7, threads=threads, reproducible=True)
    exr = tmp_path / "cli.exr"
    run_cli("render", DEFAULT, *cli_sets(scene.sets), "--spp", 4, "--seed", 7, "--reproducible", "-o", exr, "-q")
    channels, spec = read_exr(exr)
    assert (image.width, image.height) == (spec.width, spec.height) == (32, 18)
    assert image.rgb.dtype == np.float32 and image.rgb.shape == (18, 32, 3)
    rgb = np.stack([channels["R"], channels["G"], channels["B"]], axis=-1)
    assert same_bits(image.rgb, rgb)
    assert set(image.channels) == set(channels)
    for name, values in channels.items():
        assert same_bits(image.channels[name], values), name
    # Not a black or constant picture: the comparison above means something.
    assert np.ptp(image.rgb) > 0 and np.all(np.isfinite(image.rgb))
    # Every relray attribute as the EXR holds it.
    checked = 0
    for key, value in image.metadata.items():
        # OpenImageIO names the standard EXR attribute capDate "DateTime".
        got = spec.getattribute("DateTime" if key == "capDate" else key)
        assert got is not None, f"{key} not in the EXR"
        if isinstance(value, str):
            assert got == value, key
        else:
            assert np.array_equal(np.asarray(got, dtype=float).ravel(), np.asarray(value, dtype=float).ravel()), key
        checked += 1
    assert checked >= 10
    assert image.metadata["relray:scene_sha256"] == scene.info()["scene"]["sha256"]
    assert image.stats["primary_rays"] >= 32 * 18 * 4 and not image.partial


def test_render_without_overrides_uses_the_scene_settings(tmp_path):
    scene = relray.load_scene(DEFAULT, set={"camera.resolution": [16, 9], "render.spp": 2})
    image = relray.render(scene, reproducible=True)
    exr = tmp_path / "cli.exr"
    run_cli("render", DEFAULT, *cli_sets(scene.sets), "--reproducible", "-o", exr)
    channels, _ = read_exr(exr)
    assert same_bits(image.channels["R"], channels["R"]) and same_bits(image.channels["B"], channels["B"])


def test_half_aovs_are_returned_as_the_exr_stores_them(tmp_path):
    sets = dict(SMALL, **{"output.half_aovs": True})
    scene = relray.load_scene(DEFAULT, set=sets)
    image = relray.render(scene, spp=1, reproducible=True)
    exr = tmp_path / "half.exr"
    run_cli("render", DEFAULT, *cli_sets(scene.sets), "--spp", 1, "--reproducible", "-o", exr)
    channels, spec = read_exr(exr)
    assert spec.channelformat(spec.channelnames.index("N.X")) == oiio.HALF
    for name in ("N.X", "N.Y", "N.Z", "R"):
        assert same_bits(image.channels[name], channels[name]), name
    # The normals were rounded to half: a float32 normal would not survive it.
    nx = image.channels["N.X"]
    assert np.array_equal(nx, nx.astype(np.float16).astype(np.float32))


def test_seed_changes_the_noise_and_the_same_seed_repeats():
    scene = relray.load_scene(DEFAULT, set={"camera.resolution": [24, 14]})
    a = relray.render(scene, spp=2, seed=1, reproducible=True)
    b = relray.render(scene, spp=2, seed=1, reproducible=True)
    c = relray.render(scene, spp=2, seed=2**64 - 1, reproducible=True)
    assert same_bits(a.rgb, b.rgb)
    assert not same_bits(a.rgb, c.rgb)
    assert c.metadata == relray.render(scene, spp=2, seed=2**64 - 1, reproducible=True).metadata


def test_spectral_image_when_the_scene_asks(tmp_path):
    sets = {"camera.resolution": [8, 5], "output.spectral_exr": str(tmp_path / "unused.exr"), "output.spectral_wavelengths": [450, 550, 650]}
    scene = relray.load_scene(DEFAULT, set=sets)
    image = relray.render(scene, spp=1, reproducible=True)
    assert image.spectral is not None and image.spectral.width == 8
    rgb_exr, spec_exr = tmp_path / "rgb.exr", tmp_path / "spec.exr"
    run_cli("render", DEFAULT, *cli_sets(scene.sets), "--spp", 1, "--reproducible", "-o", rgb_exr, "--spectral-exr", spec_exr)
    channels, _ = read_exr(spec_exr)
    assert set(channels) == set(image.spectral.channels)
    for name, values in channels.items():
        assert same_bits(image.spectral.channels[name], values), name


# --- info -----------------------------------------------------------------------------


def test_info_is_what_relray_info_prints():
    scene = relray.load_scene(DEFAULT, set={"camera.velocity.beta": 0.9})
    info = scene.info()
    p = run_cli("info", DEFAULT, *cli_sets(scene.sets))
    assert info["text"] == p.stdout
    v = info["camera"]["velocity"]
    assert v["beta"] == pytest.approx(0.9, rel=1e-15)
    assert v["gamma"] == pytest.approx(1 / math.sqrt(1 - 0.81), rel=1e-13)
    assert v["one_minus_beta"] == pytest.approx(0.1, rel=1e-13)
    assert info["camera"]["resolution"] == (640, 360)
    assert [o["name"] for o in info["objects"]][:2] == ["floor", "sphere ahead"]
    assert len(info["lights"]) == 1 and info["lights"][0]["illuminance_lux"] == 10000
    terms = info["plan"]["spectral_terms"]
    assert len(terms) == p.stdout.count(" nodes, error <= ")
    for t in terms:
        assert f"{t['what']}: {t['nodes']} nodes" in p.stdout
    lo, hi = info["plan"]["doppler_range"]
    assert 0 < lo < 1 < hi or lo < hi
    assert info["plan"]["aberrate"] and not info["plan"]["at_rest"]
    assert info["render"]["spp"] == 4 and info["output"]["aovs"] == ["doppler", "depth"]


# --- trace ----------------------------------------------------------------------------


def test_trace_equals_relray_trace(tmp_path):
    rays = np.array(
        [
            [0, 0, 1.2, 0, 0, 0, 1],  # the sphere ahead
            [0, 0, 1.2, 0, 0, 0, -1],
            [0, 0, 1.2, 0, 0.3, -2, 1],  # the floor, a direction of length > 1
            [5, 3, 2, 1, 0, 0.2, -1],  # the lamp's region
            [0, 0, 50, 0, 0, 1, 0],  # into the black sky
            [1e3, 1e-300, 1.2, 0, 1e-320, 0, 1e-320],
        ]
    )
    ray_file = tmp_path / "rays.csv"
    with open(ray_file, "w") as f:
        f.write("# relray-rays/1 units: c = 1, lengths in scene units, t in scene units / c\nt,x,y,z,dx,dy,dz\n")
        for r in rays:
            f.write(",".join(repr(float(v)) for v in r) + "\n")
    scene = relray.load_scene(DEFAULT, set={"camera.velocity.beta": 0.95})
    got = relray.trace(scene, rays, wavelengths=[450, 550.5], threads=2)
    out = tmp_path / "trace.csv"
    run_cli("trace", DEFAULT, "--rays", ray_file, "-o", out, "--wavelengths", "450,550.5", *cli_sets(scene.sets))
    with open(out) as f:
        lines = [l for l in f if not l.startswith("#")]
    rows = list(csv.DictReader(lines))
    assert len(rows) == len(rays)
    assert set(got) == set(rows[0]) - {"line"}
    assert got["hit"].tolist() == [bool(int(r["hit"])) for r in rows]
    assert 0 < sum(got["hit"]) < len(rays)
    for key in got:
        for i, r in enumerate(rows):
            if key in ("object_name", "material_name"):
                assert got[key][i] == r[key], (key, i)
            else:
                assert float(got[key][i]) == float(r[key]), (key, i, got[key][i], r[key])
    # The same on one thread (each answer depends only on its ray).
    one = relray.trace(scene, rays, wavelengths=[450, 550.5], threads=1)
    for key in got:
        assert np.array_equal(one[key], got[key]), key


def test_trace_refuses_bad_rays_as_the_ray_list_reader_does():
    scene = relray.load_scene(DEFAULT)
    with pytest.raises(relray.SceneError, match=r"^rays\[1\]: expected a non-zero direction \(dx, dy, dz\), got 0, 0, 0$"):
        relray.trace(scene, [[0, 0, 1, 0, 0, 0, 1], [0, 0, 1, 0, 0, 0, 0]])
    with pytest.raises(relray.SceneError, match=r"^rays\[0\]: expected a finite number in column 2 \(x\), got nan$"):
        relray.trace(scene, [[0, float("nan"), 1, 0, 0, 0, 1]])
    with pytest.raises(relray.SceneError, match=r"^rays\[0\]: expected a position within 1e12 scene units in column 4 \(z\)"):
        relray.trace(scene, [[0, 0, 1, 2e12, 0, 0, 1]])
    with pytest.raises(relray.SceneError, match=r"^rays: expected an N x 7 array"):
        relray.trace(scene, np.zeros((3, 6)))
    with pytest.raises(relray.SceneError, match=r"^wavelengths: expected observer wavelengths in nm, > 0, got -1"):
        relray.trace(scene, [[0, 0, 1, 0, 0, 0, 1]], wavelengths=[-1])


# --- worldline ------------------------------------------------------------------------


@pytest.mark.parametrize("profile", ["worldline_hyperbolic_profile.json", "fig8_profile.json"])
def test_worldline_equals_relray_worldline(tmp_path, profile):
    path = SOURCE / "scenes" / profile
    rows = relray.worldline(path)
    out = tmp_path / "w.csv"
    run_cli("worldline", path, "-o", out)
    with open(out) as f:
        lines = [l for l in f if not l.startswith("#")]
    header = lines[0].strip().split(",")
    cli = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    assert tuple(header) == relray.WORLDLINE_COLUMNS[: len(header)]
    assert rows.shape == cli.shape and rows.shape[0] > 2
    assert np.array_equal(rows, cli)
    # The profile as a dict gives the same rows; a tolerance is applied as --tolerance.
    with open(path) as f:
        assert np.array_equal(relray.worldline(json.load(f)), rows)
    run_cli("worldline", path, "-o", out, "--tolerance", "1e-6")
    with open(out) as f:
        lines = [l for l in f if not l.startswith("#")]
    assert np.array_equal(relray.worldline(path, tolerance=1e-6), np.array([[float(v) for v in l.split(",")] for l in lines[1:]]))


def test_worldline_errors_are_the_cli_messages(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "relray-worldline-profile/1", "segments": []}')
    with pytest.raises(relray.SceneError) as e:
        relray.worldline(bad)
    assert str(e.value) == cli_error("worldline", bad, "-o", tmp_path / "w.csv")


# --- errors ---------------------------------------------------------------------------


def test_errors_are_scene_errors_with_the_cli_message(tmp_path):
    assert issubclass(relray.SceneError, ValueError)
    with pytest.raises(relray.SceneError) as e:
        relray.load_scene(tmp_path / "missing.json")
    assert str(e.value) == cli_error("info", tmp_path / "missing.json")
    with pytest.raises(relray.SceneError) as e:
        relray.load_scene(DEFAULT, set={"camera.velocity.beta": 1.5})
    assert str(e.value) == cli_error("info", DEFAULT, "--set", "camera.velocity.beta=1.5")
    assert "camera.velocity.beta" in str(e.value)
    with pytest.raises(relray.SceneError) as e:
        relray.load_scene(DEFAULT, set={"render.sppp": 3})
    assert str(e.value) == cli_error("info", DEFAULT, "--set", "render.sppp=3")
    scene = relray.load_scene(DEFAULT, set={"camera.resolution": [4, 4]})
    for kwargs, text in [({"spp": 0}, "spp: expected a whole number from 1 to 16777216, got 0"),
                         ({"spp": 2.5}, "spp: expected a whole number from 1 to 16777216, got 2.5"),
                         ({"seed": -1}, "seed: expected a whole number from 0 to 2^64-1, got -1"),
                         ({"seed": 2**64}, "seed: expected a whole number from 0 to 2^64-1, got 18446744073709551616"),
                         ({"threads": 0}, "threads: expected a whole number from 1 to 4096, got 0")]:
        with pytest.raises(relray.SceneError) as e:
            relray.render(scene, **kwargs)
        assert str(e.value) == text
    with pytest.raises(relray.SceneError, match=r"^set\['camera.velocity.beta'\]: expected a JSON value"):
        relray.load_scene(DEFAULT, set={"camera.velocity.beta": float("nan")})
    with pytest.raises(TypeError):
        relray.render("not a scene")


def test_a_scene_the_memory_bound_refuses_is_an_error(tmp_path):
    """Under a 2 GiB address-space limit an 8192 x 8192 film with AOVs does not fit: both
    refuse it before allocating, with the same message but for the numbers (the limit
    left depends on what each process has mapped)."""
    sets = {"camera.resolution": [8192, 8192], "output.aovs": ["doppler", "depth", "normal", "world_direction"]}
    code = textwrap.dedent(
        f"""
        import resource, sys
        sys.path.insert(0, {str(BUILD / 'python')!r})
        import relray
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
        scene = relray.load_scene({DEFAULT!r}, set={sets!r})
        try:
            relray.render(scene, spp=1)
        except relray.SceneError as e:
            print(e)
        """
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    scene = relray.load_scene(DEFAULT, set=sets)
    args = " ".join(["render", DEFAULT, *(f"--set '{x}'" for x in scene.sets), "--spp", "1", "-o", str(tmp_path / "x.exr")])
    c = subprocess.run(["bash", "-c", f"ulimit -v 2097152; {RELRAY} {args}"], capture_output=True, text=True, timeout=120)
    assert c.returncode == 1 and c.stderr.startswith("relray: error: "), c.stderr
    number = re.compile(r"\d+(\.\d+)?")
    assert number.sub("#", p.stdout.strip()) == number.sub("#", c.stderr.strip()[len("relray: error: "):])
    assert "RLIMIT_AS" in p.stdout and not (tmp_path / "x.exr").exists()


# --- the GIL and Ctrl-C ---------------------------------------------------------------


def test_render_releases_the_gil():
    scene = relray.load_scene(DEFAULT, set={"camera.resolution": [64, 36]})
    # A fixed spp ran in 0.198 s on a faster CI machine, under the 0.2 s this test needs
    # to tell a held GIL from a released one. So time a short render first and size the
    # long one to about 0.8 s on whatever machine this runs on. The first render of a
    # process pays one-off set-up (0.12 s for 64 spp here, against 0.06 s for 256 after
    # it), so a warm-up render comes before the timed one.
    relray.render(scene, spp=16, threads=1)
    t0 = time.perf_counter()
    relray.render(scene, spp=256, threads=1)
    per_sample = max((time.perf_counter() - t0) / 256, 1e-7)
    spp = min(max(1024, math.ceil(0.8 / per_sample)), 1 << 22)
    done = threading.Event()
    result = {}

    def work():
        t0 = time.perf_counter()
        result["image"] = relray.render(scene, spp=spp, threads=1)
        result["seconds"] = time.perf_counter() - t0
        done.set()

    t = threading.Thread(target=work)
    t.start()
    ticks = 0
    while not done.is_set():
        ticks += 1  # Python bytecode on this thread, which needs the GIL
        time.sleep(0.001)
    t.join()
    assert result["seconds"] > 0.2, ("render too short to tell", spp, result["seconds"])
    # Holding the GIL would leave this thread a tick or two; released, it runs throughout.
    assert ticks > 0.25 * result["seconds"] / 0.001 * 0.2, (ticks, result["seconds"])


def test_ctrl_c_interrupts_a_render(tmp_path):
    script = textwrap.dedent(
        f"""
        import sys, time
        sys.path.insert(0, {str(BUILD / 'python')!r})
        import relray
        scene = relray.load_scene({str(SOURCE / 'scenes' / 'default.json')!r}, set={{"camera.resolution": [32, 18]}})
        print("rendering", flush=True)
        t0 = time.perf_counter()
        try:
            relray.render(scene, spp=1 << 24, threads=2)
        except KeyboardInterrupt:
            print(f"interrupted after {{time.perf_counter() - t0:.3f}} s", flush=True)
            sys.exit(3)
        print("finished", flush=True)
        """
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "rendering"
    time.sleep(1.0)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    waited = time.perf_counter() - t0
    assert p.returncode == 3, (out, err)
    assert out.startswith("interrupted after"), out
    assert waited < 1.0, waited


# --- installation ---------------------------------------------------------------------


def test_cmake_install_puts_an_importable_package_in_the_prefix(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", str(BUILD), "--prefix", str(prefix)], check=True, capture_output=True, timeout=300)
    found = sorted(prefix.glob("lib/python3*/*-packages/relray/__init__.py"))
    assert len(found) == 1, list(prefix.rglob("*"))
    site = found[0].parent.parent
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "RELRAY_DATA_DIR")}
    env["PYTHONPATH"] = str(site)
    code = (
        "import relray, sys; s = relray.load_scene(sys.argv[1], set={'camera.resolution': [8, 5]}); "
        "i = relray.render(s, spp=1); print(relray.__file__); print(i.rgb.shape)"
    )
    p = subprocess.run([sys.executable, "-c", code, str(SOURCE / "scenes" / "default.json")], capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert p.returncode == 0, p.stderr
    where, shape = p.stdout.splitlines()
    assert pathlib.Path(where).is_relative_to(prefix) and shape == "(5, 8, 3)"
    assert (site / "relray" / "_core.pyi").is_file() and (site / "relray" / "py.typed").is_file()


# --- docs/python.md's example -----------------------------------------------------------


def test_the_docs_beta_sweep_runs_as_written(tmp_path):
    text = (SOURCE / "docs" / "python.md").read_text()
    blocks = [b.split("```", 1)[0] for b in text.split("```python\n")[1:]]
    script = [b for b in blocks if "matplotlib" in b]
    assert len(script) == 1, "docs/python.md should hold one example script"
    path = tmp_path / "beta_sweep.py"
    path.write_text(script[0])
    png = tmp_path / "sweep.png"
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(BUILD / "python"))
    p = subprocess.run([sys.executable, str(path), str(SOURCE / "scenes" / "default.json"), str(png)],
                       capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert p.returncode == 0, p.stderr
    lines = [l for l in p.stdout.splitlines() if l.startswith("beta")]
    assert len(lines) == 5, p.stdout
    inp = oiio.ImageInput.open(str(png))
    assert inp and inp.spec().width == 1000 and 400 <= inp.spec().height <= 460
    inp.close()


def test_set_takes_the_cli_text_for_str_values_and_positional_arguments_work(tmp_path):
    typed = relray.load_scene(DEFAULT, set={"camera.resolution": [8, 5], "render.spp": 2})
    text = relray.load_scene(DEFAULT, set={"camera.resolution": "[8,5]", "render.spp": "2", "output.exr": "a.exr"})
    assert text.sets == ["camera.resolution=[8,5]", "render.spp=2", "output.exr=a.exr"]
    assert text.info()["output"]["exr"].endswith("a.exr") and text.info()["render"]["spp"] == 2
    a = relray.render(typed, 3, 5, 1, True)  # spp, seed, threads, reproducible
    b = relray.render(text, spp=3, seed=5, threads=2, reproducible=True)
    assert a.metadata["relray:spp"] == 3 and a.metadata["relray:seed"] == "5"  # a uint64, as text
    assert same_bits(a.rgb, b.rgb)


def test_the_type_stub_matches_the_module():
    import ast

    stub = ast.parse((pathlib.Path(relray.__file__).parent / "_core.pyi").read_text())
    names = {n.name for n in stub.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    names |= {t.target.id for t in stub.body if isinstance(t, ast.AnnAssign)}
    public = {n for n in dir(relray._core) if not n.startswith("_")} | {"__version__"}
    assert names == public
    for cls in ("Scene", "Image"):
        node = next(n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == cls)
        members = {f.name for f in node.body if isinstance(f, ast.FunctionDef)}
        assert members == {m for m in dir(getattr(relray, cls)) if not m.startswith("_")}, cls
