"""Per-topic difference of two recordings of the same inputs (the comparison of ``lauv rerun``):
pure, no rclpy.

A recording's topic is given as ``{stamp_ns: values}``: one float vector per message, keyed by
its stamp (header stamp, or the period's stamp for a headerless command). Messages are paired
by stamp; for each topic :func:`topic_diff` reports how many paired and unpaired messages
there are, the largest absolute difference ``max_abs = max_i,j |a_ij - b_ij|`` and the RMS
difference ``rms = sqrt(mean_i,j (a_ij - b_ij)^2)`` over every paired message i and field j,
per field too, and whether every paired vector is bit-identical (NaN equal to NaN); how many
paired messages differ in any bit (``differing``) and the stamp of the first one
(``first_differing_ns``), per field too.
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
           "max_abs": None, "rms": None, "bit_identical": None, "differing": 0,
           "first_differing_ns": None, "fields": {}}
    if not keys:
        return out
    A = np.array([np.asarray(a[k], dtype=float) for k in keys])
    B = np.array([np.asarray(b[k], dtype=float) for k in keys])
    if A.shape != B.shape:
        raise ValueError(f"field counts differ: {A.shape[1:]} vs {B.shape[1:]}")
    out["bit_identical"] = bool(np.array_equal(A.view(np.uint64), B.view(np.uint64)))
    same = A.view(np.uint64) == B.view(np.uint64)            # (messages, fields)
    same |= np.isnan(A) & np.isnan(B)

    def first(rows) -> int | None:
        idx = np.flatnonzero(rows)
        return int(keys[idx[0]]) if idx.size else None

    out["differing"] = int(np.sum(~same.all(axis=1)))
    out["first_differing_ns"] = first(~same.all(axis=1))
    D = A - B
    for j in wrap:   # only beyond +-pi: wrapping a tiny difference would round it to 0
        far = np.abs(D[:, j]) > math.pi
        D[far, j] = (D[far, j] + math.pi) % (2 * math.pi) - math.pi
    D[np.isnan(A) & np.isnan(B)] = 0.0
    out["max_abs"] = float(np.max(np.abs(D)))
    out["rms"] = float(np.sqrt(np.mean(D ** 2)))
    names = list(fields) if fields is not None else [str(j) for j in range(D.shape[1])]
    out["fields"] = {n: {"max_abs": float(np.max(np.abs(D[:, j]))), "rms": float(np.sqrt(np.mean(D[:, j] ** 2))),
                         "differing": int(np.sum(~same[:, j])), "first_differing_ns": first(~same[:, j])}
                     for j, n in enumerate(names)}
    return out


def _first_s(ns) -> str:
    return "-" if ns is None else f"{ns / 1e9:.3f}"


def format_diff(report: Mapping[str, dict]) -> str:
    """One line per topic: paired/unpaired counts, max and RMS difference, messages that differ,
    the first differing stamp (s), identical or not."""
    rows = [f"{'topic':28s} {'paired':>7s} {'only 1st':>8s} {'only 2nd':>8s} {'max |diff|':>12s} "
            f"{'RMS diff':>12s} {'differ':>7s} {'first (s)':>9s}  same bits"]
    for topic, d in report.items():
        mx = "-" if d["max_abs"] is None else f"{d['max_abs']:.3e}"
        rms = "-" if d["rms"] is None else f"{d['rms']:.3e}"
        same = {True: "yes", False: "no", None: "-"}[d["bit_identical"]]
        rows.append(f"{topic:28s} {d['paired']:7d} {d['only_first']:8d} {d['only_second']:8d} {mx:>12s} "
                    f"{rms:>12s} {d.get('differing', 0):7d} {_first_s(d.get('first_differing_ns')):>9s}  {same}")
    return "\n".join(rows)


def format_field_diffs(report: Mapping[str, dict]) -> str:
    """One line per (topic, field) with a differing message: max and RMS difference, messages that
    differ, the first differing stamp (s); "" when no field differs."""
    rows = [f"  {topic + ' ' + name:40s} {f['max_abs']:12.3e} {f['rms']:12.3e} {f['differing']:7d} "
            f"{_first_s(f.get('first_differing_ns')):>9s}"
            for topic, d in report.items() for name, f in d["fields"].items() if f.get("differing")]
    if not rows:
        return ""
    return "\n".join([f"  {'field':40s} {'max |diff|':>12s} {'RMS diff':>12s} {'differ':>7s} {'first (s)':>9s}", *rows])
