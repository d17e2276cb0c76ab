"""Meshes the Python tests build with numpy."""
import numpy as np


def uv_sphere(radius=1.0, rings=12, segments=24):
    """A closed, outward-oriented sphere: a pole at each end and rings - 1 circles of `segments` vertices."""
    theta = np.pi * np.arange(1, rings) / rings
    phi = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([np.outer(np.sin(theta), np.cos(phi)), np.outer(np.sin(theta), np.sin(phi)),
                     np.repeat(np.cos(theta)[:, None], segments, axis=1)], axis=-1).reshape(-1, 3)
    vertices = radius * np.vstack([[0.0, 0.0, 1.0], ring, [0.0, 0.0, -1.0]])
    bottom = len(vertices) - 1

    def v(i, j):
        return 1 + i * segments + j % segments

    faces = []
    for j in range(segments):
        faces.append([0, v(0, j), v(0, j + 1)])
        faces.append([bottom, v(rings - 2, j + 1), v(rings - 2, j)])
    for i in range(rings - 2):
        for j in range(segments):
            a, b, c, d = v(i, j), v(i, j + 1), v(i + 1, j), v(i + 1, j + 1)
            faces += [[a, c, d], [a, d, b]]
    return vertices, np.array(faces)
