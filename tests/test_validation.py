"""`cranesim validate`: every thesis case of 7.2-7.3 passes, the report and the JSON have their shape."""
import json

from cranesim.runtime.cli import main


def test_validate_all_cases(tmp_path, capsys):
    json_path = tmp_path / "validation.json"
    code = main(["validate", "--out", str(tmp_path), "--json", str(json_path)])
    out = capsys.readouterr().out
    cases = json.loads(json_path.read_text())
    failed = [(c["case"], ch["name"]) for c in cases for ch in c["checks"]
              if not ch["passed"] and not ch.get("informative")]
    assert code == 0, failed
    names = {c["case"] for c in cases}
    assert {"thesis-7.2-1", "thesis-7.2-2", "thesis-7.3-1", "thesis-7.3-2", "thesis-7.3-3", "thesis-7.3-4",
            "thesis-7.3-5"} <= names
    for case in cases:
        assert set(case) == {"case", "passed", "checks"}
        for check in case["checks"]:
            assert {"name", "expected", "measured", "passed"} <= set(check)
    report = (tmp_path / "report.md").read_text()
    assert "| thesis-7.3-4 |" in report and "![" in report
    assert "thesis-7.3-3" in out


def test_validate_one_case_exits_zero(tmp_path, capsys):
    assert main(["validate", "thesis-7.3-4", "--out", str(tmp_path)]) == 0
