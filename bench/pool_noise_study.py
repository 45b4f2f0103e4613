"""Pool replicates of `rendezvous noise-study` (same noises, independent seeds) into one table.

Each input cell carries its mean, standard error and count of per-surfacing minima; from those the pooled mean and
standard error are exact (the sum and the sum of squares of each replicate's minima are recovered). Ratios and
their standard errors are then formed as the study itself does (relative to acoustic-only at the lowest noise).

    python bench/pool_noise_study.py A.json B.json [...] [--out pooled.json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from rendezvous.commands.noise_study import add_relative, table


def pool_cells(cells: list[dict[str, Any]]) -> dict[str, Any]:
    """One cell from replicates of it: counts add, mean and standard error from the recovered sums."""
    n = sum(int(c["surfacings"]) for c in cells)
    total = sumsq = 0.0
    for c in cells:
        k, m, se = int(c["surfacings"]), c["mean_min_error_m"], c["sem_m"]
        if k == 0:
            continue
        if m is None or (k >= 2 and se is None):
            raise ValueError(f"cell {c['vhf']}/{c['noise_deg']} has surfacings but no mean or standard error")
        var = k * se * se if k >= 2 else 0.0  # the sample variance: se = sd / sqrt(k)
        total += k * m
        sumsq += (k - 1) * var + k * m * m
    mean = total / n if n else None
    sem = math.sqrt(max(sumsq - n * mean * mean, 0.0) / (n - 1) / n) if n >= 2 and mean is not None else None
    return {
        "vhf": cells[0]["vhf"],
        "noise_deg": cells[0]["noise_deg"],
        "mean_min_error_m": mean,
        "sem_m": sem,
        "surfacings": n,
        "surfacings_without_estimate": sum(int(c["surfacings_without_estimate"]) for c in cells),
    }


def pool(studies: list[dict[str, Any]]) -> dict[str, Any]:
    """The pooled result of studies run with the same noises (their seeds should differ)."""
    noises = studies[0]["config"]["noises_deg"]
    for s in studies[1:]:
        if s["config"]["noises_deg"] != noises:
            raise ValueError("the studies were run at different noise levels")
    seeds = [s["config"]["seed"] for s in studies]
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"two studies share a seed ({seeds}): they are the same runs, not replicates")
    keys = [(c["vhf"], c["noise_deg"]) for c in studies[0]["cells"]]
    if any(sorted(keys) != sorted((c["vhf"], c["noise_deg"]) for c in s["cells"]) for s in studies[1:]):
        raise ValueError("the studies do not have the same cells (acoustic only / + VHF at each noise)")
    cells = [pool_cells([c for s in studies for c in s["cells"] if (c["vhf"], c["noise_deg"]) == key]) for key in keys]
    result = add_relative(cells, noises)
    return {
        "config": {"pooled": [s["config"] for s in studies], "noises_deg": noises},
        **result,
        "table": table(result, noises),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("studies", nargs="+", type=Path, help="noise-study output JSON files")
    ap.add_argument("--out", type=Path, default=None, help="write the pooled result here")
    args = ap.parse_args(argv)
    try:
        pooled = pool([json.loads(p.read_text()) for p in args.studies])
        if args.out is not None:
            args.out.write_text(json.dumps(pooled, indent=1))
    except (OSError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyError as err:
        print(f"error: not a noise-study output (no {err} field)", file=sys.stderr)
        return 2
    print(pooled["table"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
