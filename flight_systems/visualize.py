"""Meshcat animations of simulated flights, saved as one self-contained HTML file.

The recorded plant positions are replayed through a MultibodyPlant + SceneGraph +
MeshcatVisualizer (Meshcat runs headless on localhost) and the recording is written with
``Meshcat.StaticHtml()``, which inlines the viewer, so the file opens anywhere offline.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

_MESHCAT = None


def meshcat():
    """One headless Meshcat server per process (started on first use)."""
    global _MESHCAT
    if _MESHCAT is None:
        from pydrake.geometry import StartMeshcat
        _MESHCAT = StartMeshcat()
    return _MESHCAT


def animation_html(add_model, time, positions, *, size: float = 0.3,
                   show_model: bool = True) -> str:
    """HTML of an animation: ``positions`` (n, nq) of the plant ``add_model`` builds.

    add_model: callable(plant) adding the model (with visual geometry) before Finalize
    time: (n,) sample times [s]; size: model extent, sets the camera distance [m]
    show_model: False gives the same scene without the model (for tests)
    """
    from pydrake.geometry import MeshcatVisualizer
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    mc = meshcat()
    mc.Delete()
    mc.SetProperty("/Grid", "visible", False)
    mc.SetProperty("/Axes", "visible", False)
    mc.SetCameraPose(np.array([1.2, -1.6, 0.9]) * size, np.zeros(3))
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    add_model(plant)
    plant.Finalize()
    vis = None
    if show_model:
        vis = MeshcatVisualizer.AddToBuilder(builder, scene_graph, mc)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    plant_ctx = plant.GetMyMutableContextFromRoot(ctx)
    if vis is not None:
        vis.StartRecording(set_transforms_while_recording=False)
        for t, q in zip(np.asarray(time, float), np.asarray(positions, float)):
            ctx.SetTime(float(t))
            plant.SetPositions(plant_ctx, q)
            diagram.ForcedPublish(ctx)
        vis.StopRecording()
        vis.PublishRecording()
    html = mc.StaticHtml()
    if vis is not None:
        vis.DeleteRecording()
    mc.Delete()
    return html


def save_animation_html(add_model, time, positions, path, *, size: float = 0.3) -> Path:
    """Write :func:`animation_html` to ``path`` (the caller checks overwriting)."""
    path = Path(path)
    path.write_text(animation_html(add_model, time, positions, size=size))
    return path
