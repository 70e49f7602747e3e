"""Weighted k-NN over the shipped library: ranking, explanations, thresholds, ties, and agreement
of the vectorised index with a plain per-case computation of the paper's formula."""

import math
import random
from dataclasses import replace

import pytest
from rapidfuzz import fuzz

from btcbr.casebase import CaseBase, Stored, parse
from btcbr.casebase.features import load_schema, minutes
from btcbr.casebase.index import FeatureIndex
from btcbr.casebase.vocabulary import load_vocabulary


@pytest.fixture(scope="module")
def cb(tmp_path_factory):
    base = CaseBase.open(tmp_path_factory.mktemp("retrieval") / "cases.db")
    yield base
    base.close()


def test_bring_me_a_coke_retrieves_the_glass_of_coke_case_first(cb):
    for text in ("Bring me a coke", "could you fetch me a cola?",
                 "get me a can of coke from the kitchen"):
        best = cb.retrieve(parse(text), k=5)[0]
        assert best.case.id == "bring-glass-of-coke", text
        assert cb.similar_enough(best)


@pytest.mark.parametrize("text, case_id", [
    ("please throw this can into the wastebasket", "throw-can"),
    ("vacuum the living room", "vacuum-living-room"),
    ("hoover the bedroom", "vacuum-bedroom"),
    ("take the guest to the kitchen", "guide-guest-to-kitchen"),
    ("open the bedroom door", "open-bedroom-door"),
    ("push the box", "push-box"),
])
def test_other_tasks_find_their_case(cb, text, case_id):
    assert cb.retrieve(parse(text), k=1)[0].case.id == case_id


def test_explanations_sum_to_the_distance(cb):
    for text in ("Bring me a coke at 7 pm in the living room", "bring me hot tea",
                 "throw the book", "water the plants", "guide the user to the bedroom"):
        matches = cb.retrieve(parse(text), k=15)
        assert [m.distance for m in matches] == sorted(m.distance for m in matches)
        for m in matches:
            assert 0.0 <= m.distance <= 1.0
            assert sum(m.contributions.values()) == pytest.approx(m.distance, abs=1e-9)


def test_a_task_no_case_resembles_exceeds_max_distance(cb):
    for text in ("water the plants", "sing me a song"):
        best = cb.retrieve(parse(text), k=1)[0]
        assert best.distance > cb.schema.max_distance, text
        assert not cb.similar_enough(best)


def test_unstated_features_spread_their_weight_category_counts_as_far():
    schema = load_schema()
    index = FeatureIndex(schema, load_vocabulary())
    index.add("a", {"category": "bring", "object": "coke", "location": "kitchen",
                    "time": "18:00", "num_subtasks": 6})
    (hit,) = index.rank({"category": "bring", "object": "coke"}, 1)
    assert hit.distance == 0.0  # nothing stated differs
    (hit,) = index.rank({"object": "coke"}, 1)  # no verb: category at distance 1
    w = {f.name: f.weight for f in schema.features}
    assert hit.distance == pytest.approx(math.sqrt(w["category"] / (w["category"] + w["object"])))
    (hit,) = index.rank({"category": "bring", "object": "coke", "time": "06:00"}, 1)
    # 12 h apart: d_time = 1
    assert hit.distance == pytest.approx(math.sqrt(w["time"] / (w["time"] + w["category"]
                                                                + w["object"])))


def test_time_is_cyclic():
    index = FeatureIndex(load_schema(), load_vocabulary())
    index.add("late", {"category": "wait", "time": "23:30"})
    index.add("noon", {"category": "wait", "time": "12:00"})
    assert index.rank({"category": "wait", "time": "00:30"}, 1)[0].row == 0


def test_ties_break_by_usage_then_id(tmp_path):
    with CaseBase.open(tmp_path / "cases.db") as cb:
        glass = cb.get("bring-glass-of-coke")
        can = replace(glass, id="bring-can-of-coke", container="can")
        assert isinstance(cb.retain(can), Stored)
        ranked = [m.case.id for m in cb.retrieve(parse("Bring me a coke"), k=2)]
        assert ranked == ["bring-can-of-coke", "bring-glass-of-coke"]  # equal: by id
        cb.retain(glass)  # a duplicate: the glass case is used once more
        ranked = [m.case.id for m in cb.retrieve(parse("Bring me a coke"), k=2)]
        assert ranked == ["bring-glass-of-coke", "bring-can-of-coke"]  # equal: by usage
        # a stated container decides
        assert cb.retrieve(parse("bring me a can of coke"), k=1)[0].case.id == "bring-can-of-coke"


