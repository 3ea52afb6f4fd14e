"""Fixtures of the report tests: a hand-made run folder (no simulator) and a check that a page is self-contained."""

from __future__ import annotations

import json
import struct
import zlib
from collections.abc import Callable, Iterable, Mapping
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import pytest


def tiny_png(width: int = 8, height: int = 6) -> bytes:
    """A valid grey RGB PNG, made without numpy or cv2."""
    raw = b"".join(b"\x00" + b"\x80\x80\x80" * width for _ in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


class _Checker(HTMLParser):
    """Collects img sources and checks that every opened element is closed."""

    VOID = frozenset({"meta", "img", "input", "br", "link", "hr", "source"})

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.mismatched: list[str] = []
        self.srcs: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.srcs += [v or "" for k, v in attrs if k in ("src", "href") and v and not v.startswith("#")]
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.srcs += [v or "" for k, v in attrs if k in ("src", "href") and v and not v.startswith("#")]

    def handle_endtag(self, tag: str) -> None:
        if self.stack and self.stack[-1] == tag:
            self.stack.pop()
        else:
            self.mismatched.append(tag)


def check_self_contained(text: str) -> _Checker:
    """Assert that ``text`` links nothing outside itself and closes every element; the parsed page."""
    assert "http://" not in text
    assert "https://" not in text
    checker = _Checker()
    checker.feed(text)
    checker.close()
    assert checker.stack == [], "every element is closed"
    assert checker.mismatched == []
    assert all(src.startswith("data:image/") for src in checker.srcs), "images are embedded, nothing else is linked"
    return checker


WriteRun = Callable[..., Path]


@pytest.fixture
def write_run(tmp_path: Path) -> WriteRun:
    """``write_run(events, summary=None, images=())``: a run folder written by hand, each of ``images`` a tiny PNG at that relative path."""

    def write(events: Iterable[Mapping[str, Any]], summary: Mapping[str, Any] | None = None, images: Iterable[str] = (), name: str = "run") -> Path:
        run = tmp_path / name
        run.mkdir(parents=True)
        for relative in images:
            (run / relative).parent.mkdir(parents=True, exist_ok=True)
            (run / relative).write_bytes(tiny_png())
        (run / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in events), encoding="utf-8")
        if summary is not None:
            (run / "summary.json").write_text(json.dumps(summary), encoding="utf-8")
        return run

    return write


@pytest.fixture
def self_contained() -> Callable[[str], _Checker]:
    """The page check (:func:`check_self_contained`)."""
    return check_self_contained


@pytest.fixture
def png() -> Callable[..., bytes]:
    """The tiny PNG maker (:func:`tiny_png`)."""
    return tiny_png
