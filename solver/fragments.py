"""Fragments of the workpiece: connected components of the bonds between particles.

A bond is a pair closer than the kernel support 2h of two particles that have not failed
(D < 1: failed material carries no tension, physics.md §3, so it holds nothing together). A
component that holds no held (`fixed`) particle is a detached fragment (driver.py, "Erosion").
Called between chunks only, on any positions (also far outside the simulation box): the cells
are hashed and binary-searched, not laid out as a grid over the particles' extent.
"""

import numpy as np
from numba import njit


@njit(cache=True, fastmath=False)
def _root(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]  # path halving
        i = parent[i]
    return i


@njit(cache=True, fastmath=False)
def bonded_components(x, y, intact, radius):
    """One label 0..k−1 per particle: i and j share a label when a chain of bonds (|x_i − x_j|
    < radius, both `intact`) joins them. A particle that is not intact is a component alone."""
    n = x.size
    cx = np.empty(n, dtype=np.int64)
    cy = np.empty(n, dtype=np.int64)
    x0 = x.min()
    y0 = y.min()
    for i in range(n):
        cx[i] = np.int64((x[i] - x0) / radius)
        cy[i] = np.int64((y[i] - y0) / radius)
    span = cy.max() + 3  # key = cx · span + cy is unique per cell and ordered
    key = cx * span + cy
    order = np.argsort(key)
    sorted_key = key[order]
    parent = np.arange(n)
    r2 = radius * radius
    for i in range(n):
        if not intact[i]:
            continue
        for ox in range(-1, 2):
            for oy in range(-1, 2):
                k = (cx[i] + ox) * span + (cy[i] + oy)
                a = np.searchsorted(sorted_key, k)
                while a < n and sorted_key[a] == k:
                    j = order[a]
                    a += 1
                    if j <= i or not intact[j]:
                        continue
                    dx = x[i] - x[j]
                    dy = y[i] - y[j]
                    if dx * dx + dy * dy < r2:
                        ri = _root(parent, i)
                        rj = _root(parent, j)
                        if ri != rj:
                            parent[max(ri, rj)] = min(ri, rj)
    label = np.full(n, -1, dtype=np.int64)
    count = 0
    for i in range(n):
        r = _root(parent, i)
        if label[r] < 0:
            label[r] = count
            count += 1
        label[i] = label[r]
    return label
