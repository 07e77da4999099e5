"""Time `motionforms catalog build --check` (the whole derivation, symbolic confirmation included).

    python bench/catalog_build.py [--repeat N]

Prints one JSON line per run: wall time, workers, cases, forms, and whether the shipped catalog
matched the re-derivation.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import time

from motionforms.catalog.build import check


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        data, problems = check(workers=args.workers)
        wall = time.perf_counter() - t0
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(
            json.dumps(
                {
                    "wall_s": round(wall, 1),
                    "workers": args.workers or os.cpu_count(),
                    "cases": len(data.cases),
                    "forms": len(data.forms),
                    "matches": not problems,
                    "max_rss_main_mib": round(rss),
                    "machine": f"{platform.machine()}, {os.cpu_count()} cores",
                    "python": platform.python_version(),
                }
            )
        )


if __name__ == "__main__":
    main()
