"""Print one of the README's two commands: `main` or `test` (the line after its marker's fence)."""

import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def command(which: str) -> str:
    text = README.read_text(encoding="utf-8")
    match = re.search(rf"<!-- {which}-command -->\s*```(?:bash|sh)?\n(.+?)\n```", text, re.S)
    if match is None:
        raise SystemExit(f"README.md has no block after <!-- {which}-command -->")
    return match.group(1).strip()


if __name__ == "__main__":
    print(command(sys.argv[1]))
