"""Cities: named specs (data) and the seeded generators that turn a spec into meshes.

Installed as ``sim3d.cities``. Imports numpy, shapely and trimesh only, never pybullet.
"""
