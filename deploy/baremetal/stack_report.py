#!/usr/bin/env python3
"""Worst-case stack of every public lib/ function in the bare-metal image, including callees.

Method (docs/DEPLOYMENT.md, "Worst-case stack"):
  1. lib/ and the image are compiled with -fstack-usage -fcallgraph-info=su: every function's own
     frame (static/dynamic qualifier) and its direct calls, per translation unit (.ci, VCG format).
  2. Functions without a .ci node - newlib's libm/libc, prebuilt without -fstack-usage - are
     measured from the linked image's disassembly: the sum of every stack-pointer decrement in the
     function body (push/stmdb/vpush/vstmdb, sub sp), a conservative bound; their calls are the bl/b
     (tail call) targets. The same disassembly measure is run on every lib/ function too and must
     agree with GCC's .su numbers, which validates it.
  3. Worst case of f = frame(f) + max over callees of worst case (callee); a cycle (recursion), a
     dynamic frame or an indirect call is an error, since no static bound would exist - except
     through a closed set of targets named with --indirect-targets (the runtime's machine
     descriptors: every function a descriptor points to), where an indirect call is bounded by
     the deepest of them.
Prints a Markdown table; exit status 1 on any error, or when --stack-size is smaller than the
deepest public function plus the exception frame reserve.
"""
import argparse
import glob
import os
import re
import subprocess
import sys

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
FRAME = re.compile(r'\\n(\d+) bytes \(([a-z, ]+)\)')
FUNC_HDR = re.compile(r'^([0-9a-f]+) <([^>]+)>:$')
REGLIST = re.compile(r'\{([^}]*)\}')
# exception entry on Cortex-M with the FPU in use: 8 core + 18 FP words (lazy stacking reserves it)
EXC_FRAME = 104


def reg_count(regs):
    n = 0
    for part in regs.split(','):
        part = part.strip()
        if '-' in part:
            a, b = part.split('-')
            n += int(b.strip()[1:]) - int(a.strip()[1:]) + 1
        elif part:
            n += 1
    return n


def parse_ci(paths):
    frames, quals, calls = {}, {}, {}
    for path in paths:
        with open(path, encoding='utf-8') as fh:
            text = fh.read()
        for title, label in NODE.findall(text):
            m = FRAME.search(label)
            if m:
                name = title.split(':')[-1] if ':' in title else title
                frames[name] = int(m.group(1))
                quals[name] = m.group(2)
                calls.setdefault(name, set())
        for src, dst in EDGE.findall(text):
            s = src.split(':')[-1] if ':' in src else src
            d = dst.split(':')[-1] if ':' in dst else dst
            calls.setdefault(s, set()).add(d)
    return frames, quals, calls


def parse_disassembly(elf, objdump):
    out = subprocess.run([objdump, '-d', '--no-show-raw-insn', elf], check=True,
                         capture_output=True, text=True).stdout
    frames, calls, indirect = {}, {}, set()
    cur = None
    for line in out.splitlines():
        m = FUNC_HDR.match(line.strip())
        if m:
            cur = m.group(2)
            frames.setdefault(cur, 0)
            calls.setdefault(cur, set())
            continue
        if cur is None or '\t' not in line:
            continue
        parts = line.split('\t')
        if len(parts) < 2:
            continue
        op = parts[1].strip().split('.')[0]
        args = parts[2] if len(parts) > 2 else ''
        if op in ('push', 'stmdb', 'vpush', 'vstmdb', 'stmfd'):
            if op.startswith('stm') and not args.startswith('sp!'):
                continue
            if op == 'vstmdb' and not args.startswith('sp!'):
                continue
            rl = REGLIST.search(args)
            if rl:
                width = 8 if ('d' in rl.group(1) and op.startswith('v')) else 4
                frames[cur] += width * reg_count(rl.group(1))
        elif op in ('sub', 'subw') and re.match(r'\s*sp,\s*(sp,\s*)?#', args):
            frames[cur] += int(re.search(r'#(\d+)', args).group(1))
        elif op in ('sub',) and re.match(r'\s*sp,\s*sp,\s*r', args):
            indirect.add(cur + ' (dynamic sp)')
        elif op == 'str' and re.match(r'\s*\w+,\s*\[sp,\s*#-(\d+)\]!', args):
            frames[cur] += int(re.search(r'#-(\d+)', args).group(1))
        if op in ('bl', 'b', 'blx') or parts[1].strip() in ('b.w',):
            t = re.search(r'<([^>+]+)>', args)
            if t and t.group(1) != cur:
                if op == 'blx' and not t:
                    indirect.add(cur)
                calls[cur].add(t.group(1))
            elif op == 'blx' and not t:
                indirect.add(cur)
    return frames, calls, indirect


