#!/usr/bin/env python3
"""check_layers.py - the layer rules of runtime/src (docs/RUNTIME.md "Layers").

Checks, each fatal:
  1. Size: no file of runtime/src over LINE_LIMIT lines.
  2. Includes: every runtime source and header has a layer in LAYERS below; a file includes runtime
     headers of its own layer or a lower one only, and the include graph has no cycle.
  3. The scan program (layers up to SCAN_TOP) includes no header of the CAN layer, inih, LCM or
     the OS: only craneopt/, craneruntime/ and the C library headers in SCAN_STD.
  4. Calls: from `nm` of the built objects (which object defines and which uses each symbol, data
     included), every reference goes to an object of the same or a lower layer, and the object
     graph has no cycle, so no call cycle crosses a file.
Needs a build (the newest object of each runtime/src/*.c under --build); stdlib Python only.

  tools/check_layers.py [--build DIR]     default: build-test, else build
"""
import argparse
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, 'runtime', 'src')
INC = os.path.join(ROOT, 'runtime', 'include', 'craneruntime')
LINE_LIMIT = 600
# Files of another work item that are still over the limit: reported, not failed. Remove an entry
# when its file is split.
OVER_LIMIT_PENDING: dict[str, str] = {}

# Generated headers the scan program may read: plain macros of the DBC's ranges and value tables
# (can/gen/gen_can.py), no CAN layer type or function.
SCAN_GENERATED = {'cranecan/wire_gen.h'}

# The one table of layers, bottom first. A header and its source share a layer.
LAYERS = [
    ('status and checks', ['status.h', 'status.c', 'wire_limits.h']),
    ('control laws', ['fb_linalg.h', 'fb_linalg.c', 'feedback.h', 'feedback.c', 'shaper.h', 'shaper.c',
                      'servo.h', 'servo.c']),
    ('program data', ['program_types.h']),
    ('machine descriptors', ['machine.h', 'machine.c', 'machine_bridge.c', 'machine_harbour.c']),
    ('safety supervision', ['supervision.h', 'supervision.c', 'load.h', 'load.c']),
    ('phase planning', ['plan.h', 'plan.c', 'plan_search.c']),
    ('sequencer', ['program.h', 'program.c', 'program_check.c', 'program_start.c']),
    ('CAN mapping and configuration', ['cia402_master.h', 'cia402_master.c', 'canmap.h', 'canmap_internal.h', 'canmap.c', 'canmap_cia402.c', 'nmt_master.h', 'nmt_master.c', 'sdo_client.h', 'sdo_client.c', 'config_ini.h', 'config_ini.c', 'config.h', 'config.c']),
    ('scan cycle', ['scan_cycle.h', 'scan_cycle.c']),
    ('executive and services', ['telemetry.h', 'telemetry.c', 'memory_peer.h', 'memory_peer.c',
                                'sd_notify.h', 'sd_notify.c', 'executive.h', 'executive.c']),
    ('front end', ['main.c']),
]
SCAN_TOP = 6  # layers 0..6 are the scan program (library crane_runtime_scan)
SCAN_STD = {'math.h', 'stddef.h', 'stdint.h', 'stdbool.h', 'string.h'}

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def layer_table():
    table = {}
    for i, (_, files) in enumerate(LAYERS):
        for f in files:
            table[f] = i
    return table


def find_cycle(graph):
    """A cycle of the directed graph as a list of nodes, or None (iterative DFS)."""
    state = {n: 0 for n in graph}
    for start in sorted(graph):
        if state[start]:
            continue
        stack = [(start, iter(sorted(graph[start])))]
        path = [start]
        state[start] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                state[node] = 2
                stack.pop()
                path.pop()
            elif state.get(nxt, 0) == 1:
                return path[path.index(nxt):] + [nxt]
            elif state.get(nxt, 0) == 0:
                state[nxt] = 1
                path.append(nxt)
                stack.append((nxt, iter(sorted(graph.get(nxt, ())))))
    return None


def runtime_files():
    files = {}
    for d in (SRC, INC):
        for name in sorted(os.listdir(d)):
            if name.endswith(('.c', '.h')):
                files[name] = os.path.join(d, name)
    return files


def check_sizes(errors, notes):
    rows = []
    for name in sorted(os.listdir(SRC)):
        if not name.endswith(('.c', '.h')):
            continue
        with open(os.path.join(SRC, name), encoding='utf-8') as fh:
            n = sum(1 for _ in fh)
        rows.append((name, n))
        if n > LINE_LIMIT:
            if name in OVER_LIMIT_PENDING:
                notes.append(f'{name}: {n} lines > {LINE_LIMIT} (pending: {OVER_LIMIT_PENDING[name]})')
            else:
                errors.append(f'{name}: {n} lines > {LINE_LIMIT}')
    return rows


