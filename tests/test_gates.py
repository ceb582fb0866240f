"""Known answers for the gate registry."""

from __future__ import annotations

import pytest
import torch

from cogwam_rl.gates import GateInput, parse_gate


def _inp(n, logits=None, changed=None):
    n = torch.tensor(n)
    return GateInput(
        n_decisions=n,
        logits=logits if logits is not None else torch.zeros(len(n), 2),
        stage_changed=None if changed is None else torch.tensor(changed),
    )


def test_sync_and_async():
    assert parse_gate("sync")(_inp([0, 1, 2, 3])).tolist() == [True] * 4
    assert parse_gate("async:3")(_inp([0, 1, 2, 3, 4, 5, 6])).tolist() == [1, 0, 0, 1, 0, 0, 1]


def test_event_threshold_and_forced_first_update():
    logits = torch.tensor([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [3.0, 0.0]])
    gate = parse_gate("event")
    assert gate(_inp([3, 3, 3, 0], logits)).tolist() == [True, False, True, True]  # p >= 0.5; first forced
    strict = parse_gate("event:0.9")
    assert strict(_inp([3, 3, 3, 3], logits)).tolist() == [False, False, False, False]


def test_oracles_follow_the_true_stage_change():
    gate = parse_gate("oracle")
    assert gate(_inp([0, 1, 2], changed=[False, True, False])).tolist() == [True, True, False]
    assert parse_gate("oracle_state").writes_truth
    with pytest.raises(ValueError, match="stage"):
        gate(_inp([1]))


def test_never_means_never():
    assert parse_gate("never")(_inp([0, 1, 2])).tolist() == [False, False, False]


@pytest.mark.parametrize("spec", ["bogus", "async", "async:0", "event:2", "sync:1"])
def test_bad_specs_name_the_valid_ones(spec):
    with pytest.raises(ValueError, match="gate spec"):
        parse_gate(spec)
