# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The render job: what the pipeline hands the Blender-side worker, as a typed schema.

One JSON file per job (``OUT/render/job.json``), written by the pipeline
(pipeline/render.py) and read by the worker (render/worker.py), the Dask runner
(render/dask_render.py) and the export. This module also owns the frame file names,
the per-frame completion record and the worker's stdout protocol, so that writer
and readers cannot drift apart. Standard library only: it runs inside Blender.

Unknown keys are errors naming the key (``settings.sampels: unknown key``): a
misspelt setting must not fall back to its default. Adding a render setting is a
field on :class:`Settings` and its use in the worker; it is then settable from the
command line as ``--set NAME=VALUE`` and, left at its default, changes no job's
fingerprint (defaults are left out of the JSON).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import re
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union

from uw_dataset.base.untrusted import JOB_LIMITS, LimitError, check_json_shape, load_json_file

__all__ = ['JOB_VERSION', 'JobError', 'Camera', 'Shutter', 'Light', 'ImagePlane', 'Frame',
           'MotionKey', 'Settings',
           'MarineSnow', 'SNOW_KINDS',
           'RenderJob', 'SceneJob', 'FrameRecord', 'FRAME_KINDS', 'frame_files', 'is_done',
           'fingerprint', 'setting_from_text', 'pending_frames', 'ProtocolLine', 'parse_line',
           'frame_line',
           'scene_line', 'served_line', 'failed_line', 'READY_LINE']

JOB_VERSION = 1
# the files of one rendered frame, ``<stamp>.<kind>`` (render/worker.py says what each holds)
FRAME_KINDS = ('A.exr', 'A.png', 'passes.exr', 'B.exr', 'B.png', 'positions.npy',
               'normals.npy', 'shadow.npy')
# and with marine snow: the particle mask (type H) and the first-hit depth with particles (I)
SNOW_KINDS = ('snow.npy', 'snowdepth.npy')


class JobError(ValueError):
    """The job file is missing, malformed or inconsistent."""


@dataclass
class Shutter:
    """A camera that moves while it exposes: Cycles motion blur over ``interval_s``.

    ``interval_s`` spans the first row's exposure start to the last row's end;
    ``rolling_duration`` is one row's exposure as a fraction of it (Cycles'
    rolling_shutter_duration; rows top to bottom) when ``rolling``.
    """

    interval_s: float
    rolling: bool = False
    rolling_duration: float = 1.0
    curve: list[float] | None = None     # shutter opening over the interval (None: a box)


@dataclass
class PortGlass:
    """A camera's housing port (config/camera_port.py's Port, as the job carries it)."""

    type: str
    thickness_m: float
    glass_ior: float
    water_ior: float
    air_gap_m: float = 0.02
    tilt_rad: list[float] = field(default_factory=lambda: [0.0, 0.0])
    radius_m: float = 0.05
    decentring_m: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class Camera:
    """Optics and resolution of one camera."""

    lens_mm: float
    sensor_width_mm: float
    width: int
    height: int
    f_stop: float | None = None
    focus_distance_m: float | None = None
    shutter: Shutter | None = None
    port: PortGlass | None = None

    @property
    def focal_px(self) -> float:
        """The focal length in pixels (Blender's horizontal sensor fit)."""
        return self.lens_mm / self.sensor_width_mm * self.width


@dataclass
class Light:
    """A vehicle spotlight (posed per frame by :attr:`Frame.lights`)."""

    power_w: float
    spot_angle_rad: float
    blend: float
    radius_m: float
    color: list[float]
    beam_angle_rad: float | None = None     # a smooth cos^m beam instead (render/lamp_beam.py)


@dataclass
class ImagePlane:
    """A textured square added to the scene (e.g. an ArUco platform)."""

    kind: str
    name: str
    image: str
    size_m: float
    matrix_world: list[list[float]]


@dataclass
class Frame:
    """One image to render: camera pose (optical frame in the world) and lamp poses."""

    camera: str
    stamp_ns: int
    rotation_world_optical: list[list[float]]
    position_m: list[float]
    lights: dict[str, list[list[float]]] = field(default_factory=dict)
    motion: list[MotionKey] | None = None   # with a Shutter: the poses over its interval


@dataclass
class MotionKey:
    """The camera (Blender matrix) and lamp poses at ``t_s`` from the interval's centre.

    The frame's own pose is the one at its stamp.
    """

    t_s: float
    camera: list[list[float]]
    lights: dict[str, list[list[float]]] = field(default_factory=dict)


