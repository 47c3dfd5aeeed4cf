#!/usr/bin/env python3
"""Runs a cross build's ctest tests under qemu-user, whatever form their command takes.

CMake prepends CMAKE_CROSSCOMPILING_EMULATOR only when add_test's COMMAND names a target; tests
written as COMMAND $<TARGET_FILE:x> or as a host script taking a target binary as an argument would
otherwise try to execute an ARM binary on the host. From `ctest --show-only=json-v1`:
  - command already starts with the emulator            -> run as is
  - command[0] is a target ELF                          -> run under qemu
  - a host script with target ELFs among its arguments  -> those arguments become qemu wrappers
                                                          (same basename, in --wrapdir)
  - anything else (host-only, e.g. the host install test) -> skipped, listed
WORKING_DIRECTORY, ENVIRONMENT, WILL_FAIL and TIMEOUT are honoured. Exit 1 on any failure.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys

MACHINES = {183: 'AArch64', 40: 'ARM'}


def elf_machine(path):
    try:
        with open(path, 'rb') as fh:
            head = fh.read(20)
    except OSError:
        return None
    if len(head) < 20 or head[:4] != b'\x7fELF':
        return None
    return int.from_bytes(head[18:20], 'little')


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--build', required=True)
    ap.add_argument('--qemu', required=True)
    ap.add_argument('--sysroot', required=True, help='qemu -L (the target ld.so and libc)')
    ap.add_argument('--libdirs', default='', help='guest LD_LIBRARY_PATH')
    ap.add_argument('--wrapdir', required=True)
    ap.add_argument('--skip', action='append', default=[], help='test names replaced elsewhere')
    ap.add_argument('-j', type=int, default=os.cpu_count() or 1)
    a = ap.parse_args()

    info = json.loads(subprocess.run(['ctest', '--test-dir', a.build, '--show-only=json-v1'],
                                     check=True, capture_output=True, text=True).stdout)
    qemu_prefix = [a.qemu, '-L', a.sysroot] + (['-E', f'LD_LIBRARY_PATH={a.libdirs}'] if a.libdirs else [])
    os.makedirs(a.wrapdir, exist_ok=True)

    def wrapper(binary):
        w = os.path.join(a.wrapdir, os.path.basename(binary))
        with open(w, 'w', encoding='utf-8') as fh:
            fh.write('#!/bin/sh\nexec ' + ' '.join(f"'{p}'" for p in qemu_prefix) + f" '{binary}' \"$@\"\n")
        os.chmod(w, 0o755)
        return w

    jobs, skipped = [], []
    for t in info.get('tests', []):
        name, cmd = t['name'], t.get('command') or []
        props = {p['name']: p['value'] for p in t.get('properties', [])}
        if name in a.skip or not cmd:
            skipped.append((name, 'replaced by a cross variant' if name in a.skip else 'no command'))
            continue
        if 'vcan' in (props.get('LABELS') or []):
            skipped.append((name, 'needs a private vcan bus: tools/coverage.sh runs it in the VM'))
            continue
        if os.path.basename(cmd[0]) == os.path.basename(a.qemu):
            run = cmd
        elif elf_machine(cmd[0]) in MACHINES:
            run = qemu_prefix + cmd
        elif any(elf_machine(c) in MACHINES for c in cmd[1:]):
            run = [cmd[0]] + [wrapper(c) if elf_machine(c) in MACHINES else c for c in cmd[1:]]
        else:
            skipped.append((name, 'host-only command'))
            continue
        jobs.append((name, run, props))

    def execute(job):
        name, run, props = job
        env = dict(os.environ)
        for kv in props.get('ENVIRONMENT', []):
            k, _, v = kv.partition('=')
            env[k] = v
        try:
            p = subprocess.run(run, cwd=props.get('WORKING_DIRECTORY', a.build), env=env,
                               capture_output=True, text=True, timeout=float(props.get('TIMEOUT', 300)))
            skip_rc = props.get('SKIP_RETURN_CODE')
            if skip_rc is not None and p.returncode == int(skip_rc):
                return name, True, ''
            ok = (p.returncode == 0) != bool(props.get('WILL_FAIL', False))
            return name, ok, p.stdout[-3000:] + p.stderr[-3000:]
        except subprocess.TimeoutExpired:
            return name, False, 'timeout'

    failed = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.j) as ex:
        for name, ok, out in ex.map(execute, jobs):
            print(f'  {"pass" if ok else "FAIL"}  {name}')
            if not ok:
                failed.append(name)
                print(out)
    for name, why in skipped:
        print(f'  skip  {name} ({why})')
    print(f'{len(jobs) - len(failed)}/{len(jobs)} tests passed under {os.path.basename(a.qemu)}'
          f', {len(skipped)} skipped')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
