"""Tests of the Python module foliate on shapes built here with numpy."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import foliate
from meshes import uv_sphere


def winding_numbers(vertices, faces, points):
    """Generalized winding number of the closed mesh at each point (van Oosterom-Strackee solid angles)."""
    a, b, c = (vertices[faces[:, k]][None, :, :] - points[:, None, :] for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    det = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
    den = (la * lb * lc + np.einsum("pfi,pfi->pf", a, b) * lc + np.einsum("pfi,pfi->pf", b, c) * la
           + np.einsum("pfi,pfi->pf", c, a) * lb)
    return (2 * np.arctan2(det, den)).sum(axis=1) / (4 * np.pi)


@pytest.fixture(scope="module")
def fem_run():
    """Four FEM steps from an off-centre point, with a Python thread counting while the run holds no GIL, and
    two backend options (a numpy integer, a bool) that report.json must show."""
    vertices, faces = uv_sphere()
    counts = [0]
    done = threading.Event()

    def count():
        while not done.is_set():
            counts[0] += 1
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        result = foliate.foliate(vertices, faces, backend="fem", leaves=4, injection=(0.3, 0.1, 0.0), max_steps=4,
                                 fem_seed=np.uint8(3), fem_cholmod=False)
    finally:
        done.set()
        counter.join()
    return result, counts[0]


def test_fem_leaves_nest_and_shrink(fem_run):
    result, _ = fem_run
    leaves = result.leaves
    assert len(leaves) >= 3
    assert [leaf.index for leaf in leaves] == list(range(len(leaves)))
    for outer, inner in zip(leaves, leaves[1:]):
        assert inner.volume < outer.volume
        assert inner.step > outer.step
        # Every vertex of the inner leaf lies inside the outer one, by a winding number computed here.
        assert np.all(winding_numbers(outer.vertices, outer.faces, inner.vertices) > 0.5)
    assert result.report["metrics"]["nesting_violations"] == 0


def test_leaf_arrays_and_figures(fem_run):
    result, _ = fem_run
    for leaf in result.leaves:
        assert leaf.vertices.dtype == np.float64 and leaf.vertices.ndim == 2 and leaf.vertices.shape[1] == 3
        assert leaf.faces.dtype == np.int32 and leaf.faces.ndim == 2 and leaf.faces.shape[1] == 3
        assert leaf.faces.min() >= 0 and leaf.faces.max() < len(leaf.vertices)
        assert leaf.genus == 0
    assert result.injection_point.shape == (3,)
    np.testing.assert_allclose(result.injection_point, [0.3, 0.1, 0.0])


def test_report_is_report_json(fem_run):
    result, _ = fem_run
    report = result.report
    assert report["schema"] == 1
    assert report["backend"] == "fem"
    assert report["options"]["flow"]["max_steps"] == 4
    assert (report["options"]["fem"]["mesh_seed"], report["options"]["fem"]["use_cholmod"]) == (3, 0)
    assert report["stop_reason"] == result.stop_reason
    assert [leaf["volume"] for leaf in report["leaves"]] == pytest.approx([leaf.volume for leaf in result.leaves])
    assert report["metrics"]["genus_sequence"] == [leaf.genus for leaf in result.leaves]


def test_run_releases_the_gil(fem_run):
    _, counts = fem_run
    assert counts > 20  # a run that kept the GIL would let the counter run only before and after it


def test_levelset_options_reach_the_backend():
    vertices, faces = uv_sphere()
    result = foliate.foliate(vertices, faces, backend="levelset", leaves=3, injection=[0.2, 0.0, 0.0],
                             max_steps=2, ls_resolution=40, ls_original_resolution=40, ls_scheme="first", dtau=0.05)
    options = result.report["options"]
    assert options["levelset"]["resolution"] == 40
    assert options["levelset"]["scheme"] == 1  # AdvectionScheme::FirstOrder; the default is weno5 (5)
    assert options["flow"]["dtau"] == 0.05
    assert len(result.leaves) == 3
    assert result.stop_reason == "max_steps" and not result.converged


def test_state_dir_and_resume_continue_a_stopped_run_to_the_same_leaves(tmp_path):
    vertices, faces = uv_sphere()
    args = dict(backend="fem", leaves=0, injection=(0.3, 0.1, 0.0), sphericity=1e-9)
    whole = foliate.foliate(vertices, faces, max_steps=4, **args)
    first = foliate.foliate(vertices, faces, max_steps=2, state_dir=tmp_path / "state", **args)
    assert first.stop_reason == "max_steps" and len(first.leaves) == 3
    resumed = foliate.foliate(vertices, faces, max_steps=4, state_dir=str(tmp_path / "state"), resume=True, **args)
    assert len(resumed.leaves) == len(whole.leaves) == 5
    for a, b in zip(whole.leaves, resumed.leaves):
        assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
    with pytest.raises(foliate.UsageError):  # another flow's state
        foliate.foliate(vertices, faces, max_steps=4, alpha=0.2, state_dir=tmp_path / "state", resume=True,
                        **{k: v for k, v in args.items()})
    with pytest.raises(TypeError):
        foliate.foliate(vertices, faces, state_dir=3, **args)


def test_leaf_faces_decimates_the_leaves_and_keeps_them_nested():
    vertices, faces = uv_sphere()
    result = foliate.foliate(vertices, faces, backend="levelset", leaves=3, injection=[0.2, 0.0, 0.0],
                             max_steps=2, ls_resolution=40, ls_original_resolution=40, leaf_faces=300)
    assert result.report["options"]["leaf_faces"] == 300
    assert result.report["metrics"]["nesting_violations"] == 0
    for leaf, entry in zip(result.leaves, result.report["leaves"]):
        s = entry["simplification"]
        assert s["faces_before"] > 300  # uv_sphere has 528 faces, the level set's leaves more
        assert s["faces_after"] == len(leaf.faces) == entry["faces"]
        if s["mode"] == "decimated":  # to the budget, or above it where a neighbour is near
            assert 299 <= len(leaf.faces) < s["faces_before"]
    with pytest.raises(foliate.UsageError, match="leaf faces"):
        foliate.foliate(vertices, faces, leaf_faces=3)


def test_unknown_and_ill_typed_options_raise_type_error():
    vertices, faces = uv_sphere()
    with pytest.raises(TypeError, match="fem_epsilon1"):
        foliate.foliate(vertices, faces, fem_epsilon1=0.1)
    with pytest.raises(TypeError, match="max_steps"):
        foliate.foliate(vertices, faces, max_steps=2.5)
    with pytest.raises(TypeError, match="contain_leaves"):
        foliate.foliate(vertices, faces, contain_leaves=1)


def test_option_out_of_range_is_a_usage_error():
    vertices, faces = uv_sphere()
    with pytest.raises(foliate.UsageError, match="resolution") as e:
        foliate.foliate(vertices, faces, backend="levelset", ls_resolution=4)
    assert e.value.exit_code == 64
    with pytest.raises(foliate.UsageError, match="weno5"):
        foliate.foliate(vertices, faces, backend="levelset", ls_scheme="weno7")
    with pytest.raises(foliate.UsageError, match="backend"):
        foliate.foliate(vertices, faces, backend="spectral")


def test_open_mesh_is_invalid_input():
    vertices, faces = uv_sphere()
    for call in (lambda: foliate.foliate(vertices, faces[1:]), lambda: foliate.inspect(vertices, faces[1:])):
        with pytest.raises(foliate.InvalidInput, match="boundary") as e:
            call()
        assert e.value.exit_code == 65
        assert isinstance(e.value, foliate.Error)


def test_repair_fills_a_missing_face():
    """The rejection names repair=True; with it, inspect and foliate take the mesh with its hole filled."""
    vertices, faces = uv_sphere()
    with pytest.raises(foliate.InvalidInput, match="repair=True"):
        foliate.inspect(vertices, faces[1:])
    info = foliate.inspect(vertices, faces[1:], repair=True)
    repair = info["input_repair"]
    assert repair["method"] == ["fill_holes"]
    assert (repair["holes_filled"], repair["boundary_edges_before"]) == (1, 3)
    assert repair["faces_before"] == len(faces) - 1
    # A triangular hole is filled by one triangle, the one removed: the sphere's volume comes back.
    assert info["volume"] == pytest.approx(foliate.inspect(vertices, faces)["volume"], rel=1e-12)
    result = foliate.foliate(vertices, faces[1:], backend="levelset", leaves=2, max_steps=1, repair=True,
                             ls_resolution=16, ls_original_resolution=16)
    assert result.report["input_repair"]["method"] == ["fill_holes"]
    assert result.report["options"]["validation"]["repair"] is True


def test_array_shapes_are_checked():
    vertices, faces = uv_sphere()
    with pytest.raises(ValueError, match="vertices"):
        foliate.inspect(vertices[:, :2], faces)
    with pytest.raises(TypeError, match="integer"):
        foliate.inspect(vertices, faces.astype(float))


def test_face_arrays_of_any_integer_type_and_layout():
    vertices, faces = uv_sphere()
    expected = foliate.inspect(vertices, faces)
    for f in (faces.astype(np.int32), faces.astype(np.uint16), np.asfortranarray(faces), faces.tolist()):
        info = foliate.inspect(vertices.astype(np.float32), f)
        assert (info["faces"], info["repairs"], info["genus"]) == (expected["faces"], [], 0)


def test_inspect_fields():
    vertices, faces = uv_sphere(radius=2.0)
    info = foliate.inspect(vertices, faces)
    assert info["valid"] is True
    assert info["repairs"] == []
    assert (info["vertices"], info["faces"], info["components"], info["genus"]) == (len(vertices), len(faces), 1, 0)
    assert 0.9 * 4 / 3 * np.pi * 8 < info["volume"] < 4 / 3 * np.pi * 8
    assert np.linalg.norm(info["injection_point"]) < 0.2
    assert info["injection_depth"] > 1.8
    assert info["bounding_box"]["max"] == pytest.approx([2.0, 2.0, 2.0], abs=0.1)
    given = foliate.inspect(vertices, faces, injection=(0.5, 0.0, 0.0))
    assert given["injection_point"] == [0.5, 0.0, 0.0]
    with pytest.raises(foliate.InvalidInput, match="outside"):
        foliate.inspect(vertices, faces, injection=(5.0, 0.0, 0.0))


def test_read_mesh_of_a_file_written_here(tmp_path):
    vertices, faces = uv_sphere(rings=4, segments=5)
    path = tmp_path / "sphere.off"
    lines = ["OFF", f"{len(vertices)} {len(faces)} 0"]
    lines += [" ".join(repr(float(x)) for x in p) for p in vertices]
    lines += ["3 " + " ".join(str(i) for i in f) for f in faces]
    path.write_text("\n".join(lines) + "\n")
    read_vertices, read_faces = foliate.read_mesh(path)
    assert read_vertices.dtype == np.float64 and read_faces.dtype == np.int32
    np.testing.assert_array_equal(read_vertices, vertices)
    np.testing.assert_array_equal(read_faces, faces)

    ply = tmp_path / "sphere.ply"
    foliate.write_mesh(str(ply), read_vertices, read_faces)
    again = foliate.read_mesh(ply)
    np.testing.assert_array_equal(again[0], vertices)
    np.testing.assert_array_equal(again[1], faces)


def test_read_mesh_errors(tmp_path):
    with pytest.raises(foliate.InputUnreadable) as e:
        foliate.read_mesh(tmp_path / "missing.off")
    assert e.value.exit_code == 66
    (tmp_path / "mesh.xyz").write_text("1 2 3\n")
    with pytest.raises(foliate.UsageError):
        foliate.read_mesh(tmp_path / "mesh.xyz")
    (tmp_path / "bad.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    with pytest.raises(foliate.InvalidInput):
        foliate.read_mesh(tmp_path / "bad.off")


def test_exception_classes():
    expected = {"UsageError": 64, "InvalidInput": 65, "InputUnreadable": 66, "SolverError": 70, "ResourceError": 70,
                "OutputError": 73, "IoError": 74, "Interrupted": 130}
    for name, code in expected.items():
        cls = getattr(foliate, name)
        assert issubclass(cls, foliate.Error) and cls.exit_code == code
    assert issubclass(foliate.Error, Exception)
    assert issubclass(foliate.Interrupted, KeyboardInterrupt)
    assert foliate.Interrupted("x").result is None and foliate.SolverError("x").result is None


def test_ctrl_c_interrupts_a_levelset_run():
    """SIGINT from a timer thread stops a run that would take half a minute; the exception comes within 3 s."""
    vertices, faces = uv_sphere()
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # ctest may start us with SIGINT ignored
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(2.0, interrupt)
    begin = time.monotonic()
    try:
        timer.start()
        with pytest.raises(KeyboardInterrupt) as e:
            foliate.foliate(vertices, faces, backend="levelset", leaves=3, injection=(0.4, 0.0, 0.0),
                            ls_resolution=32, ls_original_resolution=32, sphericity=1e-9, max_steps=1000,
                            time_budget=30)
        raised = time.monotonic()
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert sent, f"the run ended after {raised - begin:.1f} s, before the interrupt"
    # Unloaded, the exception comes 0.3 to 0.7 s after the signal; the margin is for a busy machine.
    assert raised - sent[0] < 3.0
    assert isinstance(e.value, foliate.Interrupted) and e.value.exit_code == 130
    # Two seconds in, the flow runs: the exception holds the run so far, and the flow itself stopped within a
    # sub-step (the rest of the delay is the measuring of the leaves so far).
    result = e.value.result
    assert result is not None and result.stop_reason == "interrupted" and len(result.leaves) >= 1
    assert begin + result.report["timing"]["stages"]["flow_total"] < sent[0] + 1.0