@dataclass
class MarineSnow:
    """The marine snow particle field (render/snow.py; the scenario's ``scene.marine_snow``)."""

    density_per_m3: float
    radius_m: list[float]                   # [smallest, largest]
    size_exponent: float                    # n(r) ~ r^-size_exponent
    flake_fraction: float
    drift_m_s: list[float]                  # the current plus the sinking speed
    turbulence_m: float
    turbulence_period_s: float
    range_m: float                          # particles are placed this far from a camera
    seed: int
    color: list[float]
    translucency: float
    first_hit_depth: bool = False           # also render depth including the particles


_ALWAYS = ('preset', 'samples', 'device', 'seed', 'deterministic')


@dataclass
class Settings:
    """How Cycles renders (render/presets.py for the presets).

    ``cycles`` / ``world_cycles``: any scene / world Cycles property by name.
    """

    preset: str = 'balanced'
    samples: int | None = None
    device: str = 'CPU'
    seed: int = 0
    deterministic: bool = False
    uniform_samples: int | None = None      # samples of the uniformly lit B (None: preset's)
    denoise_guiding: str | None = None      # a key of presets.DENOISE_GUIDING
    denoise_split: bool | None = None       # None: as the preset
    denoise: bool | None = None             # None: as the preset
    view_transform: str = 'Standard'
    exposure_ev: float = 0.0                # exposure of the 8-bit PNGs (the EXRs stay linear)
    persistent_data: bool = False           # keep the scene synced between renders
    cycles: dict[str, Any] = field(default_factory=dict)
    world_cycles: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(cls, data: Any, where: str = 'settings') -> Settings:
        """Parse settings; :class:`JobError` names the first bad key."""
        return _parse(cls, data, where)

    def to_dict(self) -> dict[str, Any]:
        """Return the JSON form: the five core settings always, the others only where set."""
        defaults = Settings()
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name in _ALWAYS or getattr(self, f.name) != getattr(defaults, f.name)}


@dataclass
class RenderJob:
    """Everything one render job is: scene, settings, cameras, lamps, frames."""

    scene_blend: str
    output_dir: str
    cameras: dict[str, Camera]
    frames: list[Frame]
    settings: Settings = field(default_factory=Settings)
    lights: dict[str, Light] = field(default_factory=dict)
    objects: list[ImagePlane] = field(default_factory=list)
    snow: MarineSnow | None = None
    fingerprint: str = ''
    shard: list[int] | None = None          # [K, N]: frames K, K+N, ... only
    version: int = JOB_VERSION

    def to_dict(self) -> dict[str, Any]:
        """Return the JSON form (settings at their defaults left out)."""
        out = _plain(self)
        _drop_unset(out)
        out['lights'] = _plain_lights(self.lights)
        out['settings'] = self.settings.to_dict()
        for key in ('shard', 'snow'):           # absent unless set: older jobs' bytes
            if out[key] is None:
                del out[key]
        return out

    def to_json(self) -> str:
        """Serialise (the job file's text)."""
        return json.dumps(self.to_dict(), indent=1)

    @classmethod
    def from_dict(cls, data: Any, where: str = 'job') -> RenderJob:
        """Parse and check a job; :class:`JobError` names the first bad key."""
        job = _parse(cls, data, where)
        if job.version != JOB_VERSION:
            raise JobError(f'{where}: version {job.version} is not {JOB_VERSION} (written by '
                           'another uw_dataset; rerun the render command)')
        for i, frame in enumerate(job.frames):
            if frame.camera not in job.cameras:
                raise JobError(f'{where}: frames[{i}].camera {frame.camera!r} not in cameras')
        for i, obj in enumerate(job.objects):
            if obj.kind != 'image_plane':
                raise JobError(f'{where}: objects[{i}].kind: unknown kind {obj.kind!r}')
        if job.shard is not None and not (len(job.shard) == 2 and 0 <= job.shard[0]
                                          < job.shard[1]):
            raise JobError(f'{where}: shard {job.shard}: expected [K, N] with 0 <= K < N')
        return job

    @classmethod
    def load(cls, path: Path) -> RenderJob:
        """Read a job file."""
        try:
            data = load_json_file(Path(path), JOB_LIMITS)
        except FileNotFoundError:
            raise JobError(f'{path}: no such job file') from None
        except LimitError as exc:
            raise JobError(f'{path}: past the input limits: {exc}') from None
        except OSError as exc:
            raise JobError(f'{path}: cannot read: {exc.strerror or exc}') from None
        except ValueError as exc:
            raise JobError(f'{path}: malformed JSON: {exc}') from None
        return cls.from_dict(data, str(path))

    def identity(self, scene_id: str, preset_revision: int | None) -> dict[str, Any]:
        """Return what the frames depend on (not where they go, not the device)."""
        plain = {'cameras': _plain(self.cameras), 'frames': _plain(self.frames)}
        _drop_unset(plain)
        out = {**plain, 'lights': _plain_lights(self.lights), 'objects': _plain(self.objects),
               'scene': scene_id,
               'settings': {k: v for k, v in self.settings.to_dict().items() if k != 'device'}}
        if self.snow is not None:
            out['snow'] = _plain(self.snow)
        if preset_revision is not None:     # a changed preset: its old frames are not mixed in
            out['preset_revision'] = preset_revision
        return out

    def mine(self) -> list[int]:
        """Return the indices of the frames this job (or its shard) renders."""
        k, n = self.shard or (0, 1)
        return list(range(k, len(self.frames), n))


