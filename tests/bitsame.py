"""``same(a, b)``: assert two results equal to the bit (arrays by dtype, shape and bytes, floats
by their hex form, NaN equal to NaN; dicts, lists, tuples and dataclasses element by element).
Test support for the fast paths' identity tests."""
from __future__ import annotations

import math
from dataclasses import fields

import numpy as np


def same(a, b, where: str = "") -> None:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        assert a.dtype == b.dtype and a.shape == b.shape, where
        assert a.tobytes() == b.tobytes(), (where, a, b)
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert a.hex() == b.hex() or (math.isnan(a) and math.isnan(b)), (where, a, b)
    elif hasattr(a, "__dataclass_fields__"):
        assert type(a) is type(b), where
        for f in fields(a):
            same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    else:
        assert a == b, (where, a, b)
