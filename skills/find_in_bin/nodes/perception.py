"""Behaviour-tree node types for paper A's perception: ``Perceive`` and ``TargetFound``.

Thin wrappers: ``Perceive`` captures a frame from a backend camera and runs
:func:`.pipeline.estimate_scene`; ``TargetFound`` reads a :class:`SceneEstimate` and decides
whether the target is found (Sec. IV-A: the best candidate's probability passes a threshold, 0.9).
Registered through the ``clutterbt.nodes`` entry point (:mod:`.catalog`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from clutterbt.executive.node import Node
from clutterbt.executive.runlog import verbatim
from clutterbt.skills.core.nodes.base import RobotNode
from clutterbt.skills.core.perception.frames import checked_capture
from clutterbt.skills.find_in_bin.perception.pipeline import PerceptionError, PerceptionParams, estimate_scene
from clutterbt.skills.find_in_bin.perception.types import ObjectEstimate, SceneEstimate
from py_trees.common import Status
from py_trees.ports import PortInformation

__all__ = ["Perceive", "TargetFound"]


class Perceive(RobotNode):
    """Captures a frame from the backend's `camera` and writes the estimated `scene` (paper A, Sec. III).

    Runs :func:`~clutterbt.skills.find_in_bin.perception.pipeline.estimate_scene` with `method` (``proposed``
    or ``no_occlusion_aware``) and `colour_prior` in one tick (capture is immediate), inside the container of the
    backend's workspace. FAILURE, with the reason as feedback, for an unknown camera, a workspace without a
    container, a frame that cannot be used (dropped, no depth, black, stale, of the wrong size:
    :func:`~clutterbt.skills.core.perception.frames.frame_problem`), or one perception cannot make sense of.
    """

    INPUT_PORTS = {
        "camera": PortInformation(str, description="name of the backend camera"),
        "method": PortInformation(str, required=False, default_value="proposed", description="proposed | no_occlusion_aware"),
        "colour_prior": PortInformation(
            bool, required=False, default_value=True, description="identify among the models made in the object's colour (false: all, as the paper)"
        ),
    }
    OUTPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="objects with P(model), surfaces, container cloud (world, m)"),
    }

    def update(self) -> Status:
        name = str(self.get_input("camera"))
        cameras = self.backend.cameras
        if name not in cameras:
            return self.fail(f"unknown camera '{name}': the backend has {', '.join(sorted(cameras)) or 'none'}")
        workspace = self.backend.workspace
        if workspace.container is None:
            return self.fail("perception needs a container to look into, and the backend's workspace has none")
        frame, problem = checked_capture(cameras[name], self.clock.now())
        if frame is None:
            return self.fail(problem)
        try:
            params = PerceptionParams(colour_prior=bool(self.get_input("colour_prior")))
            scene = estimate_scene(frame, workspace=workspace, method=str(self.get_input("method")), params=params)
        except PerceptionError as error:
            return self.fail(f"perception failed: {error}")
        self.set_output("scene", scene)
        self.feedback_message = f"{len(scene.objects)} objects, {len(scene.cloud)} points"
        if self.records_artifacts:
            self._record(frame, scene)
        return Status.SUCCESS

    def _record(self, frame: Any, scene: SceneEstimate) -> None:
        """The frame and its object overlay in the run folder, and a ``perception`` event the run report reads."""
        import cv2  # noqa: PLC0415 - only when the run keeps pictures
        from clutterbt.skills.find_in_bin.perception.overlays import object_overlay, top_identities  # noqa: PLC0415
        from clutterbt.skills.find_in_bin.perception.pipeline import default_db  # noqa: PLC0415

        names = {model_id: model.name for model_id, model in default_db().objects.items()}

        def png(rgb: Any) -> bytes:
            ok, data = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
            return bytes(data) if ok else b""

        image = self.write_artifact("frame.png", png(frame.rgb))
        overlay = self.write_artifact("objects.png", png(object_overlay(frame, scene, names)))
        objects = [
            {
                "id": o.id,
                "colour": o.colour,
                "top3": [{"model": m, "name": n, "p": round(p, 3)} for m, n, p in top_identities(o.probabilities, names)],
            }
            for o in scene.objects
        ]
        # Written whole (verbatim): the report projects plans with the camera and lists every object.
        self.emit(
            "perception",
            image=image,
            overlay=overlay,
            camera=frame.camera,
            K=verbatim(frame.K),
            T_world_camera=verbatim(frame.T_world_camera),
            size=[int(frame.depth.shape[1]), int(frame.depth.shape[0])],
            objects=verbatim(objects),
        )


def best_candidate(scene: SceneEstimate, model: int, colour: str | None = None) -> tuple[ObjectEstimate | None, float]:
    """The object most probably of object model ``model`` (among those of ``colour``, if given) and that probability."""
    best: ObjectEstimate | None = None
    best_p = 0.0
    for obj in scene.objects:
        if colour is not None and obj.colour != colour:
            continue
        p = obj.probabilities.get(model, 0.0)
        if best is None or p > best_p:
            best, best_p = obj, p
    return best, best_p


class TargetFound(Node):
    """Succeeds when the `scene` holds the `target` with probability at least `threshold` (paper A, Sec. IV-A).

    `target` is a mapping like ``{model: 4, colour: yellow}`` (colour optional): the object model id
    and the colour it must have. Writes the best `candidate` and its `probability` on SUCCESS;
    FAILURE otherwise, with the best probability in the feedback.
    """

    INPUT_PORTS = {
        "scene": PortInformation(SceneEstimate, description="the perceived scene"),
        "target": PortInformation(dict, description="{model: object model id, colour: name (optional)}"),
        "threshold": PortInformation(float, required=False, default_value=0.9, description="least P(target) to count as found"),
    }
    OUTPUT_PORTS = {
        "candidate": PortInformation(ObjectEstimate, description="the object most probably the target"),
        "probability": PortInformation(float, description="its probability of being the target model"),
    }

    def update(self) -> Status:
        scene: SceneEstimate = self.get_input("scene")
        target: Mapping[str, Any] = self.get_input("target")
        threshold = float(self.get_input("threshold"))
        if "model" not in target:
            return self.fail(f"target {dict(target)} has no 'model'")
        try:
            model = int(target["model"])
        except (TypeError, ValueError):
            return self.fail(f"target model {target['model']!r} is not an object model id")
        colour = target.get("colour")
        what = f"model {model}" + (f" ({colour})" if colour is not None else "")
        candidate, probability = best_candidate(scene, model, None if colour is None else str(colour))
        if candidate is None:
            return self.fail(f"{what} not found: no candidate object (best probability 0)")
        if probability < threshold:
            return self.fail(f"{what} not found: best probability {probability:.3f} < {threshold:g}")
        self.set_output("candidate", candidate)
        self.set_output("probability", probability)
        self.feedback_message = f"{what} found: object {candidate.id}, probability {probability:.3f}"
        return Status.SUCCESS
