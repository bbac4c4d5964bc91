"""Per-topic difference of two recordings of the same inputs (the comparison of ``lauv rerun``):
pure, no rclpy.

A recording's topic is given as ``{stamp_ns: values}``: one float vector per message, keyed by
its stamp (header stamp, or the period's stamp for a headerless command). Messages are paired
by stamp; for each topic :func:`topic_diff` reports how many paired and unpaired messages
there are, the largest absolute difference ``max_abs = max_i,j |a_ij - b_ij|`` and the RMS
difference ``rms = sqrt(mean_i,j (a_ij - b_ij)^2)`` over every paired message i and field j,
per field too, and whether every paired vector is bit-identical (NaN equal to NaN).
"""
from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np


def topic_diff(a: Mapping[int, Sequence[float]], b: Mapping[int, Sequence[float]],
               fields: Sequence[str] | None = None, wrap: Sequence[int] = ()) -> dict:
    """The difference of one topic between recording ``a`` and ``b`` (module doc). ``wrap``:
    indices of angle fields (rad), differenced as the smallest signed angle."""
    keys = sorted(set(a) & set(b))
    out = {"paired": len(keys), "only_first": len(set(a) - set(b)), "only_second": len(set(b) - set(a)),
           "max_abs": None, "rms": None, "bit_identical": None, "fields": {}}
    if not keys:
        return out
    A = np.array([np.asarray(a[k], dtype=float) for k in keys])
    B = np.array([np.asarray(b[k], dtype=float) for k in keys])
    if A.shape != B.shape:
        raise ValueError(f"field counts differ: {A.shape[1:]} vs {B.shape[1:]}")
    out["bit_identical"] = bool(np.array_equal(A.view(np.uint64), B.view(np.uint64)))
    D = A - B
    for j in wrap:
        D[:, j] = (D[:, j] + math.pi) % (2 * math.pi) - math.pi
    D[np.isnan(A) & np.isnan(B)] = 0.0
    out["max_abs"] = float(np.max(np.abs(D)))
    out["rms"] = float(np.sqrt(np.mean(D ** 2)))
    names = list(fields) if fields is not None else [str(j) for j in range(D.shape[1])]
    out["fields"] = {n: {"max_abs": float(np.max(np.abs(D[:, j]))), "rms": float(np.sqrt(np.mean(D[:, j] ** 2)))}
                     for j, n in enumerate(names)}
    return out


def format_diff(report: Mapping[str, dict]) -> str:
    """One line per topic: paired/unpaired counts, max and RMS difference, identical or not."""
    rows = [f"{'topic':28s} {'paired':>7s} {'only 1st':>8s} {'only 2nd':>8s} {'max |diff|':>12s} {'RMS diff':>12s}  same bits"]
    for topic, d in report.items():
        mx = "-" if d["max_abs"] is None else f"{d['max_abs']:.3e}"
        rms = "-" if d["rms"] is None else f"{d['rms']:.3e}"
        same = {True: "yes", False: "no", None: "-"}[d["bit_identical"]]
        rows.append(f"{topic:28s} {d['paired']:7d} {d['only_first']:8d} {d['only_second']:8d} {mx:>12s} {rms:>12s}  {same}")
    return "\n".join(rows)
