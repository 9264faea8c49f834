#!/usr/bin/env python3
"""Overlap of every touching pair in a LIGGGHTS data file written by `softsand export`
(Atoms: id type diameter density x y z), relative to the smaller radius: the distribution,
the deepest pairs, the deepest overlap with the bottom plate (z = 0), and the contacts of the
grains named by id. Pure Python (no numpy): a cell grid of the largest diameter.

  softsand export cases/ucs_paper.yaml --restart RUN/checkpoint_interrupted.h5 --out pack.data
  python3 docs/ucs/tools/contact_overlaps.py pack.data [id ...]
"""
import collections
import math
import sys


def read_atoms(path):
    ids, radius, pos = [], [], []
    in_atoms = False
    for line in open(path):
        s = line.strip()
        if s.startswith('Atoms'):
            in_atoms = True
            continue
        if not in_atoms or not s:
            continue
        f = s.split()
        if len(f) < 7:
            break
        ids.append(int(f[0]))
        radius.append(float(f[2]) / 2)
        pos.append((float(f[4]), float(f[5]), float(f[6])))
    return ids, radius, pos


def main():
    ids, R, X = read_atoms(sys.argv[1])
    wanted = set(int(a) for a in sys.argv[2:])
    h = 2 * max(R)
    grid = collections.defaultdict(list)
    for i, (x, y, z) in enumerate(X):
        grid[(math.floor(x / h), math.floor(y / h), math.floor(z / h))].append(i)
    rel, deep, of_wanted = [], [], collections.defaultdict(list)
    for (cx, cy, cz), own in grid.items():
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    other = grid.get((cx + dx, cy + dy, cz + dz))
                    if not other:
                        continue
                    for i in own:
                        xi, yi, zi = X[i]
                        for j in other:
                            if j <= i:
                                continue
                            xj, yj, zj = X[j]
                            d2 = (xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2
                            rs = R[i] + R[j]
                            if d2 >= rs * rs:
                                continue
                            r = (rs - math.sqrt(d2)) / min(R[i], R[j])
                            rel.append(r)
                            if r > 0.25:
                                deep.append((r, ids[i], ids[j], R[i], R[j], X[i]))
                            for a, b in ((i, j), (j, i)):
                                if ids[a] in wanted:
                                    of_wanted[ids[a]].append((round(r, 3), ids[b]))
    rel.sort()
    m = len(rel)
    print('grains %d, contacts %d; overlap / smaller radius: mean %.4f, 99th %.4f, 99.9th %.4f, '
          '99.99th %.4f, largest %.4f' % (len(ids), m, sum(rel) / m, rel[int(0.99 * m)], rel[int(0.999 * m)],
                                          rel[int(0.9999 * m)], rel[-1]))
    for r, a, b, ra, rb, x in sorted(deep, reverse=True)[:12]:
        print('  %.3f  ids %d %d  radii %.3f %.3f mm  at (%.2f, %.2f, %.2f) mm' %
              (r, a, b, ra * 1e3, rb * 1e3, x[0] * 1e3, x[1] * 1e3, x[2] * 1e3))
    wall = [(R[i] - X[i][2]) / R[i] for i in range(len(ids))]
    k = max(range(len(ids)), key=lambda i: wall[i])
    print('bottom plate: largest overlap / radius %.3f (id %d)' % (wall[k], ids[k]))
    for q in sorted(wanted):
        if q in of_wanted:
            print('id %d: contacts (overlap, other id) %s' % (q, sorted(of_wanted[q], reverse=True)))


if __name__ == '__main__':
    main()