def _reference_distance(query, values, schema, vocab):
    """The paper's formula for one case, computed directly (no arrays, no caches)."""
    num = den = 0.0
    for f in schema.features:
        q = query.get(f.name)
        if q in (None, ""):
            if f.if_missing is not None:
                num += f.weight * f.if_missing ** 2
                den += f.weight
            continue
        c = values.get(f.name, "")
        if f.kind == "string":
            if c == q:
                d = 0.0
            elif not c:
                d = 1.0
            else:
                d = 1 - schema.fuzzy * fuzz.WRatio(q, c) / 100
                if vocab.is_related(q, c):
                    d = min(d, schema.related)
        elif f.kind == "time":
            cm = minutes(str(c)) if c else None
            if cm is None:
                d = 0.5
            else:
                d = abs(math.sin(math.pi * (minutes(q) - cm) / 1440))
        else:
            span = f.high - f.low
            d = abs(min(max((q - f.low) / span, 0), 1) - min(max((c - f.low) / span, 0), 1))
        num += f.weight * d * d
        den += f.weight
    return math.sqrt(num / den) if den else 1.0


def test_vectorised_index_agrees_with_a_per_case_loop():
    schema, vocab = load_schema(), load_vocabulary()
    rng = random.Random(7)
    words = {"category": ["bring", "throw", "vacuum", "guide", "open", "push", "water"],
             "object": ["coke", "tea", "juice", "book", "box", "can", "guest", "", "lamp"],
             "object_state": ["liquid", "hot", "empty", ""],
             "container": ["glass", "cup", "can", ""],
             "location": ["kitchen", "living_room", "bedroom", "hallway", "sofa", ""],
             "user": ["user", "guest", "elder", ""]}
    index = FeatureIndex(schema, vocab)
    cases = {}
    for i in range(400):
        values = {k: rng.choice(v) for k, v in words.items()}
        values["time"] = rng.choice(["", f"{rng.randrange(24):02d}:{rng.randrange(60):02d}"])
        values["num_subtasks"] = rng.randrange(1, 15)
        cases[f"c{i:03d}"] = values
        index.add(f"c{i:03d}", values)
    for _ in range(30):
        query = {k: rng.choice(v + [""]) or None for k, v in words.items()}
        query["time"] = rng.choice([None, f"{rng.randrange(24):02d}:00"])
        query["num_subtasks"] = rng.choice([None, rng.randrange(0, 13)])
        ranked = index.rank(query, 5)
        expected = sorted(cases, key=lambda c: (
            round(_reference_distance(query, cases[c], schema, vocab), 5), c))[:5]
        got = [index.ids[s.row] for s in ranked]
        for s, cid in zip(ranked, expected, strict=True):
            want = _reference_distance(query, cases[cid], schema, vocab)
            assert s.distance == pytest.approx(want, abs=2e-4)
        assert [round(_reference_distance(query, cases[c], schema, vocab), 4) for c in got] == \
            [round(_reference_distance(query, cases[c], schema, vocab), 4) for c in expected]


def _random_index(n, seed, words=None):
    """An index of n random cases (some values missing, some usage) and their values."""
    schema, vocab = load_schema(), load_vocabulary()
    rng = random.Random(seed)
    words = words or {
        "category": ["bring", "throw", "vacuum", "guide", "open", "push", "water"],
        "object": ["coke", "tea", "juice", "book", "box", "can", "guest", "", "lamp"],
        "object_state": ["liquid", "hot", "empty", ""],
        "container": ["glass", "cup", "can", ""],
        "location": ["kitchen", "living_room", "bedroom", "hallway", "sofa", ""],
        "user": ["user", "guest", "elder", ""]}
    index = FeatureIndex(schema, vocab)
    cases = {}
    for i in range(n):
        values = {k: rng.choice(v) for k, v in words.items()}
        values["time"] = rng.choice(["", f"{rng.randrange(24):02d}:{rng.randrange(60):02d}"])
        values["num_subtasks"] = rng.randrange(1, 15)
        cases[f"c{i:05d}"] = values
        index.add(f"c{i:05d}", values, usage=rng.randrange(3))
    queries = []
    for _ in range(25):
        query = {k: rng.choice(v + [""]) or None for k, v in words.items()}
        query["time"] = rng.choice([None, f"{rng.randrange(24):02d}:{rng.randrange(60):02d}"])
        query["num_subtasks"] = rng.choice([None, rng.randrange(0, 13)])
        queries.append(query)
    queries.append({})  # nothing stated: the category's fixed distance only
    return index, cases, queries


