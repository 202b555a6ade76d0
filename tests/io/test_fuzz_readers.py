"""Property-based fuzz of every reader (hypothesis): mutated and generated logs of each format
are read or refused with a LogFormatError naming the file, never anything else, and an accepted
match can be stored, served as strict JSON and analysed (or refused with a domain error).

A few hundred inputs here; benchmarks/fuzz_readers.py runs >= 10 000 and measures memory.
"""

from __future__ import annotations

import tracemalloc

from hypothesis import HealthCheck, given, settings

from reader_fuzz import SEEDS, check, generated_csv, mutated

CI = settings(max_examples=120, deadline=None, database=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def test_the_seeds_are_read():
    assert {name: check(data) for name, data in SEEDS.items()} == dict.fromkeys(SEEDS, "read")


@CI
@given(mutated(SEEDS["rcg"]))
def test_rcg_reader(data):
    check(data)


@CI
@given(mutated(SEEDS["csv"]))
def test_tracking_csv_reader(data):
    check(data)


@CI
@given(mutated(SEEDS["jsonl"]))
def test_tracking_jsonl_reader(data):
    check(data)


@settings(CI, max_examples=80)
@given(generated_csv())
def test_generated_tracking_rows(data):
    tracemalloc.start()
    try:
        check(data, analyse=False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 200 * len(data) + (4 << 20)  # bounded by the input, not by what it claims
