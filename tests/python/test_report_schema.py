"""docs/report.schema.json against real reports of both backends, and against docs/report.md's field list."""
import copy
import json
import pathlib
import re

import pytest
from jsonschema import Draft202012Validator

import foliate
from meshes import uv_sphere

DOCS = pathlib.Path(__file__).resolve().parents[2] / "docs"


@pytest.fixture(scope="module")
def validator():
    schema = json.loads((DOCS / "report.schema.json").read_text())
    Draft202012Validator.check_schema(schema)
    return Draft202012Validator(schema)


@pytest.fixture(scope="module")
def reports():
    vertices, faces = uv_sphere()
    fem = foliate.foliate(vertices, faces, backend="fem", leaves=3, injection=(0.3, 0.1, 0.0), max_steps=3)
    # One face short, repaired: the level set's report carries input_repair.
    levelset = foliate.foliate(vertices, faces[1:], backend="levelset", leaves=3, injection=(0.3, 0.1, 0.0),
                               max_steps=2, ls_resolution=24, ls_original_resolution=24, leaf_faces=200, repair=True)
    return {"fem": fem.report, "levelset": levelset.report}


@pytest.mark.parametrize("backend", ["fem", "levelset"])
def test_real_reports_validate(validator, reports, backend):
    report = reports[backend]
    errors = [f"{list(e.path)}: {e.message}" for e in validator.iter_errors(report)]
    assert errors == []
    # Not vacuous: the leaves beyond the first carry the nested objects the schema describes.
    assert len(report["leaves"]) == 3 and "nesting" in report["leaves"][1]
    assert ("simplification" in report["leaves"][1]) == (backend == "levelset")  # leaf_faces=200
    assert ("input_repair" in report) == (backend == "levelset")  # repair=True of an open mesh


def test_the_schema_rejects_what_the_docs_do_not_allow(validator, reports):
    bad = copy.deepcopy(reports["fem"])
    bad["undocumented"] = 1
    assert not validator.is_valid(bad)
    bad = copy.deepcopy(reports["fem"])
    bad["leaves"][1]["genus"] = "zero"
    assert not validator.is_valid(bad)
    bad = copy.deepcopy(reports["fem"])
    del bad["metrics"]["moment_drift"]
    assert not validator.is_valid(bad)
    bad = copy.deepcopy(reports["fem"])
    bad["stop_reason"] = "done"
    assert not validator.is_valid(bad)


def test_schema_and_report_md_name_the_same_top_level_fields():
    schema = json.loads((DOCS / "report.schema.json").read_text())
    documented = set()
    for line in (DOCS / "report.md").read_text().splitlines():
        if not line.startswith("| `"):
            continue
        first_cell = line.split(" | ")[0]
        for name in re.findall(r"`([a-z_.\[\]0-9]+)`", first_cell):
            documented.add(re.split(r"[.\[]", name)[0])
    assert documented == set(schema["properties"])


def test_a_stopped_report_validates_and_leaves_out_what_it_did_not_measure(validator):
    """max_memory=1 (MiB) is below any process: without the input's self-intersection test (validation's poll) the
    run stops before step 0 and raises with leaf 0 and its report."""
    vertices, faces = uv_sphere()
    with pytest.raises(foliate.ResourceError) as e:
        foliate.foliate(vertices, faces, backend="levelset", leaves=3, injection=(0.3, 0.1, 0.0), max_steps=2,
                        ls_resolution=24, ls_original_resolution=24, max_memory=1, self_intersection_check=False)
    assert e.value.exit_code == 70 and isinstance(e.value, foliate.SolverError)
    assert "memory bound of 1 MiB" in str(e.value)
    report = e.value.result.report
    errors = [f"{list(err.path)}: {err.message}" for err in validator.iter_errors(report)]
    assert errors == []
    assert report["stopped"]["reason"] == "max_memory" and report["stop_reason"] == "max_memory"
    assert report["options"]["max_memory_mb"] == 1
    assert len(e.value.result.leaves) == 1 and report["flow_steps"] == []
    assert "nesting_violations" not in report["metrics"]
    # Without `stopped`, the figures are required again.
    bad = copy.deepcopy(report)
    del bad["stopped"]
    assert not validator.is_valid(bad)
