"""``python -m hybridmap.corpus write`` rewrites v1.json from the catalogue;
``python -m hybridmap.corpus check`` rebuilds every world and compares it with v1.json."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..io import atomic_write
from .build import describe
from .catalogue import VERSION, entries


def main(argv: list[str]) -> int:
    if argv not in (["write"], ["check"]):
        print("usage: python -m hybridmap.corpus write|check", file=sys.stderr)
        return 2
    described = [describe(e) for e in entries()]
    path = Path(__file__).with_name(f"v{VERSION}.json")
    if argv == ["write"]:
        with atomic_write(path, "w") as f:
            json.dump({"version": VERSION, "worlds": described}, f, indent=1)
            f.write("\n")
        print(f"{len(described)} worlds -> {path}")
        return 0
    kept = json.loads(path.read_text())["worlds"]
    bad = [d["name"] for d, k in zip(described, kept) if d != k]
    if len(kept) != len(described):
        bad.append(f"count {len(kept)} != {len(described)}")
    print("corpus matches v1.json" if not bad else f"differ: {bad}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
