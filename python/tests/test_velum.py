"""The Python module against the command line (issue 22): arrays in and out,
the same design and files as `velum design` (patterns, simulation check,
previews, report), errors as Python exceptions, the progress callback, Ctrl-C."""
import json
import os
import pathlib
import signal
import subprocess
import threading

import numpy as np
import pytest

import velum

# ctest sets both; by hand (PYTHONPATH=build/python python3 -m pytest python/tests) the checkout's.
ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("VELUM_CLI", str(ROOT / "build" / "velum"))
DATA = pathlib.Path(os.environ.get("VELUM_DATA_DIR", str(ROOT.parent / "shared" / "data" / "meshes")))
# Files of a design folder that are the same byte for byte from run to run (patterns.dxf and
# patterns.pdf carry creation dates; report.html and the JSON files carry timings).
FILES = ["anchors.csv", "edges.obj", "layout.ply", "membrane.obj", "seams.obj", "patterns.svg", "pieces.json",
         "simulated.obj", "preview-layout.png", "preview-error.png", "preview-distortion.png",
         "preview-smoothness.png", "preview-patterns.png", "preview-simulation.png"]


def without_timings(x):
    if isinstance(x, dict):
        # "command": how `velum design` was called (for velum serve DESIGN_DIR), which the module has not
        return {k: without_timings(v) for k, v in x.items() if k not in ("timings_s", "time_s", "command")}
    if isinstance(x, list):
        return [without_timings(v) for v in x]
    return x


@pytest.fixture(scope="module")
def dome():
    return velum.example("dome")


