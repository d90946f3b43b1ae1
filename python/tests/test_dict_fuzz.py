"""A fuzz campaign of the dict path (issue 21, F21): scenario dicts mutated at random (a fixed
seed, so every CI run is the same campaign) go through toml_of_dict and the reader. Every one
must end in a result or a ValueError/TypeError naming what is wrong: never a crash of the
interpreter, never another exception, never a NaN in a result."""
import copy
import json
import math
import random
import tomllib

import pytest

import sinsalign
from conftest import SEED

ODD = [None, True, False, 0, -1, 2**63, -2**64, 1e308, -1e308, float("nan"), float("inf"), 1e-320,
       "", "x", "1e3", "\x00", "é", b"bytes", 1j, [], [[]], [1, "a"], {}, {"k": 1}, (1, 2, 3),
       object(), 10**400, [0.0] * 4, [1.0, 2.0], -0.0]


def mutations(base, rng):
    d = copy.deepcopy(base)
    for _ in range(rng.randint(1, 4)):
        table = rng.choice(list(d.keys()) + ["zz", 7])
        kind = rng.random()
        if table not in d or not isinstance(d.get(table), dict):
            d[table] = rng.choice(ODD) if kind < 0.5 else {"k": rng.choice(ODD)}
            continue
        keys = list(d[table].keys())
        if kind < 0.15 and keys:
            del d[table][rng.choice(keys)]
        elif kind < 0.30:
            d[table][rng.choice(["k", "extra", 3, ""])] = rng.choice(ODD)
        elif keys:
            k = rng.choice(keys)
            v = d[table][k]
            if isinstance(v, list) and v and rng.random() < 0.5:
                v = list(v)
                v[rng.randrange(len(v))] = rng.choice(ODD)
                d[table][k] = v
            elif isinstance(v, (int, float)) and not isinstance(v, bool) and rng.random() < 0.5:
                d[table][k] = v * rng.choice([-1, 0, 1e6, 1e-6, 1.000001])
            else:
                d[table][k] = rng.choice(ODD)
    return d


def finite_numbers(x):
    if isinstance(x, dict):
        return all(finite_numbers(v) for v in x.values())
    if isinstance(x, list):
        return all(finite_numbers(v) for v in x)
    if isinstance(x, float):
        return math.isfinite(x)
    return True


@pytest.mark.parametrize("chunk", range(4))
def test_mutated_dicts_are_results_or_clear_errors(chunk):
    with open(SEED, "rb") as f:
        base = tomllib.load(f)
    base["timing"]["duration_s"] = 3.0  # a valid run is short; the reader's checks are whole
    base["timing"]["average_from_s"] = 2.0
    base["observer"] = {"filter_start_s": 0.1, "coarse_from_s": 0.1, "start_s": 1.0}
    rng = random.Random(1000 + chunk)
    outcomes = {"result": 0, "ValueError": 0, "TypeError": 0}
    for _ in range(250):
        d = mutations(base, rng)
        try:
            r = sinsalign.check(d)
            assert r["valid"] is True
            r = sinsalign.align(d)
            assert finite_numbers(r), json.dumps(d, default=repr)[:300]
            outcomes["result"] += 1
        except ValueError as e:
            assert str(e) and "\n" not in str(e).strip(), repr(e)
            outcomes["ValueError"] += 1
        except TypeError as e:
            assert str(e), repr(e)
            outcomes["TypeError"] += 1
    assert outcomes["ValueError"] > 50, outcomes  # the campaign reaches the reader's checks