def check_includes(files, table, errors):
    graph = {}
    for name, path in files.items():
        if name not in table:
            errors.append(f'{name}: no layer in tools/check_layers.py LAYERS')
            continue
        with open(path, encoding='utf-8') as fh:
            text = fh.read()
        graph[name] = set()
        for kind, inc in INCLUDE.findall(text):
            base = os.path.basename(inc)
            ours = (inc.startswith('craneruntime/') or (kind == '"' and '/' not in inc)) and base in files
            if ours:
                graph[name].add(base)
                if base not in table:
                    continue
                if table[base] > table[name]:
                    errors.append(f'{name} (layer {table[name]} {LAYERS[table[name]][0]}) includes {base} '
                                  f'(layer {table[base]} {LAYERS[table[base]][0]}): upward')
            elif (table[name] <= SCAN_TOP and not inc.startswith('craneopt/') and inc not in SCAN_STD
                  and inc not in SCAN_GENERATED):
                errors.append(f'{name}: the scan program includes <{inc}> (allowed: craneopt/, craneruntime/, '
                              f'{", ".join(sorted(SCAN_STD))})')
    cyc = find_cycle(graph)
    if cyc:
        errors.append('include cycle: ' + ' -> '.join(cyc))
    return graph


def newest_objects(build):
    """source name -> newest object file of it under build (stale copies of moved files ignored)."""
    best = {}
    for dirpath, _, names in os.walk(build):
        if '/runtime/CMakeFiles/' not in dirpath + '/' or 'tests' in dirpath.split(os.sep):
            continue
        for n in names:
            if n.endswith('.c.o') and os.path.exists(os.path.join(SRC, n[:-2])):
                p = os.path.join(dirpath, n)
                src = n[:-2]
                if src not in best or os.path.getmtime(p) > os.path.getmtime(best[src]):
                    best[src] = p
    return best


def nm_symbols(path):
    out = subprocess.run(['nm', path], check=True, capture_output=True, text=True).stdout
    defined, used = set(), set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0] == 'U':
            used.add(parts[1])
        elif len(parts) == 3 and parts[1] in 'TDRBGSV':
            defined.add(parts[2])
    return defined, used


def check_calls(build, table, errors, notes):
    objs = newest_objects(build)
    missing = sorted(f for f in table if f.endswith('.c') and f not in objs)
    if missing:
        errors.append(f'no object under {build} for: {" ".join(missing)} (build first)')
        return {}
    for src, obj in objs.items():
        if os.path.getmtime(obj) < os.path.getmtime(os.path.join(SRC, src)):
            notes.append(f'{src}: object older than the source ({obj}); rebuild for a current check')
    defs, uses = {}, {}
    for src, obj in objs.items():
        defs[src], uses[src] = nm_symbols(obj)
    owner = {}
    for src, syms in defs.items():
        for s in syms:
            owner.setdefault(s, src)
    graph = {src: set() for src in objs}
    for src, syms in uses.items():
        for s in syms:
            dst = owner.get(s)
            if dst is not None and dst != src:
                graph[src].add(dst)
                if table.get(dst, 0) > table.get(src, 0):
                    errors.append(f'{src} (layer {table[src]}) uses {s} of {dst} (layer {table[dst]}): upward')
    cyc = find_cycle(graph)
    if cyc:
        errors.append('cross-file call cycle: ' + ' -> '.join(cyc))
    return graph


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--build', help='build directory with the runtime objects (default: build-test, else build)')
    args = ap.parse_args()
    build = args.build
    if build is None:
        build = next((os.path.join(ROOT, b) for b in ('build-test', 'build') if os.path.isdir(os.path.join(ROOT, b))),
                     os.path.join(ROOT, 'build'))
    table = layer_table()
    errors, notes = [], []
    rows = check_sizes(errors, notes)
    files = runtime_files()
    inc_graph = check_includes(files, table, errors)
    call_graph = check_calls(build, table, errors, notes)

    print('runtime/src layers (bottom first):')
    for i, (title, names) in enumerate(LAYERS):
        mark = 'scan program' if i <= SCAN_TOP else 'above it'
        print(f'  {i:2d} {title:32s} [{mark}] {" ".join(names)}')
    print(f'lines (limit {LINE_LIMIT}): ' + ', '.join(f'{n} {c}' for n, c in rows))
    print(f'include graph: {len(inc_graph)} files, {sum(len(v) for v in inc_graph.values())} runtime includes, '
          f'acyclic and downward: {"no" if any("include" in e for e in errors) else "yes"}')
    print(f'object graph (nm, {build}): {len(call_graph)} objects, {sum(len(v) for v in call_graph.values())} '
          f'cross-file references, acyclic and downward: '
          f'{"no" if any(("call" in e) or ("uses" in e) or ("object" in e) for e in errors) else "yes"}')
    for n in notes:
        print('note: ' + n)
    for e in errors:
        print('check_layers: ' + e, file=sys.stderr)
    print('check_layers: ' + ('FAILED' if errors else 'OK'))
    return 1 if errors else 0


if __name__ == '__main__':
    sys.exit(main())