@pytest.fixture(scope="module")
def cli_dome(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "dome.velum"
    subprocess.run([CLI, "design", "--example", "dome", "--quiet", "-o", str(out)], check=True)
    return out


def test_meshes_are_numpy_arrays(dome):
    assert dome.V.dtype == np.float64 and dome.V.ndim == 2 and dome.V.shape[1] == 3
    assert dome.F.dtype == np.int32 and dome.F.shape[1] == 3
    assert dome.F.min() == 0 and dome.F.max() == dome.V.shape[0] - 1
    station = velum.read_mesh(str(DATA / "station.ply"))
    assert station.F.shape == (5438, 3)
    assert np.isfinite(station.V).all()
    assert "dome" in velum.example_names()
    # A coarser example has fewer faces.
    assert velum.example("dome", resolution=4).F.shape[0] < dome.F.shape[0]


@pytest.mark.parametrize("V, F, message", [
    (lambda m: m.V[:, :2].copy(), lambda m: m.F, "V must have shape (n, 3)"),
    (lambda m: m.V.astype(np.int64), lambda m: m.F, "V must be a floating array"),
    (lambda m: m.V, lambda m: m.F.astype(np.float64), "F must be an integer array"),
    (lambda m: np.asfortranarray(m.V), lambda m: m.F, "V must be C-contiguous"),
    (lambda m: m.V.tolist(), lambda m: m.F, "V must be a numpy array"),
    (lambda m: m.V, lambda m: m.F + 5000, "is not a vertex index"),
])
def test_bad_arrays_are_clear_value_errors(dome, V, F, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        velum.design(V(dome), F(dome))


def test_float32_vertices_and_int64_faces_are_accepted(dome):
    d = velum.design(dome.V.astype(np.float32), dome.F.astype(np.int64), symmetry="none", delta=0.03)
    assert d.valid, d.reason


def test_design_is_the_command_lines(dome, cli_dome, tmp_path):
    # Another design saved first: what a folder holds must not depend on what the process drew before.
    sail = velum.example("sail4")
    velum.design(sail.V, sail.F, delta=0.03).save(str(tmp_path / "sail4.velum"))
    calls = []
    d = velum.design(dome.V, dome.F, source="example:dome", progress=lambda s, f, m: calls.append((s, f, m)))
    cli = json.loads((cli_dome / "design.json").read_text())
    assert d.valid and d.reason == ""
    assert without_timings(d.summary) == without_timings(cli["summary"])
    assert without_timings(d.to_json()) == without_timings(cli)
    assert d.summary["simulation"]["valid"] and d.to_json()["fabrication"]["seam_mismatch_pct"] < 0.1
    # The progress callback saw the stages and the simulation, with strings and numbers.
    stages = {s for s, _, _ in calls}
    assert {"refine", "patterns", "simulate"} <= stages
    assert all(isinstance(f, float) and isinstance(m, str) for _, f, m in calls)
    # What save() writes is what velum design writes: the same files, byte for byte where deterministic.
    out = tmp_path / "py.velum"
    d.save(str(out))
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in cli_dome.iterdir())
    for f in FILES:
        assert (out / f).read_bytes() == (cli_dome / f).read_bytes(), f
    assert without_timings(json.loads((out / "design.json").read_text())) == without_timings(cli)
    assert (without_timings(json.loads((out / "simulation.json").read_text()))
            == without_timings(json.loads((cli_dome / "simulation.json").read_text())))
    assert (out / "patterns.pdf").read_bytes()[:5] == b"%PDF-" and (out / "report.html").stat().st_size > 10000
    with pytest.raises(OSError, match="exists already"):
        d.save(str(out))
    d.save(str(out), force=True)


def test_design_without_patterns_or_simulation_is_the_command_lines(dome, tmp_path):
    out = tmp_path / "cli.velum"
    subprocess.run([CLI, "design", "--example", "dome", "--no-patterns", "--no-simulate", "--quiet", "-o", str(out)],
                   check=True)
    d = velum.design(dome.V, dome.F, source="example:dome", patterns=False, simulate=False)
    assert without_timings(d.to_json()) == without_timings(json.loads((out / "design.json").read_text()))
    assert "simulation" not in d.summary and "fabrication" not in d.to_json()
    saved = tmp_path / "py.velum"
    d.save(str(saved))
    assert sorted(p.name for p in saved.iterdir()) == sorted(p.name for p in out.iterdir())
    assert not (saved / "patterns.svg").exists() and not (saved / "simulation.json").exists()


def test_a_failed_check_is_retried_as_the_command_line_does(tmp_path):
    # hypar's first design moves out of delta when its cut patterns are tensioned: designed again tighter.
    out = tmp_path / "hypar.velum"
    subprocess.run([CLI, "design", "--example", "hypar", "--quiet", "-o", str(out)], check=True)
    cli = json.loads((out / "design.json").read_text())
    hypar = velum.example("hypar")
    d = velum.design(hypar.V, hypar.F, source="example:hypar")
    assert d.valid and d.to_json()["retries"]["count"] == cli["retries"]["count"] >= 1
    assert d.to_json()["params"]["design_delta_max"] < d.to_json()["params"]["delta_max"] == 0.02
    assert without_timings(d.to_json()) == without_timings(cli)


def test_the_type_stubs_describe_the_module():
    # Every public name and every member of Design and Simulation has its stub, and the stub is valid Python.
    import ast
    tree = ast.parse((pathlib.Path(velum.__file__).parent / "__init__.pyi").read_text())
    top = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    top |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    assert set(velum.__all__) <= top
    for cls in tree.body:
        if isinstance(cls, ast.ClassDef) and cls.name in ("Design", "Simulation"):
            stubbed = {n.name for n in cls.body if isinstance(n, ast.FunctionDef)}
            public = {n for n in dir(getattr(velum, cls.name)) if not n.startswith("_")}
            assert stubbed == public, cls.name
    # The keyword arguments of design() in the stub are the module's.
    stub = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "design")
    doc = velum.design.__doc__.splitlines()[0]
    for arg in stub.args.kwonlyargs:
        assert f"{arg.arg}: " in doc, arg.arg


