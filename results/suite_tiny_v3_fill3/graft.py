"""One `separate_semantic` checkpoint from two: the semantic path of one, the action stream of another.

    python results/suite_tiny_v3_fill3/graft.py SEMANTIC ACTION OUT

With `model.separate_semantic=true` the semantic path (`sem_encoder`, `sem_planner`: the gate and the state it
writes) shares no parameter with the action stream (`encoder`, `planner`, `mot`, `teacher`, the action
statistics); the two meet only through the state's tokens. This takes the `sem_*` weights from SEMANTIC and
everything else from ACTION, after checking that both checkpoints are separate_semantic with the same model
config, spec and tokenizer, and writes OUT (safetensors + JSON) with both sources in `extra.graft`. What
it makes is the model `task_weights_semantic=false` stands for (the planner trained on unweighted semantic
batches, the action stream on weighted physical ones), put together from two training runs.
"""

from __future__ import annotations

import sys
from dataclasses import asdict

from cogwam_rl.algos.exposure.train import SEMANTIC_PATH  # the prefixes algo.train=semantic trains
from cogwam_rl.checkpoint import load_checkpoint, resolve, save_checkpoint


def main(semantic: str, action: str, out: str) -> None:
    sem_w, sem_cfg, sem_spec, sem_tok, sem_meta = load_checkpoint(semantic)
    act_w, act_cfg, act_spec, act_tok, act_meta = load_checkpoint(action)
    if not (sem_cfg.separate_semantic and act_cfg.separate_semantic):
        raise SystemExit("both checkpoints must be model.separate_semantic=true")
    if asdict(sem_cfg) != asdict(act_cfg):
        raise SystemExit("the two checkpoints' model configs differ")
    if sem_spec.to_dict() != act_spec.to_dict() or sem_tok.hash != act_tok.hash:
        raise SystemExit("the two checkpoints' specs or tokenizers differ")
    if set(sem_w) != set(act_w):
        raise SystemExit("the two checkpoints hold different parameters")
    weights = {k: (sem_w[k] if k.startswith(SEMANTIC_PATH) else v) for k, v in act_w.items()}
    moved = sum(k.startswith(SEMANTIC_PATH) for k in weights)
    extra = dict(act_meta.get("extra", {}))
    extra["graft"] = {
        "semantic": str(resolve(semantic)),
        "action": str(resolve(action)),
        "semantic_prefixes": list(SEMANTIC_PATH),
        "semantic_tensors": moved,
        "semantic_config": sem_meta.get("extra", {}).get("config", {}),
    }
    save_checkpoint(out, weights, act_cfg, act_spec, act_tok, gate=act_meta.get("gate", "event"), extra=extra)
    print(f"wrote {out}: {moved} semantic-path tensors from {semantic}, {len(weights) - moved} from {action}")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    main(*sys.argv[1:])
