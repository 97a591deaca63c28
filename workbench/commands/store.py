"""``python -m workbench store info|verify|clear``: describe, check or empty the run store.

``verify`` checks every record as a study would (its key against its file name and its case,
its checksum, its shape; histories against their checksum) and lists the damaged ones by kind
(docs/STUDIES.md, "Store and execution"). Exit status: 0 clean; 3 damaged records found (a
study recomputes them when it needs them; ``--quarantine`` moves them aside now); 2 bad input;
4 the store cannot be read or written (permissions, a full disk)."""
from __future__ import annotations

import argparse
import json

DAMAGED_STATUS = 3


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("store", help="run store: info | verify | clear", description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("action", choices=["info", "verify", "clear"],
                   help="info: runs, failed runs, claims and versions in the store; verify: check every record "
                        "(exit 3 if any is damaged); clear: remove the stored runs")
    p.add_argument("--store", default=None, help="run store folder (default results/store or $WORKBENCH_STORE)")
    p.add_argument("--json", action="store_true", help="info, verify: print one JSON object (info: with a 'units' map)")
    p.add_argument("--quarantine", action="store_true",
                   help="verify: move the damaged records to quarantine/ in the store")
    p.set_defaults(func=main)


def _kinds(counts: dict[str, int]) -> str:
    return ", ".join(f"{k} {n}" for k, n in sorted(counts.items()))


def main(args) -> int:
    from ..cli import check_folder
    from ..engine.store import FileStore

    store = FileStore(args.store)
    check_folder(store.root, "--store" if args.store else "store",
                 probe=args.action == "clear" or (args.action == "verify" and args.quarantine))
    if args.action == "clear":
        live = [c for c in store.claims() if c["live"]]
        print(f"removed {store.clear()} runs from {store.root}")
        if live:
            holders = ", ".join(sorted({f"pid {c['pid']} on {c['host']}" for c in live}))
            print(f"{len(live)} runs are being computed by running studies ({holders}): their claims are "
                  "left, and those studies go on and write these runs when they finish")
        return 0
    if args.action == "verify":
        rep = store.verify(quarantine=args.quarantine)
        n = sum(rep["damaged"].values())
        if args.json:
            print(json.dumps(rep))
        else:
            print(f"store {rep['root']}: {rep['records']} records, {rep['intact']} intact ({rep['failed']} failed "
                  f"runs), {rep['histories']} histories checked")
            if n:
                where = f"moved to {store.root / 'quarantine'}" if args.quarantine else \
                    "each is recomputed when a study needs it"
                print(f"{n} damaged: {_kinds(rep['damaged'])} ({where})")
                for f in rep["files"]:
                    print(f"  {f}")
        return DAMAGED_STATUS if n else 0
    info = store.info()
    if args.json:
        from ..outputs import units_map

        print(json.dumps({**info, "units": units_map(info, {"versions": "-"})}))
        return 0
    failed = f" ({info['failed']} failed, recomputed when next needed)" if info["failed"] else ""
    print(f"store {info['root']}: {info['runs']} runs{failed}, {info['histories']} with time histories, "
          f"{info['bytes'] / 1e6:.2f} MB")
    for v, n in sorted(info["versions"].items()):
        print(f"  {n:6d}  {v}")
    if info["damaged"]:
        print(f"{sum(info['damaged'].values())} damaged records ({_kinds(info['damaged'])}): count as missing, "
              "recomputed when a study needs them; `store verify` lists them")
    if info["claims"]:
        holders = f" by {', '.join(info['claim_holders'])}" if info["claim_holders"] else ""
        print(f"claims: {info['claims_live']} runs being computed{holders}; {info['claims_stale']} stale "
              "(dead or silent holder: taken over by the next study)")
    return 0
