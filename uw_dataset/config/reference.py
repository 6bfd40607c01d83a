# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""``reference:`` -- what the vehicle's controller follows: waypoints or a velocity file.

``kind: waypoints`` (the default) is the thesis's waypoint handover. ``kind: velocity``
follows a body-velocity setpoint held from each row of ``file`` (a pilot.csv, as the
``teleop_bridge`` node records it) from the first waypoint on; the file's SHA-256 is
kept in the resolved scenario, so a changed file is noticed rather than silently
simulated.
"""
from __future__ import annotations

import dataclasses
import hashlib
from pathlib import Path
from typing import Any

from uw_dataset.config.reader import Section
from uw_dataset.errors import ConfigError

__all__ = ['ReferenceConfig', 'parse_reference', 'reference_to_dict']

REFERENCE_KINDS = ('waypoints', 'velocity')


@dataclasses.dataclass(frozen=True)
class ReferenceConfig:
    """A velocity reference: the pilot file (absolute path) and its SHA-256.

    Without a file the reference is live only: the vehicle node takes its setpoints
    from the teleop bridge; the offline ``simulate`` needs the file.
    """

    kind: str
    file: str | None = None
    sha256: str | None = None


def _digest(path: Path, where: str) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except FileNotFoundError:
        raise ConfigError(f'{where}: {path}: no such file') from None
    except OSError as exc:
        raise ConfigError(f'{where}: {path}: cannot read: {exc.strerror or exc}') from None


def parse_reference(sec: Section) -> ReferenceConfig | None:
    """Parse ``reference:``; None for waypoints (the default, as before)."""
    kind = sec.string('kind', 'waypoints', choices=REFERENCE_KINDS)
    if kind == 'waypoints':
        sec.finish()
        return None
    raw = sec.raw('file', None, kind='string')
    if raw is None:
        sec.finish()
        return ReferenceConfig(kind=kind)
    if not isinstance(raw, str) or not raw:
        raise sec.error(f'expected a file name, got {raw!r}', 'file')
    path = Path(raw)
    if not path.is_absolute():
        # relative to the scenario file (its directory), like every other file name
        if sec.source not in ('', '<scenario>'):
            path = Path(sec.source).parent / path
    path = path.resolve()
    where = f'{sec.source}: {sec.field("file")}'
    digest = _digest(path, where)
    given = sec.raw('sha256', None, kind='string')
    sec.finish()
    if given is not None and given != digest:
        raise ConfigError(f'{where}: {path} changed since this scenario was resolved '
                          f'(sha256 {digest[:12]}..., expected {str(given)[:12]}...)')
    return ReferenceConfig(kind=kind, file=str(path), sha256=digest)


def reference_to_dict(ref: ReferenceConfig) -> dict[str, Any]:
    """Return the resolved form of a velocity reference."""
    if ref.file is None:
        return {'kind': ref.kind}
    return {'kind': ref.kind, 'file': ref.file, 'sha256': ref.sha256}
