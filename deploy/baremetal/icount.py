#!/usr/bin/env python3
"""Instructions executed by one trajectory solve and one scan-cycle tick on the bare-metal builds.

    deploy/baremetal/icount.py --lib NAME:LIBRARY:FLAGS ... [--qemu qemu-arm-static]

Each --lib is one bare-metal build of lib/ (tools/check_baremetal.sh makes them): a name, its
static library and the compiler flags of its target (CPU, FPU, float ABI, real type). The harness
deploy/baremetal/icount_main.c is linked against it with the same flags and newlib-nano, run under
qemu's Linux user mode single-stepped (-singlestep: one instruction per translation block, -d
nochain,exec: one trace line per executed block), and the trace lines between the harness' marks
are counted - the harness' own instructions (icount_mark, the call set-up) excluded. qemu-arm's
user mode cannot start an M-profile CPU (its 7.2 aborts in the guest page set-up), so the code runs
on `-cpu max`, whose Thumb-2 and VFP instruction set contains the Cortex-M4's and M7's: the
instruction stream executed is the target's (the same binary), cycle counts are not modelled.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TRACE = re.compile(r'^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (\S+)')
HARNESS = {'_start', 'one_machine', 'icount_mark', 'sys_exit'}
PHASES = [('bridge', 'solve', 10), ('bridge', 'tick', 11), ('harbour', 'solve', 20), ('harbour', 'tick', 21)]


def count(idx, name, flags, lib, qemu, work):
    exe = os.path.join(work, f'icount_{idx}.elf')
    cmd = (['arm-none-eabi-gcc', '-std=c11', '-O2', '-fno-math-errno'] + flags.split() +
           ['-I', os.path.join(ROOT, 'lib', 'include'), '--specs=nano.specs', '-nostartfiles', '-static',
            os.path.join(HERE, 'icount_main.c'), lib, '-lm', '-o', exe])
    subprocess.run(cmd, check=True)
    nm = subprocess.run(['arm-none-eabi-nm', exe], check=True, capture_output=True, text=True).stdout
    mark = next(int(ln.split()[0], 16) for ln in nm.splitlines() if ln.endswith(' icount_mark'))
    log = os.path.join(work, f'trace_{idx}.log')
    run = subprocess.run([qemu, '-cpu', 'max', '-singlestep', '-d', 'nochain,exec', '-D', log, exe])
    if run.returncode != 0:
        sys.exit(f'icount: {name}: the harness failed (exit {run.returncode})')
    counts, phase, n_marks = {}, None, 0
    with open(log, encoding='utf-8', errors='replace') as fh:
        for line in fh:
            m = TRACE.match(line)
            if not m:
                continue
            pc, fn = int(m.group(1), 16), m.group(2)
            if (pc & ~1) == (mark & ~1):
                # marks come as 10, 11, 12, 20, 21, 22: each opens the phase it names
                mid = [10, 11, 12, 20, 21, 22][n_marks]
                n_marks += 1
                phase = next((p for p in PHASES if p[2] == mid), None)
                continue
            if phase is not None and fn not in HARNESS:
                counts[phase[:2]] = counts.get(phase[:2], 0) + 1
    os.remove(log)
    if n_marks != 6:
        sys.exit(f'icount: {name}: {n_marks} marks in the trace, expected 6')
    return counts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--lib', action='append', required=True, help='NAME:LIBRARY:FLAGS')
    ap.add_argument('--qemu', default='qemu-arm-static')
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix='crane-icount-') as work:
        for idx, spec in enumerate(a.lib):
            name, lib, flags = spec.split(':', 2)
            rows.append((name, count(idx, name, flags, lib, a.qemu, work)))
    print('| build | bridge solve | bridge tick | harbour solve | harbour tick |')
    print('|---|---:|---:|---:|---:|')
    for name, c in rows:
        print(f'| {name} | ' + ' | '.join(str(c.get(p[:2], 0)) for p in PHASES) + ' |')
    if len(rows) >= 2:
        base = rows[0][1]
        for name, c in rows[1:]:
            print(f'\n{name} / {rows[0][0]}: ' + ', '.join(
                f'{p[0]} {p[1]} {c.get(p[:2], 0) / max(base.get(p[:2], 1), 1):.1f}x' for p in PHASES))
    return 0


if __name__ == '__main__':
    sys.exit(main())