def _results(index, queries):
    return [([(s.row, s.distance, s.contributions) for s in index.rank(q, k)], k)
            for q in queries for k in (1, 5, 40)] + \
        [([(s.row, s.distance, s.contributions) for s in index.within(q, d)], d)
         for q in queries for d in (0.1, 0.35)]


def test_grouped_reads_return_what_the_direct_key_returns(monkeypatch):
    """Reading groups by their lower bound only picks candidates: ranking, ties, distances
    and explanations are those of keying every case directly (and of the fallback)."""
    import btcbr.casebase.index as index_module

    index, _, queries = _random_index(3000, seed=11)
    monkeypatch.setattr(index_module, "SMALL", 10**9)
    direct = _results(index, queries)
    monkeypatch.setattr(index_module, "SMALL", 0)
    monkeypatch.setattr(index_module, "SCAN_SHARE", 2.0)  # never fall back
    grouped = _results(index, queries)
    assert grouped == direct
    assert any(len(r) > 5 for r, _ in direct)  # within() found groups, not only singles


def test_grouped_reads_agree_with_the_formula_and_ties(monkeypatch):
    import btcbr.casebase.index as index_module

    monkeypatch.setattr(index_module, "SMALL", 0)
    monkeypatch.setattr(index_module, "SCAN_SHARE", 2.0)
    schema, vocab = load_schema(), load_vocabulary()
    index, cases, queries = _random_index(1500, seed=5)
    for query in queries:
        ranked = index.rank(query, 5)
        want = sorted(_reference_distance(query, v, schema, vocab) for v in cases.values())[:5]
        assert [s.distance for s in ranked] == pytest.approx(want, abs=2e-4)
        for s in ranked:
            assert sum(s.contributions.values()) == pytest.approx(s.distance, abs=1e-9)
    # exact duplicates (same features) tie: more used first, then the smaller id
    for case_id, usage in (("z-dup", 0), ("a-dup", 0), ("m-dup", 5)):
        index.add(case_id, {"category": "bring", "object": "plant", "location": "desk",
                            "time": "03:07", "num_subtasks": 7}, usage)
    top = index.rank({"category": "bring", "object": "plant", "location": "desk",
                      "time": "03:07", "num_subtasks": 7}, 3)
    assert [index.ids[s.row] for s in top] == ["m-dup", "a-dup", "z-dup"]
    assert [s.distance for s in top] == [0.0, 0.0, 0.0]


def test_codes_stay_right_when_a_vocabulary_outgrows_its_bits():
    """New words widen a feature's code (its table, then the code type); nothing is lost."""
    schema, vocab = load_schema(), load_vocabulary()
    index = FeatureIndex(schema, vocab)
    cases = {}
    for i in range(300):
        values = {"category": f"task{i % 40}", "object": f"thing{i}", "location": "kitchen",
                  "user": ["user", "guest"][i % 2], "num_subtasks": i % 12}
        cases[f"c{i:03d}"] = values
        index.add(f"c{i:03d}", values)
        if i % 50 == 49:
            index.remove(f"c{i - 7:03d}")
            del cases[f"c{i - 7:03d}"]
    assert index.bits[index._string_pos["object"]] >= 8  # grew from 1 bit, several repacks
    codes = index.codes()
    for i, f in enumerate(index.strings):
        got = [index.terms[i][c] for c in codes[i]]
        assert got == [str(cases[cid].get(f.name, "")) for cid in index.ids]
    (hit,) = index.rank({"category": "task7", "object": "thing247", "user": "guest"}, 1)
    assert index.ids[hit.row] == "c247" and hit.distance == 0.0


def test_a_schema_without_string_features_still_ranks(monkeypatch):
    import btcbr.casebase.index as index_module
    from btcbr.casebase.features import Feature

    monkeypatch.setattr(index_module, "SMALL", 0)  # even where groups would be read
    schema = replace(load_schema(), features=(Feature("time", "time", 0.5, None),
                                              Feature("num_subtasks", "number", 0.5, None,
                                                      0.0, 12.0)))
    index = FeatureIndex(schema, load_vocabulary())
    for i, (time, count) in enumerate([("08:00", 3), ("20:00", 3), ("08:10", 9)]):
        index.add(f"c{i}", {"time": time, "num_subtasks": count})
    ranked = index.rank({"time": "08:05", "num_subtasks": 3}, 3)
    assert [index.ids[s.row] for s in ranked] == ["c0", "c2", "c1"]
    assert ranked[-1].distance == pytest.approx(math.sqrt(0.5 * math.sin(math.pi * 715 / 1440)
                                                          ** 2), abs=1e-6)


