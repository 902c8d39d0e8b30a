"""The beams' ray fan in the body frame, and the pan mount's rotation of it.

Frames (sim3d.frames): body x forward, y right wing, z down. Ray order is beam-major ([left,
right]), then divergence ray, ray 0 being the beam's axis (docs/rangefinder.md, "Geometry").
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from sim3d.sensors.rangefinder_config import RangefinderConfig


def beam_fan_body(cfg: RangefinderConfig) -> np.ndarray:
    """(2 * R, 3) unit ray directions in the body frame: per beam, the axis then a ring.

    Each beam's axis is at -alpha/2 (left) and +alpha/2 (right) from the nose, pitched down
    from the wing plane by `depression_deg` (0: in the wing plane, z_body = 0). The ring's
    R - 1 rays sit on the footprint's edge, at half the full divergence angle from the axis,
    evenly spaced in azimuth starting from the axis's own "down" (toward body +z).
    """
    half_alpha = math.radians(cfg.alpha_deg) / 2.0
    dep = math.radians(cfg.depression_deg)
    half_div = cfg.divergence_mrad * 1e-3 / 2.0
    n_ring = cfg.divergence_rays - 1
    rays = []
    for side in (-1.0, 1.0):  # Beam.LEFT, Beam.RIGHT
        cd, sd = math.cos(dep), math.sin(dep)
        axis = np.array([math.cos(half_alpha) * cd, side * math.sin(half_alpha) * cd, sd])
        # Perpendicular to the axis, in the vertical plane through it (body +z when dep = 0).
        down = np.array([-math.cos(half_alpha) * sd, -side * math.sin(half_alpha) * sd, cd])
        across = np.cross(axis, down)
        rays.append(axis)
        for i in range(n_ring):
            az = 2.0 * math.pi * i / n_ring
            offset = math.cos(az) * down + math.sin(az) * across
            rays.append(math.cos(half_div) * axis + math.sin(half_div) * offset)
    return np.array(rays)


def pan_matrices(pan_rad: np.ndarray) -> np.ndarray:
    """(K, 3, 3) rotations about body z by `pan_rad` (K,): positive turns x toward +y (right)."""
    c, s = np.cos(pan_rad), np.sin(pan_rad)
    m = np.zeros((pan_rad.shape[0], 3, 3))
    m[:, 0, 0], m[:, 0, 1] = c, -s
    m[:, 1, 0], m[:, 1, 1] = s, c
    m[:, 2, 2] = 1.0
    return m
