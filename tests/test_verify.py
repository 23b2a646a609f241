"""`wsph verify`: the verification table comes from the runs' JSON reports, not from typing."""

import json

from wsph.verify import Case, case_named, load_reports, run_case, table


def test_table_shows_every_check_and_marks_failures(tmp_path):
    case = Case("demo", "noh_1d", {"resolution": 100}, True, "demo case", ("shock_radius",))
    report = {"device": "cpu", "n_motion": 99, "n_stress": 100, "steps": 1601, "wall_run_s": 0.25,
              "metrics": {"error": 1.657, "shock_radius": 0.2012},
              "checks": [{"name": "L1 <= 2.7", "passed": True, "detail": "1.657"},
                         {"name": "shock within 2 spacings", "passed": False, "detail": "+3.1 spacings"}]}
    text = table([(case, report)])
    row = [line for line in text.splitlines() if line.startswith("| demo")][0]
    assert "`wsph run noh_1d --resolution 100`" in row
    assert "99 + 100" in row and "| 1601 |" in row and "1.657" in row and "shock_radius = 0.2012" in row
    assert "PASS L1 <= 2.7: 1.657" in row and "**FAIL** shock within 2 spacings: +3.1 spacings" in row


def test_a_case_runs_and_its_row_is_rebuilt_from_the_report(tmp_path):
    case = case_named("noh_1d_100")
    report = run_case(case, str(tmp_path))
    found = load_reports(str(tmp_path), [case])
    assert len(found) == 1
    with open(tmp_path / case.label / "noh_1d.json") as f:
        on_disk = json.load(f)
    assert on_disk["steps"] == report["steps"] > 0
    row = [line for line in table(found).splitlines() if line.startswith("| noh_1d_100")][0]
    assert f"| {report['steps']} |" in row
    assert f"{report['metrics']['error']:.4g}" in row
    assert ("PASS" in row) or ("FAIL" in row)  # the scene's own acceptance check is shown
