"""The safe world: exact segment-versus-voxel checks (closed-cube 3-D DDA) and :class:`SafeMap`, a map and its
clearance resolved once."""

from pierguard.collision.safemap import SafeMap

__all__ = [
    "SafeMap",
]
