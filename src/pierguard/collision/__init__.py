"""Exact segment-versus-voxel checks (closed-cube 3-D DDA) in voxels and in metres."""

from pierguard.collision.checker import CollisionChecker

__all__ = [
    "CollisionChecker",
]
