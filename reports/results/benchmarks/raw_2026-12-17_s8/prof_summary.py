#!/usr/bin/env python3
"""Sums a Bazel JSON trace profile's action durations by kind (compile,
link, test, ...) and lists the longest actions."""
import gzip, json, sys, re, collections
p = json.load(gzip.open(sys.argv[1]))
ev = p['traceEvents'] if isinstance(p, dict) else p
acts = [e for e in ev if e.get('ph') == 'X' and e.get('cat') in ('action processing', 'complete action execution', 'Remote execution process wrapper') ]
cats = collections.Counter(e.get('cat') for e in ev if e.get('ph') == 'X')
print('categories:', cats.most_common(12))
acts = [e for e in ev if e.get('ph') == 'X' and e.get('cat') == 'action processing']
by = collections.defaultdict(lambda: [0, 0.0])
def kind(name):
    for k in ('Precompiling', 'Compiling', 'Linking', 'Testing', 'Executing genrule', 'Action', 'SymlinkTree', 'Creating runfiles'):
        if name.startswith(k): return k
    return name.split(' ')[0]
for e in acts:
    k = kind(e['name']); by[k][0] += 1; by[k][1] += e['dur'] / 1e6
for k, (n, s) in sorted(by.items(), key=lambda x: -x[1][1]):
    print(f'{k:24s} {n:5d} {s:9.1f} s')
top = sorted(acts, key=lambda e: -e['dur'])[:int(sys.argv[2]) if len(sys.argv) > 2 else 40]
for e in top: print(f"{e['dur']/1e6:7.1f}  {e['name']}")
ts = [e['ts'] for e in ev if 'ts' in e]; te = [e['ts'] + e.get('dur', 0) for e in ev if 'ts' in e]
print('span s:', (max(te) - min(ts)) / 1e6)
