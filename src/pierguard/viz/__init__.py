"""Views a person can look at: interactive 3D HTML and static report figures."""

from pierguard.viz.views import region_of, write_views

__all__ = [
    "region_of",
    "write_views",
]
