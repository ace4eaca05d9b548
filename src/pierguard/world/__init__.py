"""The voxel world: occupancy grids in metres, their clearance, scenes, and every map format in and out (the scene
and importer registries: :data:`SCENES`, :data:`IMPORTERS`)."""

from pierguard.world.formats import IMPORTERS, MAP_FORMATS, MapFormat, MapSource
from pierguard.world.grid import OccupancyGrid
from pierguard.world.importers import WaterModel, import_map
from pierguard.world.io import load_grid, load_map, save_grid
from pierguard.world.movingai import read_3dmap, read_3dscen, write_3dmap
from pierguard.world.scenes import SCENES, Scene, demo_pier, map1, map2, random_map

__all__ = [
    "IMPORTERS",
    "MAP_FORMATS",
    "MapFormat",
    "MapSource",
    "OccupancyGrid",
    "SCENES",
    "Scene",
    "WaterModel",
    "demo_pier",
    "import_map",
    "load_grid",
    "load_map",
    "map1",
    "map2",
    "random_map",
    "read_3dmap",
    "read_3dscen",
    "save_grid",
    "write_3dmap",
]
