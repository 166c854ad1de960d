#!/usr/bin/env python3
"""Writes amphora.obj (the second modelling object, assets/scenes/amphora.yaml): metres, z up, base centred at the
origin. Three closed shells that do not touch: a lathed body 0.83 m high (a foot, a belly of radius 0.23 m, a
narrow neck and a flared lip, closed at the top) and two ring handles standing in the x-z plane beside the neck,
8 mm or more clear of it, so that each handle hides part of the neck and shows it through its hole.
Run: python3 assets/meshes/make_amphora.py > assets/meshes/amphora.obj (standard library only)."""
import math

SEGMENTS = 48  # around the vertical axis and around each ring
TUBE_SEGMENTS = 16
# The body's profile, bottom to top: (radius, height) in metres.
PROFILE = [(0.11, 0.0), (0.15, 0.05), (0.20, 0.15), (0.23, 0.28), (0.225, 0.40), (0.19, 0.52), (0.13, 0.62),
           (0.085, 0.69), (0.075, 0.76), (0.09, 0.80), (0.10, 0.83)]
HANDLE_CENTRE_X, HANDLE_CENTRE_Z, HANDLE_RADIUS, TUBE_RADIUS = 0.21, 0.68, 0.07, 0.018

vertices, faces = [], []


def add(v):
    vertices.append(v)
    return len(vertices)  # OBJ indices start at 1


def signed_volume(first_face):
    total = 0.0
    for a, b, c in faces[first_face:]:
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = vertices[a - 1], vertices[b - 1], vertices[c - 1]
        total += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)
    return total / 6


def orient_outward(first_face):
    """Turns the shell's triangles outward (positive enclosed volume)."""
    if signed_volume(first_face) < 0:
        faces[first_face:] = [(a, c, b) for a, b, c in faces[first_face:]]


def body():
    first = len(faces)
    rings = []
    for r, z in PROFILE:
        rings.append([add((r * math.cos(2 * math.pi * k / SEGMENTS), r * math.sin(2 * math.pi * k / SEGMENTS), z))
                      for k in range(SEGMENTS)])
    bottom, top = add((0.0, 0.0, PROFILE[0][1])), add((0.0, 0.0, PROFILE[-1][1]))
    for k in range(SEGMENTS):
        n = (k + 1) % SEGMENTS
        faces.append((bottom, rings[0][n], rings[0][k]))
        faces.append((top, rings[-1][k], rings[-1][n]))
        for lower, upper in zip(rings, rings[1:]):
            faces.append((lower[k], lower[n], upper[n]))
            faces.append((lower[k], upper[n], upper[k]))
    orient_outward(first)


def ring_handle(side):
    first = len(faces)
    grid = []
    for u in range(SEGMENTS):
        a = 2 * math.pi * u / SEGMENTS
        row = []
        for v in range(TUBE_SEGMENTS):
            b = 2 * math.pi * v / TUBE_SEGMENTS
            spoke = HANDLE_RADIUS + TUBE_RADIUS * math.cos(b)
            row.append(add((side * HANDLE_CENTRE_X + spoke * math.cos(a), TUBE_RADIUS * math.sin(b),
                            HANDLE_CENTRE_Z + spoke * math.sin(a))))
        grid.append(row)
    for u in range(SEGMENTS):
        for v in range(TUBE_SEGMENTS):
            p, q = grid[u][v], grid[(u + 1) % SEGMENTS][v]
            r, s = grid[(u + 1) % SEGMENTS][(v + 1) % TUBE_SEGMENTS], grid[u][(v + 1) % TUBE_SEGMENTS]
            faces.append((p, q, r))
            faces.append((p, r, s))
    orient_outward(first)


def body_radius(z):
    for (r0, z0), (r1, z1) in zip(PROFILE, PROFILE[1:]):
        if z0 <= z <= z1:
            return r0 + (r1 - r0) * (z - z0) / (z1 - z0)
    return 0.0


def handle_clearance():
    """The least horizontal gap between a handle's tube (sampled densely) and the body at the same height."""
    gap = math.inf
    for u in range(720):
        a = 2 * math.pi * u / 720
        for v in range(72):
            b = 2 * math.pi * v / 72
            spoke = HANDLE_RADIUS + TUBE_RADIUS * math.cos(b)
            x, y, z = HANDLE_CENTRE_X + spoke * math.cos(a), TUBE_RADIUS * math.sin(b), HANDLE_CENTRE_Z + spoke * math.sin(a)
            gap = min(gap, math.hypot(x, y) - body_radius(z))
    return gap


assert handle_clearance() > 0.008, handle_clearance()
body()
ring_handle(+1)
ring_handle(-1)
print("# Amphora for assets/scenes/amphora.yaml, written by make_amphora.py: metres, z up, base centred at the origin.")
print("# Three closed shells (lathed body, two ring handles clear of the neck), outward-facing triangles.")
for x, y, z in vertices:
    print(f"v {x:.6f} {y:.6f} {z:.6f}")
for a, b, c in faces:
    print(f"f {a} {b} {c}")
