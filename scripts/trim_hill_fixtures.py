#!/usr/bin/env python3
"""Copy OpenSim 4.6's dynamic Thelen2003 runs from ../shared/data into fixtures/hill/, trimmed.

Standard library only. Keeps the comment line, the header and every 5th sample (5 ms apart) of
dynamic_thelen2003_{sol,vaslat,tibant,gasmed}.csv, every kept number exactly as OpenSim wrote
it. Run from the repository root:

    python3 scripts/trim_hill_fixtures.py ../shared/data

It is the record of how fixtures/hill/ was made; nothing in the build runs it.
"""
import sys
from pathlib import Path

STEP = 5


def main(shared: Path):
    out = Path(__file__).resolve().parent.parent / "fixtures/hill"
    out.mkdir(parents=True, exist_ok=True)
    for mtu in ["sol", "vaslat", "tibant", "gasmed"]:
        name = f"dynamic_thelen2003_{mtu}.csv"
        lines = (shared / "opensim-reference" / name).read_text().splitlines()
        comments = [l for l in lines if l.startswith("#")]
        rows = [l for l in lines if not l.startswith("#")]
        header, data = rows[0], rows[1:]
        kept = comments + [header] + data[::STEP]
        (out / name).write_text("\n".join(kept) + "\n")
        print(name, len(data), "->", len(data[::STEP]), "rows")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/data"))
