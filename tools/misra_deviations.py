#!/usr/bin/env python3
"""The project's MISRA deviations: one notation inline, one list in docs/MISRA.md.

    python3 tools/misra_deviations.py          # rewrite the generated table in docs/MISRA.md
    python3 tools/misra_deviations.py --check  # fail if the table is stale or a marker is malformed

The one notation is cppcheck's own inline suppression, so the checker reads it and a reviewer greps it:

    /* cppcheck-suppress misra-c2012-X.Y ; reason */

on the line before the code it concerns (or at its end). The inline reason is the single source: the
table in docs/MISRA.md between the BEGIN/END markers is generated from it (rule, file, count, the
reasons), and the project-wide disapplied rules are the `--suppress=misra-c2012-*` options of
tools/static_checks.sh, listed in the hand-written table above it. Any other way of writing a
deviation (a free-text "MISRA 11.3 deviation:" comment, a suppression without a reason) fails the
check, so the list cannot drift from the code.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "MISRA.md"
PARTS = ("lib", "can", "runtime")
BEGIN = "<!-- BEGIN misra_deviations.py: generated from the inline markers, do not edit -->"
END = "<!-- END misra_deviations.py -->"
MARK = re.compile(r"cppcheck-suppress\s+(misra-c2012-(\d+\.\d+))\s*(;\s*(.*?))?\s*(\*/|$)")
FREE_TEXT = re.compile(r"MISRA(?: C)?(?::2012)?\s+(?:rule\s+)?\d+\.\d+(?:/\d+\.\d+)*\s+deviation", re.IGNORECASE)


def sources() -> list[Path]:
    files: list[Path] = []
    for part in PARTS:
        for ext in ("*.c", "*.h"):
            files.extend(p for p in (ROOT / part).rglob(ext) if "fuzz" not in p.parts and "tools" not in p.parts)
    return sorted(files)


def collect() -> tuple[dict[tuple[str, str], list[str]], list[str]]:
    """(rule, file) -> reasons; and the list of malformed markers."""
    found: dict[tuple[str, str], list[str]] = {}
    errors: list[str] = []
    for path in sources():
        rel = path.relative_to(ROOT).as_posix()
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if FREE_TEXT.search(line):
                errors.append(f"{rel}:{n}: free-text deviation; write /* cppcheck-suppress misra-c2012-X.Y ; reason */")
            for m in MARK.finditer(line):
                reason = (m.group(4) or "").strip()
                if len(reason) < 12:
                    errors.append(f"{rel}:{n}: {m.group(1)} without a reason (`; reason` after the rule)")
                    continue
                found.setdefault((m.group(2), rel), []).append(reason)
    return found, errors


def rule_key(rule: str) -> tuple[int, int]:
    a, b = rule.split(".")
    return int(a), int(b)


def table(found: dict[tuple[str, str], list[str]]) -> str:
    rows = ["| rule | file | places | reason |", "| --- | --- | --- | --- |"]
    for (rule, rel) in sorted(found, key=lambda k: (rule_key(k[0]), k[1])):
        reasons = found[(rule, rel)]
        uniq = list(dict.fromkeys(reasons))
        rows.append(f"| {rule} | `{rel}` | {len(reasons)} | {'; '.join(r.replace('|', '/') for r in uniq)} |")
    return "\n".join(rows)


def main() -> int:
    check = "--check" in sys.argv[1:]
    found, errors = collect()
    text = DOC.read_text()
    if BEGIN not in text or END not in text:
        errors.append(f"{DOC.relative_to(ROOT)}: the generated-table markers are missing")
        new = text
    else:
        head, rest = text.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        new = f"{head}{BEGIN}\n{table(found)}\n{END}{tail}"
    for e in errors:
        print(f"misra_deviations: {e}", file=sys.stderr)
    if errors:
        return 1
    if check:
        if new != text:
            print("misra_deviations: docs/MISRA.md's deviation table is stale: run python3 tools/misra_deviations.py",
                  file=sys.stderr)
            return 1
        print(f"misra_deviations: {sum(len(v) for v in found.values())} inline deviations, "
              f"{len(found)} (rule, file) pairs, all with a reason and listed in docs/MISRA.md")
        return 0
    DOC.write_text(new)
    print(f"misra_deviations: wrote {len(found)} rows to docs/MISRA.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