@dataclass
class SceneJob:
    """What the scene builder (render/scene_builder.py) builds: ``OUT/scene/scene_job.json``."""

    scene: dict[str, Any]                   # the resolved ``scene:`` mapping
    seed: int
    output_dir: str
    paths: list[list[list[float]]] = field(default_factory=list)   # waypoints per vehicle
    textures: dict[str, str] = field(default_factory=dict)        # platform name -> PNG
    version: int = JOB_VERSION

    def to_json(self) -> str:
        """Serialise (the job file's text)."""
        return json.dumps(_plain(self), indent=1)

    @classmethod
    def load(cls, path: Path) -> SceneJob:
        """Read a scene job file."""
        try:
            data = load_json_file(Path(path), JOB_LIMITS)
        except (OSError, ValueError) as exc:      # LimitError is a ValueError
            raise JobError(f'{path}: cannot read job: {exc}') from None
        job = _parse(cls, data, str(path))
        if job.version != JOB_VERSION:
            raise JobError(f'{path}: version {job.version} is not {JOB_VERSION}')
        return job


def fingerprint(data: Any) -> str:
    """SHA-256 of a JSON-able value (keys sorted)."""
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def setting_from_text(text: str) -> tuple[str, Any]:
    """``NAME=VALUE`` (``--set``) -> (name, value typed by :class:`Settings`)."""
    name, sep, raw = text.partition('=')
    known = {f.name: f for f in dataclasses.fields(Settings)}
    if not sep or name not in known or name in _ALWAYS:
        settable = sorted(set(known) - set(_ALWAYS))
        shown = text if len(text) <= 80 else text[:80] + '...'
        raise JobError(f'--set {shown}: expected NAME=VALUE with NAME one of '
                       f'{", ".join(settable)}')
    try:
        check_json_shape(raw, JOB_LIMITS)
        value = json.loads(raw)
    except LimitError as exc:
        raise JobError(f'--set {name}: past the input limits: {exc}') from None
    except ValueError:
        value = raw                         # a bare word: a string
    hints = typing.get_type_hints(Settings)
    return name, _convert(value, hints[name], f'--set {name}')


# -- completion records and file names ---------------------------------------------------
def frame_files(output_dir: Path, camera: str, stamp_ns: int) -> dict[str, Path]:
    """Return the final paths of one frame's outputs (completion record under "done").

    The snow kinds (:data:`SNOW_KINDS`) exist only for jobs with marine snow.
    """
    folder = Path(output_dir) / camera
    files = {kind: folder / f'{stamp_ns}.{kind}' for kind in FRAME_KINDS + SNOW_KINDS}
    files['done'] = folder / f'{stamp_ns}.done.json'
    return files


@dataclass
class FrameRecord:
    """``<stamp>.done.json``: the frame is complete once this exists with all its files."""

    stamp_ns: int
    camera: str
    seconds: float
    stage_seconds: dict[str, float]
    writer: str
    files: list[str]

    def to_json(self) -> str:
        """Serialise (the record file's text)."""
        return json.dumps(dataclasses.asdict(self))

    @classmethod
    def read(cls, path: Path) -> FrameRecord | None:
        """Return the record at ``path``, or None where it is missing or unreadable."""
        try:
            return _parse(cls, load_json_file(Path(path), JOB_LIMITS), str(path))
        except (OSError, ValueError):
            return None


def pending_frames(frames_dir: Path, job: RenderJob,
                   indices: list[int] | None = None) -> list[int]:
    """Return the indices of the job's frames (or ``indices``) not complete in ``frames_dir``."""
    indices = list(range(len(job.frames))) if indices is None else indices
    return [i for i in indices if not is_done(frame_files(frames_dir, job.frames[i].camera,
                                                          job.frames[i].stamp_ns))]


def is_done(files: dict[str, Path]) -> bool:
    """Tell whether a frame is done: its record and every file it lists exist.

    Only the record's ``files`` matter here (records of older versions count too).
    """
    try:
        record = load_json_file(files['done'], JOB_LIMITS)
    except (OSError, ValueError):
        return False
    listed = record.get('files', []) if isinstance(record, dict) else None
    return isinstance(listed, list) and all(Path(p).exists() for p in listed)


