"""Paper B's perception node: ``PerceiveTable`` — detect the target with the SSD, extract the objects, find the target's cluster.

A thin wrapper: capture a frame from the backend's camera, run the SSD
(:class:`~clutterbt.skills.clear_then_grasp.detection.detector.Detector`, loaded once per run and
shared through the run's resources), then
:func:`~clutterbt.skills.clear_then_grasp.obstacles.association.estimate_table` with the robot
self-filter at the arm's measured joints (the MICO2 reaches over the table in the camera's view)
and the class-height check (:mod:`~clutterbt.skills.clear_then_grasp.obstacles.class_size`).

**Why ``min_score`` is 0.1, not the detector's usual 0.5.** Alone, the SSD's scores are too weak
to name the target: on the overhead frames of benchmark seeds 0-31 the best target-class detection
at 0.5 or more was on the target 19 times, on nothing 12 times and on another object once (a
bottle taken for the cup). With the height check a detection can only label a cluster that stands
as tall as its class, so a low score no longer puts a label on the wrong object: over 164 scenes
(seeds 0-31, 100-131 and 1000-1099) nothing else was taken for the target at any threshold tried
(0.1-0.5; 0.05-0.15 on 1000-1099), and at 0.1 the target was found in 163. docs/clear_then_grasp.md, "The class-height
check", has the tables and why 0.1 rather than the floor.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from clutterbt.executive.loading.ptypes import one_of
from clutterbt.executive.runlog import verbatim
from clutterbt.skills.clear_then_grasp.types import CLASSES, TableEstimate
from clutterbt.skills.core.nodes.base import RobotNode
from clutterbt.skills.core.perception.frames import checked_capture
from py_trees.common import Status
from py_trees.ports import PortInformation

if TYPE_CHECKING:
    from clutterbt.backends.types import RGBDFrame
    from clutterbt.skills.clear_then_grasp.detection.detector import Detector

__all__ = ["DETECTION_FLOOR", "DETECTOR", "SIZE_CHECK", "PerceiveTable"]

DETECTOR = "clutterbt.skills.clear_then_grasp.detector"
"""The run resource holding the loaded SSD."""

SIZE_CHECK = "clutterbt.skills.clear_then_grasp.size_check"
"""The run resource holding the class-height check (the object table read once per run)."""

DETECTION_FLOOR = 0.05
"""The shared detector's own score threshold: the lowest ``min_score`` a PerceiveTable can ask for."""


class PerceiveTable(RobotNode):
    """Captures a frame from `camera`, detects objects with the SSD and writes the table `estimate` with the `target`'s cluster (paper B, Sec. II).

    FAILURE "target not detected: ..." when no detection of the target class is associated with a
    cluster on the table (the detections seen are named), or when the frame cannot be used.
    """

    INPUT_PORTS = {
        "camera": PortInformation(str, description="the backend camera looking at the table"),
        "target": PortInformation(one_of(*CLASSES), description="the class to grasp: apple, banana, cup or bottle (the detector's classes)"),
        "min_score": PortInformation(
            float,
            required=False,
            default_value=0.1,
            description="least detection score kept (0.05-1; low, because the height check vets each label)",
        ),
        "size_check": PortInformation(
            bool,
            required=False,
            default_value=True,
            description="a detection labels only a cluster as tall as its class stands (±10 %, at least 1 cm)",
        ),
    }
    OUTPUT_PORTS = {
        "estimate": PortInformation(TableEstimate, description="the detections, the objects on the table and which is the target"),
    }

    def detector(self) -> Detector:
        from clutterbt.skills.clear_then_grasp.detection.detector import Detector  # noqa: PLC0415 - torch is loaded on the first detection, not by the catalog

        return self.shared(DETECTOR, lambda: Detector.load(score_threshold=DETECTION_FLOOR))

    def update(self) -> Status:
        from clutterbt.skills.clear_then_grasp.obstacles.association import estimate_table  # noqa: PLC0415 - open3d/scipy when used
        from clutterbt.skills.clear_then_grasp.obstacles.class_size import SizeCheck  # noqa: PLC0415
        from clutterbt.skills.clear_then_grasp.obstacles.extract import ExtractionError  # noqa: PLC0415
        from clutterbt.skills.core.perception.self_filter import self_filter  # noqa: PLC0415

        name = str(self.get_input("camera"))
        cameras = self.backend.cameras
        if name not in cameras:
            return self.fail(f"unknown camera '{name}': the backend has {', '.join(sorted(cameras)) or 'none'}")
        target = str(self.get_input("target"))
        frame, problem = checked_capture(cameras[name], self.clock.now())
        if frame is None:
            return self.fail(problem)
        min_score = float(self.get_input("min_score"))
        if not DETECTION_FLOOR <= min_score <= 1.0:
            return self.fail(f"min_score must be in [{DETECTION_FLOOR}, 1], got {min_score}")
        joints = self.joint_positions()
        size_check = self.shared(SIZE_CHECK, SizeCheck.for_table) if bool(self.get_input("size_check")) else None
        detections = [d for d in self.detector().detect(frame.rgb) if d.score >= min_score]
        try:
            estimate = estimate_table(
                frame, detections, target, self.backend.workspace.table, exclude=self_filter(self.backend.description, joints), size_check=size_check
            )
        except (ExtractionError, ValueError) as error:
            return self.fail(f"perception failed: {error}")
        self.set_output("estimate", estimate)
        if self.records_artifacts:
            self._record(frame, estimate)
        if estimate.target is None:
            seen = ", ".join(f"{d.label} {d.score:.2f}" for d in estimate.detections[:8]) or "nothing"
            band = size_check.band(target) if size_check is not None else None
            standing = f" standing {band[0] * 100:.1f}-{band[1] * 100:.1f} cm tall" if band is not None else ""
            return self.fail(f"target not detected: no {target}{standing} on the table (detected: {seen})")
        obj = estimate.objects[estimate.target]
        self.feedback_message = (
            f"{target} found (score {obj.score:.2f}) at ({obj.position[0]:.3f}, {obj.position[1]:.3f}) among {len(estimate.objects)} objects"
        )
        return Status.SUCCESS

    def _record(self, frame: RGBDFrame, estimate: TableEstimate) -> None:
        """The frame with its detections and clusters drawn, and a ``table_perception`` event, for the run report."""
        import cv2  # noqa: PLC0415 - only when the run keeps pictures
        from clutterbt.skills.clear_then_grasp.obstacles.overlays import cluster_overlay  # noqa: PLC0415

        image = cluster_overlay(frame, estimate)
        ok, data = cv2.imencode(".png", image[..., ::-1])
        path = self.write_artifact("table.png", bytes(data) if ok else b"")
        objects: list[dict[str, Any]] = [
            {
                "id": o.id,
                "label": o.label,
                "score": round(o.score, 3),
                "position": [round(float(v), 4) for v in o.position],
                "height": round(o.height, 4),
            }
            for o in estimate.objects
        ]
        detections = [{"label": d.label, "score": round(d.score, 3), "box": [round(v, 1) for v in d.box]} for d in estimate.detections]
        self.emit(
            "table_perception",
            image=path,
            camera=estimate.camera,
            detections=verbatim(detections),
            objects=verbatim(objects),
            target=estimate.target,
            table_z=round(estimate.table_z, 4),
        )
