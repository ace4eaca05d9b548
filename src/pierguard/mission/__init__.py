"""Missions a vehicle can fly: plan files, geo-referencing and the exporter registry."""

from pierguard.mission.formats import EXPORTERS, Exporter, export
from pierguard.mission.geo import GeoOrigin, from_geodetic, to_geodetic
from pierguard.mission.mission import Mission, MissionError
from pierguard.mission.plan_io import read_plan, write_plan

__all__ = [
    "EXPORTERS",
    "Exporter",
    "GeoOrigin",
    "Mission",
    "MissionError",
    "export",
    "from_geodetic",
    "read_plan",
    "to_geodetic",
    "write_plan",
]