def test_results_as_arrays(dome):
    d = velum.design(dome.V, dome.F)
    s = d.summary
    assert d.membrane.V.shape[1] == 3 and d.membrane.F.shape == d.target.F.shape
    assert d.patches.shape == (d.membrane.F.shape[0],)
    assert len(np.unique(d.patches)) == s["patches"] == len(d.patterns)
    a = d.anchors
    assert a["positions"].shape == (s["anchors"], 3) and a["forces"].shape == (s["anchors"], 3)
    assert set(a["kinds"]) <= {"fixed", "free", "edge", "mast"}
    # Cables: one per span (the dome has edge cables), along membrane vertices, with the tensions of design.json.
    assert len(d.cables) == len(d.to_json()["cables"]) > 0
    assert [c["tension"] for c in d.cables] == [c["tension"] for c in d.to_json()["cables"]]
    for c in d.cables:
        np.testing.assert_array_equal(c["positions"], d.membrane.V[c["vertices"]])
        assert c["kind"] in ("edge", "seam") and c["tension"] > 0
    # The anchors sit on their membrane vertices.
    np.testing.assert_allclose(a["positions"], d.membrane.V[a["vertices"]], atol=1e-9)
    for pid, p in d.patterns.items():
        assert p["uv"].shape == (len(p["vertices"]), 2)
        assert p["F"].max() < len(p["vertices"])
        assert (d.patches[p["faces"]] == pid).all()
        assert p["bijective"]
        # Flat triangles against 3D ones: areas within the stretch limit.
        P = d.membrane.V[p["vertices"]]
        e1, e2 = P[p["F"][:, 1]] - P[p["F"][:, 0]], P[p["F"][:, 2]] - P[p["F"][:, 0]]
        a3 = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1).sum()
        u1, u2 = p["uv"][p["F"][:, 1]] - p["uv"][p["F"][:, 0]], p["uv"][p["F"][:, 2]] - p["uv"][p["F"][:, 0]]
        a2 = 0.5 * np.abs(u1[:, 0] * u2[:, 1] - u1[:, 1] * u2[:, 0]).sum()
        assert abs(a2 / a3 - 1) < 0.06


def test_errors_are_python_exceptions_with_the_cli_messages(dome, tmp_path):
    with pytest.raises(velum.InvalidInputError) as e:
        velum.design(dome.V, dome.F, delta=-1)
    assert isinstance(e.value, ValueError)
    cli = subprocess.run([CLI, "design", "--example", "dome", "--delta", "-1", "-o", str(tmp_path / "x")],
                         capture_output=True, text=True)
    assert cli.returncode == 3
    assert str(e.value) in cli.stderr
    with pytest.raises(velum.InvalidInputError, match="edges 'wobbly'"):
        velum.design(dome.V, dome.F, edges="wobbly")
    with pytest.raises(velum.InvalidInputError, match="symmetry z: expected auto, none, x, y, xy or planes"):
        velum.design(dome.V, dome.F, symmetry="z")
    with pytest.raises(OSError, match="cannot open"):
        velum.read_mesh(str(tmp_path / "nowhere.obj"))
    with pytest.raises(velum.InvalidInputError, match="unknown example"):
        velum.example("castle")
    assert issubclass(velum.SolverError, RuntimeError)


def test_a_raising_callback_stops_the_design(dome, tmp_path):
    def stop(stage, fraction, message):
        if stage == "refine":
            raise RuntimeError("enough")
    with pytest.raises(RuntimeError, match="enough"):
        velum.design(dome.V, dome.F, progress=stop)


