#!/usr/bin/env python3
"""The table of exact-mended.sh: per instance the local-search value (the
incumbent), the returned tree's value and bound with each binary, the swaps
the new one made (statistic spliced_subtrees) and both gaps, then medians.

  results/bench/exact-mended.py DIR
"""
import json, statistics, sys
d = sys.argv[1]
rows = []
for i in range(1, 11):
    a = json.load(open(f'{d}/base_{i}.json'))
    b = json.load(open(f'{d}/new_{i}.json'))
    gap = lambda r: 100 * (r['value'] - r['lower_bound']) / r['value']
    rows.append((i, a['stats']['incumbent_value'], a['value'], b['value'],
                 int(b['stats'].get('spliced_subtrees', 0)), a['lower_bound'], b['lower_bound'],
                 gap(a), gap(b), a['status'], b['status']))
print('inst  ls_value  base_value  new_value  swaps  base_bound  new_bound  base_gap_%  new_gap_%  status (base/new)')
for r in rows:
    print(f'{r[0]:4d}  {r[1]:8.4f}  {r[2]:10.4f}  {r[3]:9.4f}  {r[4]:5d}  {r[5]:10.4f}  {r[6]:9.4f}'
          f'  {r[7]:10.2f}  {r[8]:9.2f}  {r[9]}/{r[10]}')
lower = [r for r in rows if r[3] < r[2] - 1e-9]
higher = [r for r in rows if r[3] > r[2] + 1e-9]
print(f'median gap: base {statistics.median(r[7] for r in rows):.2f} %, '
      f'new {statistics.median(r[8] for r in rows):.2f} %; new value lower on {len(lower)} of '
      f'{len(rows)} (by {", ".join(f"{100 * (r[2] - r[3]) / r[2]:.2f} %" for r in lower)}), '
      f'higher on {len(higher)}')
