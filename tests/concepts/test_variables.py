import json

import numpy as np
import pytest

from matchlab.concepts.classify.variables import VariableClasses, classify_averages, classify_variables
from matchlab.errors import AnalysisError

# Table 4.5 (Ma, Ga, Ba of the 66 strategy variables, as printed: two decimals); x60-x66 are 0.
TABLE_4_5 = """
6349.00 6413.50 6413.50|5650.40 5620.00 5620.00|50.00 52.72 47.27|353.40 342.00 342.00|57.73 57.99 56.32
49.58 39.67 59.33|63.14 67.96 57.75|57.26 62.31 51.78|13.32 14.14 12.55|50.00 50.72 49.28|4.68 5.04 4.41
1.28 1.27 1.28|68.60 72.16 66.17|31.35 33.73 27.82|176.85 186.00 156.38|5.70 8.50 4.75|31.09 63.05 14.69
0.76 0.75 0.77|4.82 4.82 4.82|0.87 0.84 0.91|9.09 8.88 9.36|0.69 0.69 0.71|1.63 1.53 1.71|2.64 2.52 2.74
3.63 3.47 3.73|4.63 4.41 4.81|5.53 5.33 5.70|6.63 6.41 6.91|7.42 7.24 7.67|8.33 8.17 8.53|9.13 8.96 9.34
10.24 10.06 10.38|3.10 3.04 3.00|4.06 3.97 3.95|4.90 4.78 4.86|5.91 5.80 5.81|6.48 6.37 6.40
7.23 7.20 7.12|9.10 9.08 9.00|9.58 9.57 9.52|10.00 10.02 9.96|10.45 10.48 10.46|10.98 10.98 10.99
0.01 0.01 0.00|0.22 0.24 0.22|0.57 0.60 0.67|1.10 1.20 1.18|1.74 1.89 1.83|3.49 3.56 3.64|4.50 4.62 4.62
5.21 5.29 5.30|6.52 6.63 6.45|7.39 7.45 7.33|8.45 8.46 8.49|57.97 55.48 55.47|38.74 40.98 40.97
3.11 3.35 3.38|0.16 0.18 0.17|0.01 0.01 0.00
"""
# Table 4.7: the 34 significant variables and their relations.
TABLE_4_7 = {3: ">", 5: ">", 6: "<", 7: ">", 8: ">", 9: ">", 10: ">", 11: ">", 13: ">", 14: ">", 15: ">",
             16: ">", 17: ">", 18: "<", 20: "<", 21: "<", 22: "<", 41: ">", 43: "<", 44: ">", 45: ">",
             52: ">", 53: ">", 59: ">", **{i: "<" for i in range(23, 33)}}


def table_4_5():
    rows = [list(map(float, c.split())) for c in TABLE_4_5.replace("\n", "|").split("|") if c.strip()]
    rows += [[0.0, 0.0, 0.0]] * 7
    assert len(rows) == 66
    return np.array(rows)


def test_table_4_5_averages_give_table_4_7_relations():
    avg = table_4_5()
    names = [f"x{i}" for i in range(1, 67)]
    significant, _ = classify_averages(avg[:, 0], avg[:, 1], avg[:, 2], np.ones(66), names)
    found = {v.index + 1: v.relation for v in significant}
    # every variable the printed averages separate strictly is in Table 4.7 with the same relation
    assert all(TABLE_4_7.get(i) == r for i, r in found.items())
    # the rest of Table 4.7 are ties at two decimals (e.g. x43: Ma 10.98, Ga 10.98)
    ties = {i for i in range(66) if avg[i, 1] == avg[i, 0] or avg[i, 2] == avg[i, 0]}
    assert set(TABLE_4_7) - set(found) <= {i + 1 for i in ties}
    assert len(found) == 29 and found[6] == "<" and found[17] == ">"


def test_common_variables_constant_and_close():
    # x60-x66 are 0 in every strategy (Table 4.6); a variable with |Ga - Ba| = 1 % of its range is common.
    labels = np.array([1, 1, -1, -1, 0], np.int8)
    X = np.array([[0, 10.0, 5.0], [0, 0.0, 6.0], [0, 10.0, 1.0], [0, 0.1, 2.0], [0, 5.0, 3.0]])
    vc = classify_variables(X, labels, ["x60", "near", "sig"])
    assert [c.name for c in vc.common] == ["x60", "near"]
    # like x43 (Tables 4.6 and 4.7) 'near' is common and, its averages straddling Ma, significant too
    assert [(v.name, v.relation) for v in vc.significant] == [("near", "<"), ("sig", ">")]
    assert vc.significant[1].threshold == pytest.approx(3.4)
    assert vc.discarded == ()
    assert vc.value_range == (0.0, 10.0, 5.0)


def test_nan_is_left_out_of_averages():
    labels = np.array([1, 1, -1, -1], np.int8)
    X = np.array([[4.0], [np.nan], [0.0], [2.0]])
    vc = classify_variables(X, labels)
    assert vc.desirable_mean == (4.0,) and vc.global_mean == (2.0,)
    assert vc.significant[0].relation == ">"


def test_json_round_trip_and_errors():
    vc = classify_variables(np.array([[1.0, np.nan], [0.0, np.nan]]), np.array([1, -1]))
    again = VariableClasses.from_dict(json.loads(json.dumps(vc.to_dict())))
    assert again.significant == vc.significant and np.isnan(again.global_mean[1])
    with pytest.raises(AnalysisError):
        classify_variables(np.ones((3, 2)), np.array([1, 1, 0]))
    with pytest.raises(AnalysisError):
        classify_variables(np.ones((3, 2)), np.array([1, -1]))
