"""Synthetic inputs for the recording tests: a banked ring track and laps around it (no other racesim modules)."""

from __future__ import annotations

import numpy as np

RADIUS = 150.0  # m, centre-line radius
WIDTH = 15.0  # m
STATIONS = 290  # grid points around the ring
ACROSS = 6  # grid points across the width


def bank_deg(theta: np.ndarray) -> np.ndarray:
    """Bank angle of the ring at polar angle theta, deg (varies so the colours vary)."""
    return 8.0 + 6.0 * np.sin(theta)


def ring_point(theta: np.ndarray, n: np.ndarray) -> np.ndarray:
    """World point (z down) at polar angle theta and lateral offset n (positive outwards), m."""
    beta = np.radians(bank_deg(theta))
    r = RADIUS + n * np.cos(beta)
    h = n * np.sin(beta)  # higher towards the outside
    return np.stack([r * np.cos(theta), r * np.sin(theta), -h], axis=-1)


def ring_normal(theta: np.ndarray) -> np.ndarray:
    """Outward (upward) unit normal of the banked surface (approximate: ignores d(beta)/d(theta))."""
    beta = np.radians(bank_deg(theta))
    radial = np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], axis=-1)
    up = np.array([0.0, 0.0, -1.0])
    return -np.sin(beta)[..., None] * radial + np.cos(beta)[..., None] * up


def banked_ring() -> dict[str, np.ndarray]:
    theta = np.linspace(0.0, 2 * np.pi, STATIONS, endpoint=False)
    n = np.linspace(-WIDTH / 2, WIDTH / 2, ACROSS)
    T, N = np.meshgrid(theta, n, indexing="ij")
    vertices = ring_point(T, N).reshape(-1, 3)
    normals = np.repeat(ring_normal(theta), ACROSS, axis=0)
    faces = []
    for i in range(STATIONS):
        i2 = (i + 1) % STATIONS
        for j in range(ACROSS - 1):
            a, b, c, d = i * ACROSS + j, i2 * ACROSS + j, i2 * ACROSS + j + 1, i * ACROSS + j + 1
            faces += [(a, b, c), (a, c, d)]
    closed = np.append(theta, 2 * np.pi)
    return {
        "vertices": vertices,
        "faces": np.array(faces),
        "normals": normals,
        "camber_deg": bank_deg(T).reshape(-1),
        "elevation": -vertices[:, 2],
        "left": ring_point(closed, np.full_like(closed, -WIDTH / 2)),
        "right": ring_point(closed, np.full_like(closed, WIDTH / 2)),
        "centre": ring_point(closed, np.zeros_like(closed)),
    }


def ring_lap(n_offset: float, speed: float, rate_hz: float = 100.0) -> dict[str, np.ndarray]:
    """A constant-speed lap at lateral offset n_offset: t, s (centre-line distance), position, normal, heading."""
    lap = 2 * np.pi * RADIUS
    samples = round(lap / speed * rate_hz) + 1
    s = np.linspace(0.0, lap, samples)
    theta = s / RADIUS
    position = ring_point(theta, np.full_like(theta, n_offset))
    forward = np.stack([-np.sin(theta), np.cos(theta), np.zeros_like(theta)], axis=-1)
    return {
        "t": s / speed,
        "s": s,
        "position": position,
        "normal": ring_normal(theta),
        "forward": forward,
        "speed": np.full_like(s, speed),
        "lateral": np.full_like(s, n_offset),
    }