def test_ctrl_c_interrupts_cleanly(dome):
    # SIGINT while the design runs (the GIL released): KeyboardInterrupt at the next progress report.
    seen = []
    timer = threading.Timer(0.1, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        velum.design(dome.V, dome.F, symmetry="none", progress=lambda s, f, m: seen.append(s))
    timer.join()
    assert seen and "patterns" not in seen  # stopped before the end
    # The module still works afterwards.
    assert velum.design(dome.V, dome.F).valid


def test_the_gil_is_released_while_designing(dome):
    # Python keeps running beside a design in another thread: the core does not hold the GIL.
    done = threading.Event()
    result = {}

    def work():
        result["design"] = velum.design(dome.V, dome.F, threads=1, simulate=False)
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
    worker.join()
    assert result["design"].valid
    # About 10^6 per second here; with the GIL held for the whole design (~1 s) a few thousand at most.
    assert ticks > 100_000


def test_threads_do_not_change_the_design(dome):
    one = velum.design(dome.V, dome.F, threads=1).to_json()
    two = velum.design(dome.V, dome.F, threads=2).to_json()
    assert (one["params"].pop("threads"), two["params"].pop("threads")) == (1, 2)
    assert without_timings(one) == without_timings(two)


def test_simulation_is_the_command_lines(dome, cli_dome):
    cli = json.loads((cli_dome / "design.json").read_text())["simulation"]
    d = velum.design(dome.V, dome.F, source="example:dome")
    s = d.simulate()  # the defaults: the design's own check again
    assert s.valid and s.reason == ""
    assert without_timings(s.to_json()) == without_timings(cli)
    assert s.simulated.V.shape == d.membrane.V.shape
    np.testing.assert_allclose(s.anchor_forces, [a["force_kN"] for a in cli["anchors"]], rtol=0, atol=1e-12)
    # Loads: snow adds to the weight the anchors carry.
    snow = d.simulate(snow=0.05)
    assert snow.to_json()["loads"]["total_vertical_kN"] > s.to_json()["loads"]["total_vertical_kN"]
    assert -snow.anchor_forces[:, 2].sum() == pytest.approx(snow.to_json()["loads"]["total_vertical_kN"], rel=0.01)
    with pytest.raises(velum.InvalidInputError, match="unknown material 'silk'"):
        d.simulate(material="silk")
    with pytest.raises(velum.InvalidInputError, match="unknown material 'silk'"):
        velum.design(dome.V, dome.F, material="silk")


@pytest.mark.parametrize("name", ["dome", "two_peak"])
def test_cross_field_is_velum_fields(name, tmp_path):
    m = velum.example(name)
    f = velum.cross_field(m.V, m.F)
    cli = json.loads(subprocess.run([CLI, "field", "--example", name, "--json", "--quiet", "-o", str(tmp_path / "f")],
                                    check=True, capture_output=True, text=True).stdout)
    for key, value in f["stats"].items():
        assert value == cli[key], key
    assert len(f["singularities"]) == cli["singularities"]
    assert sum(s["index"] for s in f["singularities"]) == cli["index_sum"]
    n = f["mesh"].V.shape[0]
    assert f["directions"].shape == f["normals"].shape == (n, 3)
    np.testing.assert_allclose(np.linalg.norm(f["directions"], axis=1), 1, atol=1e-12)  # unit ...
    assert np.abs((f["directions"] * f["normals"]).sum(axis=1)).max() < 1e-12          # ... and tangent
    for s in f["singularities"]:
        assert s["position"].shape == (1, 3) and s["index"] != 0


STAGE_TIMES = ("time_s", "setup_time_s", "selection_time_s", "bound_time_s")


def stage_cli(command, name, options, out):
    r = subprocess.run([CLI, command, "--example", name, "--quiet", "--json", "-o", str(out)] + options,
                       capture_output=True, text=True)
    assert r.returncode in (0, 4), r.stderr  # 4: written, marked infeasible / not all solved
    return {k: v for k, v in json.loads(r.stdout).items() if k not in STAGE_TIMES}


@pytest.mark.parametrize("name, kw, options", [
    ("dome", dict(paths=2), ["--paths", "2"]),
    ("hypar", dict(voronoi=4), ["--voronoi", "4"]),
])
def test_layout_is_velum_layouts(name, kw, options, tmp_path):
    m = velum.example(name)
    r = velum.layout(m.V, m.F, **kw)
    cli = stage_cli("layout", name, options, tmp_path / "l")
    cli.pop("input")
    assert r["summary"] == cli
    assert r["valid"] == cli["valid"] and len(np.unique(r["patches"])) == cli["patches"]
    assert r["patches"].shape == (cli["faces"],) and r["mesh"].V.shape == (cli["vertices"], 3)
    assert all(s.ndim == 1 and s.max() < cli["vertices"] for s in r["seams"])
    with pytest.raises(velum.InvalidInputError, match="exactly one of"):
        velum.layout(m.V, m.F)


@pytest.mark.parametrize("name, kw, options", [
    ("hypar", dict(paths=4), ["--paths", "4"]),
    ("dome", dict(paths=2, edges="cable"), ["--paths", "2", "--edges", "cable"]),
])
def test_membrane_is_velum_membranes(name, kw, options, tmp_path):
    m = velum.example(name)
    r = velum.membrane(m.V, m.F, **kw)
    cli = stage_cli("membrane", name, options, tmp_path / "m")
    assert {k: v for k, v in r["summary"].items() if k not in STAGE_TIMES} == cli
    a = r["anchors"]
    # The anchors and their forces (kN) are those of anchors.csv.
    rows = [line.split(",") for line in (tmp_path / "m" / "anchors.csv").read_text().splitlines()[1:]]
    np.testing.assert_allclose(a["positions"], [[float(x) for x in row[2:5]] for row in rows], atol=1e-8)
    np.testing.assert_allclose(a["forces_kN"], [[float(x) for x in row[6:9]] for row in rows], atol=1e-8)
    assert a["kinds"] == [row[5] for row in rows]
    assert r["membrane"].F.shape == r["target"].F.shape and r["patches"].shape == (r["target"].F.shape[0],)


@pytest.mark.parametrize("name, kw, options", [
    ("sail4", dict(paths=3, edges="cable"), ["--paths", "3", "--edges", "cable"]),
    ("dome", dict(paths=2), ["--paths", "2"]),
])
def test_flatten_is_velum_flattens(name, kw, options, tmp_path):
    m = velum.example(name)
    r = velum.flatten(m.V, m.F, **kw)
    cli = stage_cli("flatten", name, options, tmp_path / "f")
    assert {k: v for k, v in r["summary"].items() if k not in STAGE_TIMES} == cli
    assert len(r["patterns"]) == cli["patches"]
    for p in r["patterns"].values():
        assert p["uv"].shape == (len(p["vertices"]), 2)


def test_stage_errors(dome):
    with pytest.raises(velum.InvalidInputError, match="--cable-tension needs --edges cable"):
        velum.membrane(dome.V, dome.F, cable_tension=5.0)
    with pytest.raises(velum.InvalidInputError, match="--paths must be >= 0"):
        velum.flatten(dome.V, dome.F, paths=-1)


def test_edits_are_the_command_lines(tmp_path):
    # The same edit list from Python and from velum design --edits: the same design, and edits.json saved.
    edits = [{"op": "remove_anchor", "position": [-0.2402537073, -3.4356591, 2.7252142]},
             {"op": "pin_anchor", "position": [0, 0, 2.0]}]
    path = tmp_path / "edits.json"
    path.write_text(json.dumps({"schema": 1, "edits": edits}))
    out = tmp_path / "cli.velum"
    subprocess.run([CLI, "design", "--example", "sail4", "--no-patterns", "--no-simulate", "--quiet", "-o", str(out),
                    "--edits", str(path)], check=True)
    sail = velum.example("sail4")
    d = velum.design(sail.V, sail.F, source="example:sail4", patterns=False, simulate=False, edits=edits)
    assert without_timings(d.to_json()) == without_timings(json.loads((out / "design.json").read_text()))
    assert np.abs(d.anchors["positions"][:, :2]).sum(axis=1).min() < 1e-9  # the pinned centre
    d.save(str(tmp_path / "py.velum"))
    assert json.loads((tmp_path / "py.velum" / "edits.json").read_text()) == {"schema": 1, "edits": edits}
    with pytest.raises(velum.InvalidInputError, match="edits: edit 1: unknown op 'explode'"):
        velum.design(sail.V, sail.F, edits=[{"op": "explode"}])
