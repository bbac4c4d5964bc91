#!/usr/bin/env python3
"""Print the disturbance-margin table of docs/results.md: for each law and axis, the largest
constant moment held, against the saturating one (lauv_control.core.authority)."""
from __future__ import annotations

import sys

from lauv_control.core.authority import disturbance_margin
from lauv_control.core.laws import law_names


def main() -> int:
    print("| axis | saturating moment (N m) | " + " | ".join(f"{law} held (N m, fraction)" for law in law_names()) + " |")
    print("|---|---:|" + "---:|" * len(law_names()))
    for axis in ("heading", "pitch"):
        rows = [disturbance_margin(law, axis) for law in law_names()]
        cells = " | ".join(f"{r['held_moment_n_m']:.2f} ({r['held_fraction']:.2f})" for r in rows)
        print(f"| {axis} | {rows[0]['saturating_moment_n_m']:.2f} | {cells} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
