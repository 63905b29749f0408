"""Scenes: the runs a user asks for (case ``scene.kind``), each written once for every discretization.

``hcs_1d`` (:mod:`.box1d`), ``hcs_2d`` (:mod:`.box2d`), ``column`` (:mod:`.column`).
"""
