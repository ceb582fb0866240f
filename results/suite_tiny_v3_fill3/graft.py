"""One `separate_semantic` checkpoint from two: the semantic path of one, the action stream of another.

    python results/suite_tiny_v3_fill3/graft.py SEMANTIC ACTION OUT

Kept for graft.sh and graft_sem.sh, which ran it; since 2026-12-25 evening it calls the library's
`cogwam-rl graft` (`cogwam_rl.graft.graft_semantic_path`: the same weights, checked the same way and more),
which replaces an existing OUT as this script always did.
"""

from __future__ import annotations

import sys

from cogwam_rl.graft import GraftConfig, run_graft

if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    run_graft(GraftConfig(semantic=sys.argv[1], action=sys.argv[2], out=sys.argv[3], overwrite=True))
