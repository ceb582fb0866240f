"""DAgger's expert-mixing ``beta`` and the exposure share ``rho`` per iteration ``k`` of ``K``.

=============  ==========================================================================================
beta kind      beta_k
=============  ==========================================================================================
``fixed``      ``start``
``linear``     ``start + (end - start) * k / (K - 1)``  (``start`` when ``K == 1``)
``exp``        ``max(end, start * decay ** k)``
``adaptive``   ``clip(start * (1 - ssr / 100), end, start)`` with ``ssr`` the last iteration's on-policy SSR
               (``start`` before any is measured): the expert drives less as the policy progresses
=============  ==========================================================================================

=============  ==========================================================================================
rho kind       rho_k
=============  ==========================================================================================
``fixed``      ``value``
``paper``      the paper's ramp over training progress ``k / K`` (0 until 60%, 0.2 at 80%, 0.5 at 100%)
``adaptive``   ``clip(1 - sem_acc / 100, lo, hi)`` with ``sem_acc`` the last iteration's closed-loop
               semantic accuracy (``hi`` before any is measured): the more often the visited state is
               wrong, the more the action branch trains on it
=============  ==========================================================================================
"""

from __future__ import annotations

from ..bc.schedule import PAPER_RHO, rho_at

BETA_KINDS = ("fixed", "linear", "exp", "adaptive")
RHO_KINDS = ("fixed", "paper", "adaptive")


def beta_at(
    kind: str, k: int, total: int, *, start: float, end: float, decay: float, ssr: float | None = None
) -> float:
    if kind == "fixed":
        return float(start)
    if kind == "linear":
        return float(start) if total <= 1 else float(start + (end - start) * min(1.0, k / (total - 1)))
    if kind == "exp":
        return float(max(end, start * decay**k))
    if kind == "adaptive":
        if ssr is None:
            return float(start)
        return float(min(start, max(end, start * (1.0 - ssr / 100.0))))
    raise ValueError(f"unknown beta schedule {kind!r}; valid: {', '.join(BETA_KINDS)}")


def rho_for(
    kind: str, k: int, total: int, *, value: float, lo: float, hi: float, sem_acc: float | None = None
) -> float:
    if kind == "fixed":
        return float(value)
    if kind == "paper":
        return float(rho_at(k / max(1, total), PAPER_RHO))
    if kind == "adaptive":
        if sem_acc is None:
            return float(hi)
        return float(min(hi, max(lo, 1.0 - sem_acc / 100.0)))
    raise ValueError(f"unknown rho schedule {kind!r}; valid: {', '.join(RHO_KINDS)}")