# -- the worker's stdout protocol ---------------------------------------------------------
# one line per event, ``uw_dataset: <event> ...``; Blender's own log lines pass through
@dataclass
class ProtocolLine:
    """One parsed protocol line: ``event`` and its fields."""

    event: str          # frame | scene | device | ready | served | failed
    fields: dict[str, Any]


_PREFIX = 'uw_dataset: '


def frame_line(done: int, total: int, camera: str, stamp_ns: int, seconds: float) -> str:
    """Return the line the worker prints per rendered frame."""
    return f'{_PREFIX}frame {done}/{total} {camera} stamp={stamp_ns} {seconds:.2f} s'


def scene_line(stats: dict[str, Any]) -> str:
    """Return the line the scene builder prints with its statistics."""
    return f'{_PREFIX}scene {json.dumps(stats)}'


def served_line(index: int, seconds: float | None) -> str:
    """Return the serving worker's reply: rendered (seconds) or already done (None)."""
    return f'{_PREFIX}served {index} {-1.0 if seconds is None else seconds:.3f}'


def failed_line(index: int, error: str) -> str:
    """Return the serving worker's reply for a frame that failed."""
    return f'{_PREFIX}failed {index} {error}'


READY_LINE = f'{_PREFIX}ready'
_FRAME = re.compile(r'frame (\d+)/(\d+) (\S+) stamp=(-?\d+) ([\d.]+) s')


def parse_line(line: str) -> ProtocolLine | None:
    """Parse a protocol line; None for any other output (Blender's log)."""
    if not line.startswith(_PREFIX):
        return None
    event, _, rest = line[len(_PREFIX):].rstrip('\n').partition(' ')
    if event == 'frame' and (m := _FRAME.fullmatch(f'frame {rest}')):
        return ProtocolLine('frame', {'done': int(m[1]), 'total': int(m[2]), 'camera': m[3],
                                      'stamp_ns': int(m[4]), 'seconds': float(m[5])})
    if event == 'scene':
        return ProtocolLine('scene', json.loads(rest))
    if event == 'served':
        index, seconds = rest.split()[:2]
        value = float(seconds)
        return ProtocolLine('served', {'index': int(index),
                                       'seconds': None if value < 0 else value})
    if event == 'failed':
        index, _, error = rest.partition(' ')
        return ProtocolLine('failed', {'index': int(index), 'error': error})
    if event in ('ready', 'device'):
        return ProtocolLine(event, {'value': rest})
    return None


# -- the typed (de)serialiser --------------------------------------------------------------
def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _plain_lights(lights: dict[str, Light]) -> dict[str, Any]:
    """Return the lamps, a cone lamp without ``beam_angle_rad`` (jobs' bytes before it)."""
    out = _plain(lights)
    for lamp in out.values():
        if lamp['beam_angle_rad'] is None:
            del lamp['beam_angle_rad']
    return out


def _drop_unset(out: dict[str, Any]) -> None:
    """Leave out the shutter, its curve and motion keys where unset (jobs' bytes before them)."""
    for camera in out['cameras'].values():
        if camera.get('shutter', 0) is None:
            del camera['shutter']
        elif camera.get('shutter') and camera['shutter'].get('curve', 0) is None:
            del camera['shutter']['curve']
        if camera.get('port', 0) is None:
            del camera['port']
    for frame in out['frames']:
        if frame.get('motion', 0) is None:
            del frame['motion']


def _parse(cls: Any, data: Any, where: str) -> Any:
    if not isinstance(data, dict):
        raise JobError(f'{where}: expected a mapping, got {type(data).__name__}')
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in data:
        if key not in fields:
            raise JobError(f'{where}.{key}: unknown key (expected one of '
                           f'{", ".join(fields)})')
    values = {}
    for name, f in fields.items():
        if name in data:
            values[name] = _convert(data[name], hints[name], f'{where}.{name}')
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise JobError(f'{where}: missing key {name!r}')
    return cls(**values)


def _convert(value: Any, hint: Any, where: str) -> Any:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is Any:
        return value
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        return _convert(value, next(a for a in args if a is not type(None)), where)
    if dataclasses.is_dataclass(hint):
        return _parse(hint, value, where)
    if origin is list:
        if not isinstance(value, list):
            raise JobError(f'{where}: expected a list, got {value!r:.60}')
        return [_convert(v, args[0], f'{where}[{i}]') for i, v in enumerate(value)]
    if origin is dict:
        if not isinstance(value, dict):
            raise JobError(f'{where}: expected a mapping, got {value!r:.60}')
        return {k: _convert(v, args[1], f'{where}.{k}') for k, v in value.items()}
    wanted = {float: (int, float), int: (int,), bool: (bool,), str: (str,)}[hint]
    if isinstance(value, bool) and hint is not bool or not isinstance(value, wanted):
        raise JobError(f'{where}: expected {hint.__name__}, got {value!r:.60}')
    return value
