import json

from typer.testing import CliRunner

from matchlab.cli import _register_all, app

runner = CliRunner()
_register_all()


def test_hubs_json_on_table_4_8(reference_dir):
    result = runner.invoke(app, ["hubs", "--incidence", str(reference_dir / "table_4_8_incidence.csv"), "--json"])
    assert result.exit_code == 0, result.output
    hubs = [json.loads(line) for line in result.stdout.splitlines()]  # JSON Lines, one hub a line
    assert len(hubs) == 91
    assert {"variables": ["x25", "x26", "x27", "x28", "x29", "x30"], "support": 6} in hubs
    again = runner.invoke(app, ["hubs", "--incidence", str(reference_dir / "table_4_8_incidence.csv"),
                                "--json", "--min-support", "5", "--engine", "pyfim"])
    assert all(json.loads(line)["support"] >= 5 for line in again.stdout.splitlines())


def test_malformed_csv_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("primitive,a,b\np1,1,0\np2,1,2\n")
    result = runner.invoke(app, ["hubs", "--incidence", str(bad), "--json"])
    assert result.exit_code == 2
    assert f"{bad}, line 3" in result.output and "0 or 1" in result.output
    short = tmp_path / "short.csv"
    short.write_text("primitive,a,b\np1,1\n")
    result = runner.invoke(app, ["hubs", "--incidence", str(short)])
    assert result.exit_code == 2 and "line 2" in result.output and "expected 3 fields" in result.output
    result = runner.invoke(app, ["hubs", "--incidence", str(tmp_path / "missing.csv")])
    assert result.exit_code == 2
