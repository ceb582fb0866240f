"""Known answers for the latched stage checklist."""

from __future__ import annotations

import numpy as np
import pytest

from cogwam_rl.envs.stages import SUBTASK_DONE, Stage, StageTracker


def _tracker(flags, weights=(1.0, 1.0, 2.0)):
    tr = StageTracker()
    tr.reset([Stage(f"s{k}", (lambda k=k: flags[k]), weight=w) for k, w in enumerate(weights)])
    return tr


def test_stages_latch_in_order_and_stay_latched():
    flags = [False, True, False]
    tr = _tracker(flags)
    assert tr.update(1) == 0  # stage 1 holds, but stage 0 has not completed: nothing latches
    flags[0] = True
    assert tr.update(2) == 2  # 0 and then 1 latch at the same step
    flags[0] = flags[1] = False
    assert tr.update(3) == 0
    np.testing.assert_array_equal(tr.done_step, [2, 2, -1])
    assert tr.index == 2 and tr.subtask == "s2" and tr.completed == ["s0", "s1"]
    flags[2] = True
    assert tr.update(4) == 1 and tr.success and tr.subtask == SUBTASK_DONE


def test_ssr_and_weighted_score():
    flags = [True, False, False]
    tr = _tracker(flags)
    tr.update(1)
    assert tr.ssr == pytest.approx(1 / 3)
    assert tr.score == pytest.approx(100 * 1 / 4)


def test_snapshot_rejects_non_prefix_latches():
    tr = _tracker([False] * 3)
    with pytest.raises(ValueError, match="prefix"):
        tr.set_state(np.array([-1, 3, -1]))
    with pytest.raises(ValueError, match="stages"):
        tr.set_state(np.array([1, 2]))
    tr.set_state(np.array([1, 5, -1]))
    assert tr.index == 2


def test_empty_checklist_is_an_error():
    with pytest.raises(ValueError):
        StageTracker().reset([])
