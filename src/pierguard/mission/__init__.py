"""Missions a vehicle can fly: geo-referencing and export of planned paths."""
