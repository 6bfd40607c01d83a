# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Where everything lives under a dataset folder OUT: each name spelled once, here.

Every module that reads or writes under OUT asks a :class:`DatasetLayout` for the
path (test/test_layout.py fails when one of these names is spelled elsewhere).
Standard library and ``uw_dataset.base`` only, so any layer above ``io`` may import it
(the codecs in ``io`` take their paths as arguments).

::

    OUT/scenario.resolved.yaml   the scenario with every default filled in (written last)
    OUT/simulation_summary.yaml  what the simulation did
    OUT/trajectory.csv           the VCS at sim rate (vehicle 0; others trajectory_veh<id>.csv)
    OUT/waypoint_events.csv      handovers (vehicle 0; others waypoint_events_veh<id>.csv)
    OUT/mav<id>/                 the EuRoC folder of vehicle <id> (kalibr/ inside)
    OUT/tum/  OUT/thesis/        TUM trajectories, the thesis's own CSVs
    OUT/scene/                   the world: scene.blend, scene.ply, objects.csv, markers.csv
    OUT/render/                  job.json, worker/<camera>/<stamp>.* frames, manifest.json
    OUT/frames/                  the thesis-named links to the exported images
    OUT/bag/  OUT/euroc/         the rosbag2 (MCAP) bag; the EuRoC folder `live` exports
    OUT/plots/  OUT/report/      PNG plots; report.md
    OUT/evaluation/              scores of trajectory estimates (``evaluate``)
    OUT/reconstruction/          COLMAP models of the images, scored (``reconstruct``)
    OUT/estimators/<stack>/      a VIO stack's calibration and settings (``estimator-config``)
    OUT/variants/<name>/         the run under other conditions (``generate --variants``)
    OUT/pilot.csv  OUT/pilot.yaml  a piloted run (``teleop_bridge``): setpoints, replay scenario
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from uw_dataset.base.naming import MAV_GLOB, mav_name

__all__ = ['DatasetLayout', 'mav_name', 'render_key', 'SCENE_BLEND', 'SCENE_MESH',
           'SCENE_OBJECTS', 'SCENE_VEGETATION', 'ATTEMPTS_LOG', 'MANIFEST']

RESOLVED_FILE = 'scenario.resolved.yaml'
# files the Blender side writes into the folder it is given (OUT/scene, OUT/render)
SCENE_BLEND, SCENE_MESH, SCENE_OBJECTS = 'scene.blend', 'scene.ply', 'objects.csv'
SCENE_VEGETATION = 'vegetation.csv'
ATTEMPTS_LOG, MANIFEST = 'attempts.log', 'manifest.json'


def render_key(vehicle_id: str, sensor: str) -> str:
    """``mav<id>_<sensor>``: a camera or lamp of one vehicle in the render job."""
    return f'{mav_name(vehicle_id)}_{sensor}'


