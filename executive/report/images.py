"""Images of the run folder embedded in the page as ``data:`` URIs, with their size read from the file.

The report reads the run folder and nothing else: a path outside it, a missing file or a file
that is neither PNG nor JPEG is not embedded. The size comes from the image's own header (PNG
``IHDR``, JPEG start-of-frame), so no frame size is assumed anywhere.
"""

from __future__ import annotations

import base64
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["EmbeddedImage", "embed_image", "image_size"]

_PNG = b"\x89PNG\r\n\x1a\n"
_JPEG = b"\xff\xd8"
# JPEG start-of-frame markers (baseline, progressive...), all but DHT (C4), JPG (C8) and DAC (CC).
_SOF = frozenset({0xC0, 0xC1, 0xC2, 0xC3, 0xC5, 0xC6, 0xC7, 0xC9, 0xCA, 0xCB, 0xCD, 0xCE, 0xCF})


@dataclass(frozen=True)
class EmbeddedImage:
    """An image ready for ``<img src>``: its data URI and its size in pixels (None when the header could not be read)."""

    uri: str
    width: int | None
    height: int | None


def image_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) in pixels of PNG or JPEG ``data``, from its header; None for anything else or a damaged header."""
    if data.startswith(_PNG) and len(data) >= 24 and data[12:16] == b"IHDR":
        width, height = struct.unpack(">II", data[16:24])
        return int(width), int(height)
    if data.startswith(_JPEG):
        at = 2
        while at + 9 <= len(data):
            if data[at] != 0xFF:
                return None
            marker = data[at + 1]
            if marker == 0xFF:  # fill byte
                at += 1
                continue
            (length,) = struct.unpack(">H", data[at + 2 : at + 4])
            if marker in _SOF:
                height, width = struct.unpack(">HH", data[at + 5 : at + 9])
                return int(width), int(height)
            at += 2 + length
    return None


def embed_image(run_dir: Path, relative: Any) -> EmbeddedImage | None:
    """The image at ``relative`` (a path inside ``run_dir``, as events name artifacts) embedded; None if absent, outside the folder or not an image."""
    if not isinstance(relative, str) or not relative:
        return None
    root = run_dir.resolve()
    path = (root / relative).resolve()
    if not path.is_relative_to(root) or not path.is_file():
        return None  # the report reads the run folder and nothing else
    data = path.read_bytes()
    mime = "image/png" if data.startswith(_PNG) else "image/jpeg" if data.startswith(_JPEG) else None
    if mime is None:
        return None
    size = image_size(data)
    uri = f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"
    return EmbeddedImage(uri, size[0] if size else None, size[1] if size else None)
