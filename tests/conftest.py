"""Test configuration: one BLAS thread (set before numpy is imported; see mbs_wing/__init__.py)."""
import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")


def apply_overrides(raw, changes):
    """A TOML document `raw` (dict) with dotted-path overrides applied in place and returned:
    changes {"members.tail.rigid": False, "loads.tip": None, ...}; a path component of digits
    indexes a list, the value None removes the key."""
    for path, value in changes.items():
        node = raw
        *head, key = path.split(".")
        for k in head:
            node = node[int(k)] if k.isdigit() else node[k]
        if value is None:
            del node[key]
        else:
            node[key] = value
    return raw
