"""Paper B's perception node: ``PerceiveTable`` — detect the target with the SSD, extract the objects, find the target's cluster.

A thin wrapper: capture a frame from the backend's camera, run the SSD
(:class:`~clutterbt.skills.clear_then_grasp.detection.detector.Detector`, loaded once per run and
shared through the run's resources), then
:func:`~clutterbt.skills.clear_then_grasp.obstacles.association.estimate_table` with the robot
self-filter at the arm's measured joints (the MICO2 reaches over the table in the camera's view).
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

__all__ = ["DETECTOR", "PerceiveTable"]

DETECTOR = "clutterbt.skills.clear_then_grasp.detector"
"""The run resource holding the loaded SSD."""


class PerceiveTable(RobotNode):
    """Captures a frame from `camera`, detects objects with the SSD and writes the table `estimate` with the `target`'s cluster (paper B, Sec. II).

    FAILURE "target not detected: ..." when no detection of the target class is associated with a
    cluster on the table (the detections seen are named), or when the frame cannot be used.
    """

    INPUT_PORTS = {
        "camera": PortInformation(str, description="the backend camera looking at the table"),
        "target": PortInformation(one_of(*CLASSES), description="the class to grasp: apple, banana, cup or bottle (the detector's classes)"),
        "min_score": PortInformation(float, required=False, default_value=0.5, description="least detection score kept"),
    }
    OUTPUT_PORTS = {
        "estimate": PortInformation(TableEstimate, description="the detections, the objects on the table and which is the target"),
    }

    def detector(self) -> Detector:
        from clutterbt.skills.clear_then_grasp.detection.detector import Detector  # noqa: PLC0415 - torch is loaded on the first detection, not by the catalog

        return self.shared(DETECTOR, Detector.load)

    def update(self) -> Status:
        from clutterbt.skills.clear_then_grasp.obstacles.association import estimate_table  # noqa: PLC0415 - open3d/scipy when used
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
        joints = self.joint_positions()
        min_score = float(self.get_input("min_score"))
        detections = [d for d in self.detector().detect(frame.rgb) if d.score >= min_score]
        try:
            estimate = estimate_table(frame, detections, target, self.backend.workspace.table, exclude=self_filter(self.backend.description, joints))
        except (ExtractionError, ValueError) as error:
            return self.fail(f"perception failed: {error}")
        self.set_output("estimate", estimate)
        if self.records_artifacts:
            self._record(frame, estimate)
        if estimate.target is None:
            seen = ", ".join(f"{d.label} {d.score:.2f}" for d in estimate.detections) or "nothing"
            return self.fail(f"target not detected: no {target} on the table (detected: {seen})")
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