def _reference_term_distance(word, term, schema, vocab):
    """One word's distance to one term by features.toml [similarity], computed directly."""
    if not term:
        return 1.0
    if word == term:
        return 0.0
    d = 1 - schema.fuzzy * fuzz.WRatio(word, term) / 100
    return min(d, schema.related) if vocab.is_related(word, term) else d


def _check_tables(index):
    """Every table row is the term's on-the-fly distance row, padded; nothing else in it."""
    schema, vocab = index.schema, index.vocabulary
    for i, terms in enumerate(index.terms):
        table = index._dist[i]
        assert table.shape == (1 << index.bits[i],) * 2
        for j, term in enumerate(terms[1:], start=1):
            fresh = index.fuzzy_distances(i, term)
            assert table[j, : len(terms)].tolist() == fresh.tolist(), (i, term)
            assert not table[j, len(terms):].any()  # padding
            assert fresh.tolist() == pytest.approx(
                [_reference_term_distance(term, t, schema, vocab) for t in terms], abs=1e-6)


def test_term_tables_equal_the_on_the_fly_distances_as_the_vocabulary_grows():
    index, _, _ = _random_index(200, seed=3)
    _check_tables(index)
    before = list(index.bits)
    extra = ["cola", "coke_can", "soda", "juice", "milk"] + [f"thing{j}" for j in range(40)]
    for j, word in enumerate(extra):  # new objects (several code widenings), related words
        index.add(f"new{j:02d}", {"category": ["bring", "fetch", "tidy"][j % 3], "object": word,
                                  "location": ["kitchen", "pantry"][j % 2], "num_subtasks": 4})
    assert index.bits[index._string_pos["object"]] > before[index._string_pos["object"]]
    _check_tables(index)
    rebuilt = FeatureIndex(index.schema, index.vocabulary)  # the same vocabulary in one go
    rebuilt.bulk(index.ids, index.terms, index.codes(), index.view()[1], index.usage[:len(index)])
    for mine, theirs in zip(index._dist, rebuilt._dist, strict=True):
        assert mine.tolist() == theirs.tolist()


def test_an_unknown_query_word_is_scored_by_fuzzy_similarity():
    schema, vocab = load_schema(), load_vocabulary()
    index, cases, _ = _random_index(300, seed=4)
    terms = [list(t) for t in index.terms]
    obj = index._string_pos["object"]
    for word in ("kokee", "juise", "lampshade", "cola"):  # typos, a longer word, an alias
        assert word not in index.terms[obj]
        got = index.string_distances(obj, word)
        assert got.tolist() == pytest.approx(
            [_reference_term_distance(word, t, schema, vocab) for t in index.terms[obj]],
            abs=1e-6)
        query = {"category": "bring", "object": word, "container": "can", "time": "18:00"}
        ranked = index.rank(query, 5)
        want = sorted(_reference_distance(query, v, schema, vocab) for v in cases.values())[:5]
        assert [s.distance for s in ranked] == pytest.approx(want, abs=2e-4)
        (hit,) = index.rank(query, 1)
        values = cases[index.ids[hit.row]]
        d = _reference_term_distance(word, values.get("object", ""), schema, vocab)
        wsum = sum(f.weight for f in schema.features if f.name in query)
        weight = next(f.weight for f in schema.features if f.name == "object")
        assert hit.contributions["object"] == pytest.approx(
            weight * d * d / wsum / hit.distance, abs=1e-6)
    assert index.terms == terms  # a query never adds to the vocabulary


def test_precomputed_rows_rank_exactly_as_scoring_every_word(monkeypatch):
    """Tables are a shortcut, never a different answer: with no tables at all (every word
    scored per query, TABLE_TERMS = 0) ids, distances, explanations and ties are identical."""
    import btcbr.casebase.index as index_module

    for direct in (10**9, 0):
        monkeypatch.setattr(index_module, "SMALL", direct)
        with_tables, _, queries = _random_index(1200, seed=8)
        queries += [{"category": "brng", "object": "kokee", "location": "kitchn"},
                    {"category": "bring", "object": "coke", "user": "elderly"}]
        monkeypatch.setattr(index_module, "TABLE_TERMS", 0)
        without, _, _ = _random_index(1200, seed=8)
        assert all(t is None for t in without._dist)
        assert all(t is not None for t in with_tables._dist)
        assert _results(with_tables, queries) == _results(without, queries)
        monkeypatch.undo()
