"""`auv-npc kernels build|status`: the controller's kernels compiled ahead of time, for a lean vehicle."""

from __future__ import annotations

import argparse
import sys
from typing import Any


def add_parser(sub: Any) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "kernels",
        help="compile the controller's kernels ahead of time (the service then loads no numba: ~100 MB less)",
        description="`build` compiles the controller's and estimator's kernels once, on this machine, into "
        "one extension that loads with numpy alone; `auv-npc serve` (and everything else that flies the "
        "controller) then uses it while the sources it was built from are unchanged, and numba's JIT "
        "otherwise. Needs a C compiler. Builds live in $AUV_NPC_KERNELS_DIR, else "
        "$XDG_CACHE_HOME/auv-npc/kernels (~/.cache/auv-npc/kernels). Same floats, bit for bit.",
    )
    actions = p.add_subparsers(dest="action", required=True, metavar="ACTION")
    actions.add_parser("build", help="compile them now (~30 s), unless already built for these sources")
    actions.add_parser("status", help="say which the service would use: a build (where) or numba's JIT")
    p.set_defaults(handler=run)
    return p


def run(args: argparse.Namespace) -> int:
    from auv_npc.service.aot.compiled import ahead_of_time, built_path, kernels_dir, sources_key

    if args.action == "build":
        from auv_npc.service.aot.build import build

        build(kernels_dir(), lambda line: print(f"kernels: {line}", flush=True))
        return 0
    path = built_path(kernels_dir(), sources_key())
    if ahead_of_time() is not None:
        print(f"kernels: built ahead of time, {path}")
        return 0
    print(f"kernels: numba's JIT (no build at {path}; `auv-npc kernels build` makes one)", file=sys.stdout)
    return 0