def public_functions(include_dir, header_dir='craneopt', only=()):
    names = []
    for h in sorted(glob.glob(os.path.join(include_dir, header_dir, '*.h'))):
        if only and os.path.basename(h) not in only:
            continue
        with open(h, encoding='utf-8') as fh:
            text = fh.read()
        for m in re.finditer(r'^[a-z_ ]*?[a-z_]+\s*\*?\s*(crane_\w+)\(', text, re.M):
            if m.group(1) not in names:
                names.append((m.group(1), os.path.basename(h)))
    seen, out = set(), []
    for n, h in names:
        if n not in seen:
            seen.add(n)
            out.append((n, h))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--build', required=True, action='append',
                    help='directory with the .ci/.su files of the image (repeatable: only these are read)')
    ap.add_argument('--elf', required=True)
    ap.add_argument('--include', required=True)
    ap.add_argument('--objdump', default='arm-none-eabi-objdump')
    ap.add_argument('--stack-size', type=int, default=0)
    ap.add_argument('--header-dir', default='craneopt', help='public headers: INCLUDE/HEADER_DIR/*.h')
    ap.add_argument('--headers', default='', help='comma-separated header names: only these of HEADER_DIR')
    ap.add_argument('--indirect-targets', default='',
                    help='comma-separated functions every indirect call may reach (a closed set)')
    a = ap.parse_args()
    targets = {t for t in a.indirect_targets.split(',') if t}

    ci = [p for b in a.build for p in glob.glob(os.path.join(b, '**', '*.ci'), recursive=True)]
    frames, quals, calls = parse_ci(ci)
    dframes, dcalls, indirect = parse_disassembly(a.elf, a.objdump)
    errors = []

    # validation: disassembly measure vs GCC's .su on every compiled function that is in the image
    checked = 0
    for f, n in frames.items():
        if f in dframes:
            checked += 1
            if dframes[f] != n:
                errors.append(f'disassembly measure {dframes[f]} B != .su {n} B for {f}')
    for f, q in quals.items():
        if q != 'static':
            errors.append(f'{f}: {q} stack frame (no static bound)')
    bounded = set()
    if targets:
        for f, cs in calls.items():
            if '__indirect_call' in cs:
                cs.discard('__indirect_call')
                cs.update(targets)
                bounded.add(f)
        for t in sorted(targets - set(frames)):
            errors.append(f'{t}: indirect target not compiled into the image')
    for f in indirect:
        if f not in bounded:
            errors.append(f'{f}: indirect call')

    memo, path = {}, []

    def worst(f):
        if f in memo:
            return memo[f]
        if f in path:
            errors.append('recursion: ' + ' -> '.join(path[path.index(f):] + [f]))
            return 0
        path.append(f)
        if f in frames:
            own, callees = frames[f], calls.get(f, set())
        elif f in dframes:
            own, callees = dframes[f], dcalls.get(f, set())
        else:
            errors.append(f'{f}: called but neither compiled nor in the image')
            own, callees = 0, set()
        deepest, via = 0, ''
        for c in sorted(callees):
            w, _ = worst(c)
            if w > deepest:
                deepest, via = w, c
        path.pop()
        memo[f] = (own + deepest, via)
        return memo[f]

    def chain(f):
        out = [f]
        while memo.get(f, (0, ''))[1]:
            f = memo[f][1]
            out.append(f)
        return out

    rows = []
    for f, h in public_functions(a.include, a.header_dir, {h for h in a.headers.split(',') if h}):
        if f not in frames:
            errors.append(f'{f}: public but not compiled into the image')
            continue
        w, _ = worst(f)
        rows.append((f, h, frames[f], w, chain(f)))

    print('| public function | header | own frame [B] | worst case incl. callees [B] | deepest call chain |')
    print('|---|---|---:|---:|---|')
    for f, h, own, w, ch in rows:
        print(f'| `{f}` | {h} | {own} | {w} | {" → ".join(ch[1:]) if len(ch) > 1 else "(leaf)"} |')
    deepest = max(r[3] for r in rows)
    print()
    print(f'Deepest public function: {deepest} B; + {EXC_FRAME} B exception frame (FPU context) = '
          f'{deepest + EXC_FRAME} B. Disassembly measure agreed with .su on {checked} functions.'
          + (f' Indirect calls ({len(bounded)} callers) bounded by the {len(targets)} descriptor functions.'
             if targets else ''))
    if a.stack_size:
        ok = a.stack_size >= deepest + EXC_FRAME
        print(f'Linker stack reservation: {a.stack_size} B ({"enough" if ok else "TOO SMALL"}).')
        if not ok:
            errors.append('stack reservation too small')
    for e in errors:
        print('ERROR: ' + e, file=sys.stderr)
    return 1 if errors else 0


if __name__ == '__main__':
    sys.exit(main())
