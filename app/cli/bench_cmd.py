"""Handler of ``mien bench``."""

from __future__ import annotations

import json


def _print_section(name: str, figures: dict, indent: str = "  ") -> None:
    print(name)
    for key, value in figures.items():
        if isinstance(value, dict):
            _print_section(f"{indent}{key}", value, indent + "  ")
        elif isinstance(value, float):
            print(f"{indent}{key}: {value:.4g}")
        else:
            print(f"{indent}{key}: {value}")


def bench(args) -> int:
    from app.atomic import write_text
    from app.bench import SECTIONS, machine, run_section
    from app.outputs import check_outputs

    names = args.sections or list(SECTIONS)
    unknown = [n for n in names if n not in SECTIONS]
    if unknown:
        raise ValueError(f"unknown benchmark section {unknown[0]!r} (known: {', '.join(SECTIONS)})")
    check_outputs({"--json": args.json_out})           # before minutes of measuring
    results = {"machine": machine()}
    _print_section("machine", results["machine"])
    for name in names:
        results[name] = run_section(name, quick=args.quick)
        _print_section(name, results[name])
    if args.json_out:
        write_text(args.json_out, json.dumps(results, indent=1) + "\n")
        print(f"wrote {args.json_out}")
    return 0
