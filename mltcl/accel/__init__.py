"""Acceleration structures (host-side builders)."""
from .bvh import MAX_DEPTH, Bvh, build_bvh, sah_cost, triangle_bounds

__all__ = ["MAX_DEPTH", "Bvh", "build_bvh", "sah_cost", "triangle_bounds"]
