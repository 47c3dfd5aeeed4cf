#!/usr/bin/env python3
"""scan_cost_report.py DIR: per-scan instruction counts from the callgrind dumps of crane-scan-cost.

Every dump of DIR (cg.out.N) holds one crane_program_step, labelled "scan PHASE" or
"scan PHASE+entry" (the scan that solved the next phase's plan). Prints a Markdown table: scans,
mean and max instructions (Ir) per label.
"""
import glob
import os
import re
import sys

TRIGGER = re.compile(r'^desc: Trigger: Client Request: (scan \S+)$', re.M)
SUMMARY = re.compile(r'^summary: (\d+)$', re.M)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    stats = {}
    for path in glob.glob(os.path.join(sys.argv[1], 'cg.out.*')):
        with open(path, encoding='utf-8', errors='replace') as fh:
            text = fh.read()
        t = TRIGGER.search(text)
        s = SUMMARY.search(text)
        if t and s:
            stats.setdefault(t.group(1)[5:], []).append(int(s.group(1)))
    if not stats:
        print(f'no labelled dumps in {sys.argv[1]}', file=sys.stderr)
        return 1
    print('| scan in phase | scans | mean Ir | max Ir |')
    print('|---|---:|---:|---:|')
    for label in sorted(stats, key=lambda k: (k.endswith('+entry'), k)):
        v = stats[label]
        print(f'| {label} | {len(v)} | {sum(v) / len(v):,.0f} | {max(v):,} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
