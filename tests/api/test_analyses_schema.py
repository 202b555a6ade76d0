"""The validation block of stored analysis runs, as the API serves it, for runs stored before
and after nested validation existed."""

from matchlab.api.schemas import ValidationOut


def test_runs_stored_before_nested_validation_keep_their_thesis_figures():
    old = {"best_single": 0.79, "best_pair": 0.98, "best_triple": 0.99, "sign_test_p": 3e-15,
           "n_train": [25, 25], "n_test": [932, 932], "best_hubs": {}}
    v = ValidationOut.from_report(old)
    assert v.nested is None and v.sign_test_p == 3e-15
    assert (v.thesis_protocol.best_single, v.thesis_protocol.best_pair, v.thesis_protocol.best_triple) == (0.79, 0.98, 0.99)
    assert v.thesis_protocol.n_test == [932, 932]
    assert ValidationOut.from_report(None) is None


def test_nested_figures_with_their_interval_and_too_small_test_halves():
    figure = {"accuracy": 0.98, "interval": [0.958, 0.994], "correct": 237, "contained": 241, "broadness": 0.26,
              "selection_specificity": 0.99, "variables": ["a", "b"], "relations": [">", "<"]}
    new = {"nested": {"meaningful": True, "reason": None, "n_selection": [466, 466], "n_test": [466, 466],
                      "min_test": 30, "confidence": 0.95, "exact": True, "best_single": None,
                      "best_pair": figure, "best_triple": figure},
           "thesis_protocol": {"best_single": 0.8, "best_pair": 0.985, "best_triple": 0.989, "n_test": [932, 932]},
           "sign_test_p": 1e-9, "n_train": [25, 25]}
    v = ValidationOut.from_report(new)
    assert v.nested.best_pair.interval == [0.958, 0.994] and v.nested.best_pair.contained == 241
    assert v.nested.best_single is None and v.thesis_protocol.best_pair == 0.985
    small = {**new, "nested": {**new["nested"], "meaningful": False, "reason": "test split of 13 + 13 ...",
                               "best_pair": {**figure, "accuracy": None, "interval": None, "correct": None,
                                             "contained": None}}}
    v = ValidationOut.from_report(small)
    assert not v.nested.meaningful and v.nested.best_pair.accuracy is None and "13 + 13" in v.nested.reason