@dataclass(frozen=True)
class DatasetLayout:
    """The paths of one dataset folder."""

    root: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, 'root', Path(self.root))

    # -- simulation ----------------------------------------------------------------------
    @property
    def resolved(self) -> Path:
        """The resolved scenario; its presence marks a finished simulation."""
        return self.root / RESOLVED_FILE

    @property
    def summary(self) -> Path:
        """``simulation_summary.yaml``."""
        return self.root / 'simulation_summary.yaml'

    def trajectory(self, vehicle_id: str, index: int = 0) -> Path:
        """Return the VCS trajectory of the ``index``-th vehicle."""
        name = 'trajectory.csv' if index == 0 else f'trajectory_veh{vehicle_id}.csv'
        return self.root / name

    def events(self, vehicle_id: str, index: int = 0) -> Path:
        """Return the waypoint handover events of the ``index``-th vehicle."""
        return self.root / ('waypoint_events.csv' if index == 0
                            else f'waypoint_events_veh{vehicle_id}.csv')

    def pilot(self, vehicle_id: str, index: int = 0) -> Path:
        """Return the piloted setpoints the teleop bridge records for a vehicle."""
        return self.root / ('pilot.csv' if index == 0 else f'pilot_veh{vehicle_id}.csv')

    def pilot_scenario(self, vehicle_id: str = '0', index: int = 0) -> Path:
        """Return the scenario replaying a vehicle's piloted run offline (its pilot file)."""
        return self.root / ('pilot.yaml' if index == 0 else f'pilot_veh{vehicle_id}.yaml')

    def mav(self, vehicle_id: str) -> Path:
        """Return the vehicle's EuRoC folder."""
        return self.root / mav_name(vehicle_id)

    def mav_folders(self) -> list[Path]:
        """Every ``mav*`` folder present."""
        return sorted(p for p in self.root.glob(MAV_GLOB) if p.is_dir())

    def estimators(self, stack: str) -> Path:
        """Return the default folder of a VIO stack's files (``estimator-config``)."""
        return self.root / 'estimators' / stack

    def kalibr(self, vehicle_id: str) -> Path:
        """Return the vehicle's Kalibr yaml folder."""
        return self.mav(vehicle_id) / 'kalibr'

    def calibration_target(self, vehicle_id: str) -> Path:
        """Kalibr's target file of a calibration sequence (``kalibr/checkerboard.yaml``)."""
        return self.kalibr(vehicle_id) / 'checkerboard.yaml'

    def tum(self, vehicle_id: str, sensor: str, *, relative: bool = False) -> Path:
        """Return the TUM trajectory of a sensor (``relative``: to the vehicle's start pose)."""
        suffix = '_ref' if relative else ''
        return self.tum_dir / f'{render_key(vehicle_id, sensor)}{suffix}.txt'

    @property
    def tum_dir(self) -> Path:
        """TUM trajectories of every sensor."""
        return self.root / 'tum'

    @property
    def thesis_dir(self) -> Path:
        """The thesis's own CSVs."""
        return self.root / 'thesis'

    def variant(self, name: str) -> Path:
        """Return the folder of one condition variant, made by generate --variants."""
        return self.root / 'variants' / name

    def thesis(self, sequence_id: str, vehicle_id: str, sensor: str, suffix: str = '') -> Path:
        """Return a thesis-format CSV (``seq<seq>_veh<id>_<sensor><suffix>.csv``)."""
        return self.thesis_dir / f'seq{sequence_id}_veh{vehicle_id}_{sensor}{suffix}.csv'

    # -- the world -----------------------------------------------------------------------
    @property
    def scene(self) -> Path:
        """The world's folder."""
        return self.root / 'scene'

    @property
    def scene_blend(self) -> Path:
        """The Blender scene."""
        return self.scene / SCENE_BLEND

    @property
    def scene_files(self) -> tuple[Path, ...]:
        """The files of a built world."""
        return (self.scene_blend, self.scene_mesh, self.objects, self.markers)

    @property
    def scene_record(self) -> Path:
        """``scene.json``: fingerprint and statistics of the built world."""
        return self.scene / 'scene.json'

    @property
    def scene_job(self) -> Path:
        """The scene builder's job file."""
        return self.scene / 'scene_job.json'

    @property
    def scene_mesh(self) -> Path:
        """The world as one PLY mesh."""
        return self.scene / SCENE_MESH

    @property
    def objects(self) -> Path:
        """``objects.csv``: every placed object."""
        return self.scene / SCENE_OBJECTS

    @property
    def markers(self) -> Path:
        """``markers.csv``: the ArUco corners in the world."""
        return self.scene / 'markers.csv'

    def checkerboard(self, name: str) -> Path:
        """``checkerboard_<name>.csv``: a checkerboard's inner corners (world and board)."""
        return self.scene / f'checkerboard_{name}.csv'

    @property
    def vegetation(self) -> Path:
        """``vegetation.csv``: every blade and its sway (written only with vegetation)."""
        return self.scene / SCENE_VEGETATION

    @property
    def water(self) -> Path:
        """``water.json``: the turbidity field exactly (written only when there is one)."""
        return self.scene / 'water.json'

    def platform_texture(self, name: str) -> Path:
        """Return the texture of a marker platform."""
        return self.scene / f'{name}.png'

    # -- rendering -----------------------------------------------------------------------
    @property
    def render(self) -> Path:
        """The render folder."""
        return self.root / 'render'

    @property
    def render_job(self) -> Path:
        """The render job (render/job.py)."""
        return self.render / 'job.json'

    def shard_job(self, k: int, n: int) -> Path:
        """Return the job of shard ``k`` of ``n``."""
        return self.render / f'job.shard-{k}-of-{n}.json'

    @property
    def probe_job(self) -> Path:
        """The one-frame job that measures the render time."""
        return self.render / 'job.probe.json'

    @property
    def observed_surface(self) -> Path:
        """The union of the surface every rendered frame saw (pipeline/observed.py)."""
        return self.scene / 'observed.ply'

    @property
    def frames_raw(self) -> Path:
        """The worker's output: ``<camera>/<stamp>.<kind>`` (render/job.py frame_files)."""
        return self.render / 'worker'

    @property
    def manifest(self) -> Path:
        """The Dask run's manifest."""
        return self.render / MANIFEST

    @property
    def attempts_log(self) -> Path:
        """One line per Dask render attempt."""
        return self.render / ATTEMPTS_LOG

    @property
    def export_lock(self) -> Path:
        """Held while the rendered frames are exported (shards finishing together)."""
        return self.render / 'export.lock'

    @property
    def frames(self) -> Path:
        """The thesis-named image links."""
        return self.root / 'frames'

    # -- products ------------------------------------------------------------------------
    @property
    def bag(self) -> Path:
        """The rosbag2 bag."""
        return self.root / 'bag'

    @property
    def bag_metadata(self) -> Path:
        """The bag's ``metadata.yaml``."""
        return self.bag / 'metadata.yaml'

    def incomplete_bag(self) -> Path:
        """Return a free name for the bag of a recording stopped before its end."""
        path, n = self.root / 'bag.incomplete', 1
        while path.exists():
            path, n = self.root / f'bag.incomplete.{n}', n + 1
        return path

    @property
    def euroc(self) -> Path:
        """The EuRoC folder ``live`` exports from its bag."""
        return self.root / 'euroc'

    @property
    def plots(self) -> Path:
        """The plots folder."""
        return self.root / 'plots'

    @property
    def report(self) -> Path:
        """The report folder."""
        return self.root / 'report'

    @property
    def report_md(self) -> Path:
        """The report."""
        return self.report / 'report.md'

    def reconstruction(self, name: str) -> Path:
        """Return the work folder of one COLMAP run; its record is the same path + .json."""
        return self.root / 'reconstruction' / name

    def evaluation(self, name: str) -> Path:
        """Return the evaluation record of an estimate (its plot: the same with .png)."""
        return self.root / 'evaluation' / f'{name}.json'
