"""`attractor dmp-fit`: the DMP baseline (shared.ds.dmp) from the same demonstrations CSV
that `attractor fit` reads, as a DMP file `attractor controller --policy dmp` drives with."""

from __future__ import annotations

import argparse

from shared.cli.parser import Help, given
from shared.cli.paths import UsageError, check_files
from shared.cli.values import integer, number

DMP = "shared.ds.dmp:DMP"  # the owner of the DMP's parameters' defaults


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "dmp-fit", help="fit the DMP baseline to demonstrations (CSV), for --policy dmp"
    )
    p.add_argument("demos", help="CSV with header demo,t,x1,...,xd (as for attractor fit)")
    p.add_argument("--out", required=True, help="DMP file to write (JSON)")
    p.add_argument(
        "--demo",
        type=integer(ge=0),
        help=Help(
            "the demo id (CSV column `demo`) to learn from, as in the paper's comparison",
            "the first in the file",
        ),
    )
    p.add_argument(
        "--pooled", action="store_true", help="pool every demonstration into one DMP (Sec. V-G4)"
    )
    p.add_argument(
        "--n-basis", type=integer(ge=2), help=Help("basis functions", owner=f"{DMP}.n_basis")
    )
    p.add_argument(
        "--stiffness",
        type=number(gt=0),
        help=Help("K; D = 2 sqrt(K)", owner=f"{DMP}.stiffness"),
    )
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from shared.ds import load_demos
    from shared.ds.dmp import fit_dmp

    check_files({"DEMOS": args.demos}, {"--out": args.out})
    if args.pooled and args.demo is not None:
        raise UsageError("give --demo ID or --pooled, not both")
    demos = load_demos(args.demos)
    labels = [d.label for d in demos]
    if args.pooled:
        index = None
    elif args.demo is None:
        index = 0
    elif args.demo in labels:
        index = labels.index(args.demo)
    else:
        raise UsageError(f"--demo {args.demo}: the file has demos {', '.join(map(str, labels))}")
    dmp = fit_dmp(demos, index, **given(n_basis=args.n_basis, stiffness=args.stiffness))
    source = "all demonstrations pooled" if index is None else f"demo {labels[index]}"
    print(
        f"DMP from {source}: {dmp.n_dims_}-D, {dmp.n_basis} basis functions, tau"
        f" {dmp.tau_:.2f} s, forcing-term fit RMS {dmp.fit_error_:.3g}"
    )
    dmp.save(args.out)  # atomically
    print(f"wrote {args.out}")
    return 0
