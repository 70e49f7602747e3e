"""The runs and groups, and the plain-Python key of small bases, against the scan (hypothesis):
for any case base (uniform or made from a few prototypes, with ties), any query (full or only
some features stated) and any k, `rank` and `within` return exactly what keying every case
returns, and the distances are the formula's."""

import math
import random

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import btcbr.casebase.index as index_module
from btcbr.casebase.features import load_schema
from btcbr.casebase.index import FeatureIndex
from btcbr.casebase.vocabulary import load_vocabulary

WORDS = {"category": ["bring", "throw", "vacuum", "guide", "open"],
         "object": ["coke", "tea", "juice", "book", "box", "can", ""],
         "object_state": ["liquid", "hot", "empty", ""],
         "container": ["glass", "cup", "can", ""],
         "location": ["kitchen", "living_room", "bedroom", "sofa", ""],
         "user": ["user", "guest", ""]}
SCHEMA, VOCAB = load_schema(), load_vocabulary()


def _case(rng, prototype, keep=0.8):
    values = {k: (prototype[k] if prototype and rng.random() < keep else rng.choice(v))
              for k, v in WORDS.items()}
    values["time"] = rng.choice(["", f"{rng.randrange(24):02d}:{rng.randrange(0, 60, 30):02d}"])
    values["num_subtasks"] = rng.randrange(1, 8)
    return values


def _build(n, seed, prototypes, keep=0.8):
    rng = random.Random(seed)
    protos = [{k: rng.choice(v) for k, v in WORDS.items()} for _ in range(prototypes)]
    index = FeatureIndex(SCHEMA, VOCAB)
    for i in range(n):
        index.add(f"c{rng.randrange(10**6):06d}-{i}",
                  _case(rng, rng.choice(protos or [None]), keep), usage=rng.randrange(3))
    return index, rng


def _answers(index, query, k, distance):
    return ([(s.row, s.distance, s.contributions) for s in index.rank(query, k)],
            [(s.row, s.distance) for s in index.within(query, distance)])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(1, 400), seed=st.integers(0, 10**6), prototypes=st.sampled_from([0, 2, 5]),
       stated=st.sets(st.sampled_from([*WORDS, "time", "num_subtasks"]), max_size=8),
       k=st.sampled_from([1, 3, 5, 40]), distance=st.sampled_from([0.05, 0.2, 0.5]),
       share=st.sampled_from([0.0, 0.3, 2.0]), keep=st.sampled_from([0.8, 1.0]))
def test_runs_rank_is_brute_force_rank(n, seed, prototypes, stated, k, distance, share, keep):
    """keep 1.0: exact copies of the prototypes' words, so whole runs tie at the k-th key."""
    index, rng = _build(n, seed, prototypes, keep)
    full = _case(rng, None)
    query = {name: full[name] or None for name in stated}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(index_module, "PLAIN", 0)
        mp.setattr(index_module, "SMALL", 10**9)  # brute force: the scan
        want = _answers(index, query, k, distance)
        mp.setattr(index_module, "PLAIN", 10**9)  # the plain-Python key, whatever the size
        assert _answers(index, query, k, distance) == want
        mp.setattr(index_module, "PLAIN", 0)
        mp.setattr(index_module, "SMALL", 0)  # groups and runs, whatever the size
        mp.setattr(index_module, "SCAN_SHARE", share)  # 0: always fall back
        assert _answers(index, query, k, distance) == want
    ranked = want[0]
    assert len(ranked) == min(k, n)
    # brute force in float64, case by case: the same distances, best first
    keys = []
    for row in range(len(index)):
        keys.append(index.explain(query, row).distance)
    expected = sorted(keys)[: len(ranked)]
    assert [d for _, d, _ in ranked] == pytest.approx(expected, abs=1e-5)
    for _, d, shares in ranked:
        assert math.isclose(sum(shares.values()), d, abs_tol=1e-9) or d == 1.0


def test_bulk_loads_the_same_index_add_builds():
    """bulk() from stored columns (what a fleet store loads) ranks exactly as add() did."""
    index, rng = _build(3000, 3, prototypes=4)
    loaded = FeatureIndex(SCHEMA, VOCAB)
    loaded.bulk(index.ids, index.terms, index.codes(), index.view()[1], index.usage[:len(index)])
    for _ in range(20):
        query = {k: v or None for k, v in _case(rng, None).items() if rng.random() < 0.6}
        assert _answers(loaded, query, 5, 0.3) == _answers(index, query, 5, 0.3)
    assert np.array_equal(loaded.view()[0], index.view()[0])


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(1, 300), seed=st.integers(0, 10**6), prototypes=st.sampled_from([0, 3]),
       changes=st.integers(1, 60), small=st.sampled_from([0, 10**9]),
       plain=st.sampled_from([0, 10**9]),
       stated=st.sets(st.sampled_from([*WORDS, "time", "num_subtasks"]), max_size=8),
       k=st.sampled_from([1, 5, 40]))
def test_changes_after_the_runs_are_built_answer_as_a_fresh_build(n, seed, prototypes, changes,
                                                                   small, plain, stated, k):
    """Cases added, removed and used after the first query (kept in place: runs left, a tail)
    give exactly what an index built afresh from the same cases gives, on every path."""
    index, rng = _build(n, seed, prototypes, keep=1.0)
    full = _case(rng, None)
    query = {name: full[name] or None for name in stated}
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(index_module, "SMALL", small)
        mp.setattr(index_module, "PLAIN", plain)  # 10**9: the plain key (its lists made anew)
        mp.setattr(index_module, "TAIL", 10**9)  # never rebuilt: the tail and freed slots
        _answers(index, query, k, 0.2)  # builds the runs
        for i in range(changes):
            op = rng.random()
            if op < 0.4 or not len(index):
                index.add(f"new-{i}", _case(rng, None), usage=rng.randrange(3))
            elif op < 0.7:
                index.remove(rng.choice(index.ids))
            else:
                case_id = rng.choice(index.ids)
                index.set_usage(case_id, index.usage_of(case_id) + 1)
            if rng.random() < 0.3:
                _answers(index, query, k, 0.2)  # queries between the changes
        assert index._built is not None and (index._tail or index._freed)
        fresh = FeatureIndex(SCHEMA, VOCAB)
        fresh.bulk(index.ids, index.terms, index.codes(), index.view()[1],
                   index.usage[:len(index)])
        assert _answers(index, query, k, 0.2) == _answers(fresh, query, k, 0.2)
