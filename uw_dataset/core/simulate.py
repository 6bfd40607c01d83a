# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""The vehicle control system in closed loop: scenario -> trajectory at sim rate.

Integration: each DOF's closed loop z = [s, ds, v1, u] is linear while v1 is
inside its limits and while it is held at a limit, so both modes are propagated
with their exact matrix exponential over one sim step (no truncation error; the
only approximation is that the reference, and a change of saturation mode, take
effect at sim-step boundaries -- the controller is digital at f_sim, like the
thesis's own per-timestep update). A fixed-step Runge-Kutta method would add
truncation error and cost more per step for no gain on a linear system.

The loop runs in numba-compiled code in chunks, so a progress callback can be
called between chunks.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Callable

import numpy as np
from numpy.typing import NDArray
from numba import njit

from uw_dataset.config.fossen import FossenConfig
from uw_dataset.config.scenario import Scenario
from uw_dataset.core import waypoints as wp
from uw_dataset.core.controller import ControllerDesign, discretise_axes
from uw_dataset.core.fossen import FossenModel
from uw_dataset.core.fossen_dynamics import restoring
from uw_dataset.core.fossen_control import FossenDesign
from uw_dataset.core.fossen_loop import chunk_scratch, run_fossen_chunk
from uw_dataset.core.vehicle import ThesisModel
from uw_dataset.core.pilot import read_pilot
from uw_dataset.core.reference import VelocityReference
from uw_dataset.base.rotations import euler_xyz_matrix
from uw_dataset.errors import ConfigError
from uw_dataset.core.system import System, build_system
from uw_dataset.base.timebase import stamps_ns

FloatArray = NDArray[np.float64]      # (the annotations of this module)
IntArray = NDArray[np.int64]

__all__ = ['TRAJECTORY_COLUMNS', 'WaypointEvent', 'Trajectory', 'ThesisStepper',
           'FossenStepper', 'make_stepper', 'simulate', 'simulate_all', 'build_system']

TRAJECTORY_COLUMNS = (
    't_ns',
    's_x', 's_y', 's_z', 'theta_x', 'theta_y', 'theta_z',
    'ds_x', 'ds_y', 'ds_z', 'dtheta_x', 'dtheta_y', 'dtheta_z',
    'dds_x', 'dds_y', 'dds_z', 'ddtheta_x', 'ddtheta_y', 'ddtheta_z',
    'u_x', 'u_y', 'u_z', 'tau_x', 'tau_y', 'tau_z',
)

_CHUNK_STEPS = 50_000
# Fields of the integer simulation state vector.
_K_END = 0
_N_EVENTS = 1
_DONE = 2


@dataclasses.dataclass(frozen=True)
class WaypointEvent:
    """A waypoint handed over (or the last one reached) at ``stamp_ns``."""

    stamp_ns: int
    waypoint_index: int
    reason: str


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """Vehicle states at sim rate, world frame.

    Attributes:
        stamps_ns: (N,) int64 sim time of each sample.
        data: (N, 24) float64 in the column order of TRAJECTORY_COLUMNS[1:]:
            pose (m, rad), its rates, its second derivatives, forces (N), torques (N m).
        events: Waypoint handovers in time order.
        last_waypoint_reached: Whether the last waypoint came within its threshold.
        end_reason: 'last_waypoint' (ended hold_s after reaching it) or 'duration'.
        sim_hz: Sample rate.
    """

    stamps_ns: IntArray
    data: FloatArray
    events: tuple[WaypointEvent, ...]
    last_waypoint_reached: bool
    end_reason: str
    sim_hz: int

    @property
    def pose(self) -> FloatArray:
        """(N, 6) s_x, s_y, s_z (m), theta_x, theta_y, theta_z (rad)."""
        return self.data[:, 0:6]

    @property
    def rate(self) -> FloatArray:
        """(N, 6) first derivatives of the pose."""
        return self.data[:, 6:12]

    @property
    def accel(self) -> FloatArray:
        """(N, 6) second derivatives of the pose."""
        return self.data[:, 12:18]

    @property
    def inputs(self) -> FloatArray:
        """(N, 6) u_x, u_y, u_z (N), tau_x, tau_y, tau_z (N m)."""
        return self.data[:, 18:24]


@njit(cache=True)
def _step_axes(z: FloatArray, mode: IntArray, ref: FloatArray, phi_free: FloatArray,
               gam_free: FloatArray, phi_sat: FloatArray, k_pos: FloatArray, k_vel: FloatArray,
               p_ref: FloatArray, lam: FloatArray, v1_max: FloatArray, znew: FloatArray) -> None:
    """Advance every axis's state z[i] one step towards ``ref`` (free or saturated v1)."""
    for i in range(6):
        if mode[i] == 0:
            for r in range(4):
                acc = gam_free[i, r] * ref[i]
                for c in range(4):
                    acc += phi_free[i, r, c] * z[i, c]
                znew[r] = acc
            if znew[2] > v1_max[i]:
                znew[2] = v1_max[i]
                mode[i] = 1
            elif znew[2] < -v1_max[i]:
                znew[2] = -v1_max[i]
                mode[i] = -1
        else:
            for r in range(4):
                acc = 0.0
                for c in range(4):
                    acc += phi_sat[i, r, c] * z[i, c]
                znew[r] = acc
            v0 = p_ref[i] * ref[i] - k_pos[i] * znew[0] - k_vel[i] * znew[1]
            v1_rate = lam[i] * znew[2] + v0
            if (mode[i] == 1 and v1_rate < 0.0) or (mode[i] == -1 and v1_rate > 0.0):
                mode[i] = 0
        for r in range(4):
            z[i, r] = znew[r]


@njit(cache=True)
def _run_chunk(k_first: int, k_limit: int, z: FloatArray, mode: IntArray, hstate: IntArray,
               sstate: IntArray, waypoints: FloatArray, thresholds: FloatArray, soft: bool,
               degree: int, use_distance: bool, end_at_last: bool, hold_steps: int, use_ref: bool,
               ref_pose: FloatArray, phi_free: FloatArray, gam_free: FloatArray,
               phi_sat: FloatArray, k_pos: FloatArray, k_vel: FloatArray, p_ref: FloatArray,
               lam: FloatArray, v1_max: FloatArray, damping: FloatArray, gain: FloatArray,
               out: FloatArray, k_base: int, ev_k: IntArray, ev_index: IntArray,
               ev_reason: IntArray) -> int:
    pose = np.empty(6)
    ref = np.empty(6)
    znew = np.empty(4)
    k = k_first
    while k < k_limit:
        for i in range(6):
            pose[i] = z[i, 0]
        before = hstate[wp.ACTIVE]
        reason = 0 if use_ref else wp.handover(waypoints, thresholds, use_distance, pose,
                                               hstate)
        if reason != 0:
            n = sstate[_N_EVENTS]
            ev_k[n] = k
            ev_index[n] = before
            ev_reason[n] = reason
            sstate[_N_EVENTS] = n + 1
            if reason == wp.REASON_FINAL and end_at_last:
                sstate[_K_END] = min(sstate[_K_END], k + hold_steps)
        for i in range(6):
            out[k - k_base, i] = z[i, 0]
            out[k - k_base, 6 + i] = z[i, 1]
            out[k - k_base, 12 + i] = damping[i] * z[i, 1] + gain[i] * z[i, 3]
            out[k - k_base, 18 + i] = z[i, 3]
        if k >= sstate[_K_END]:
            sstate[_DONE] = 1
            return k + 1
        active = hstate[wp.ACTIVE]
        if use_ref:
            for i in range(6):
                ref[i] = ref_pose[k - k_base, i]
        elif soft:
            wp.soft_reference(waypoints, active, pose, degree, ref)
        else:
            for i in range(6):
                ref[i] = waypoints[active, i]
        _step_axes(z, mode, ref, phi_free, gam_free, phi_sat, k_pos, k_vel, p_ref, lam,
                   v1_max, znew)
        k += 1
    return k


def duration_steps(scenario: Scenario) -> int:
    """Return the sim steps in ``duration_s`` (rounded down, tolerant to float noise)."""
    exact = scenario.sequence.duration_s * scenario.rates.sim_hz
    return int(math.floor(exact + 1e-9 * max(1.0, exact)))


class ThesisStepper:
    """The closed-loop vehicle, advanced a chunk of sim steps at a time.

    ``simulate`` runs one stepper to the end; the ROS vehicle node runs one
    paced by the wall clock. Both execute the same compiled kernel, so the live
    stream equals the offline trajectory sample for sample. :func:`make_stepper`
    picks the model's stepper (this one: the thesis model; FossenStepper).

    With a velocity reference (``reference: {kind: velocity}``) the setpoints come from
    the pilot file, or, with ``live=True``, from :attr:`setpoint` as it is when a chunk
    starts (the teleop bridge sets it); the sequence then runs its full duration.

    Args:
        scenario: A validated scenario.
        vehicle: Index into ``scenario.vehicles``.
        system: Prebuilt plant and controller (built from the scenario if None).
        end_step: Run exactly to this sim step (overrides the scenario's end rule).
        live: Take velocity setpoints from :attr:`setpoint` instead of the pilot file.
    """

    def __init__(self, scenario: Scenario, vehicle: int = 0, *, system: System | None = None,
                 end_step: int | None = None, live: bool = False) -> None:
        self.system = system or build_system(scenario, vehicle)
        self.sim_hz = scenario.rates.sim_hz
        spec = scenario.vehicles[vehicle]
        wcfg = spec.waypoints
        self._wcfg = wcfg
        self.waypoints = np.array([w.pose for w in wcfg.poses], dtype=float)
        self._thresholds = np.array([w.threshold for w in wcfg.poses], dtype=float)
        self.n_max = duration_steps(scenario) if end_step is None else end_step
        self.velocity = spec.reference is not None
        self._end_at_last = scenario.sequence.end_at_last_waypoint and end_step is None \
            and not self.velocity
        self._hold_steps = int(round(scenario.sequence.hold_s * self.sim_hz))
        self._hstate = np.zeros(wp.STATE_SIZE, dtype=np.int64)
        self._hstate[wp.ACTIVE] = min(1, self.waypoints.shape[0] - 1)
        self._hstate[wp.OUTSIDE_NEXT] = -1
        self._sstate = np.zeros(3, dtype=np.int64)
        self._sstate[_K_END] = self.n_max
        n_ev = self.waypoints.shape[0]
        self._ev_k = np.zeros(n_ev, dtype=np.int64)
        self._ev_index = np.zeros(n_ev, dtype=np.int64)
        self._ev_reason = np.zeros(n_ev, dtype=np.int64)
        self.setpoint = np.zeros(6)
        self._schedule = None
        self._reference = VelocityReference(self.waypoints[0], self.sim_hz)
        if spec.reference is not None and not live:
            if spec.reference.file is None:
                raise ConfigError('reference.file: an offline run of a velocity reference needs '
                                  'the pilot file (the teleop_bridge node records one)')
            self._schedule = read_pilot(spec.reference.file, self.sim_hz)
        self.k = 0
        self._init_state()

    def _thesis(self) -> tuple[ThesisModel, ControllerDesign]:
        plant, design = self.system.plant, self.system.design
        assert isinstance(plant, ThesisModel) and isinstance(design, ControllerDesign)
        return plant, design

    def _init_state(self) -> None:
        self._disc = discretise_axes(self._thesis()[1], 1.0 / self.sim_hz)
        self._z = np.zeros((6, 4))
        self._z[:, 0] = self.waypoints[0]
        self._mode = np.zeros(6, dtype=np.int64)

    @property
    def done(self) -> bool:
        """Whether the sequence has ended."""
        return bool(self._sstate[_DONE])

    @property
    def last_waypoint_reached(self) -> bool:
        """Whether the last waypoint came within its threshold (always, when piloted)."""
        return self.velocity or bool(self._hstate[wp.FINAL_REACHED])

    @property
    def end_step(self) -> int:
        """The last sim step of the sequence as known so far."""
        return int(self._sstate[_K_END])

    def _references(self, first: int, n: int) -> tuple[FloatArray, FloatArray]:
        """Return the reference poses and velocities of the next n steps (unused: zeros)."""
        if not self.velocity:
            empty = np.zeros((1, 6))
            return empty, empty
        if self._schedule is not None:
            setpoints = self._schedule.held(first, n)
        else:
            setpoints = np.repeat(self.setpoint[None], n, axis=0)
        return self._reference.advance(setpoints)

    def advance(self, out: FloatArray) -> int:
        """Fill rows of ``out`` (n, 24) with the next samples; returns how many were written."""
        if self.done:
            return 0
        k_first = self.k
        k_limit = min(k_first + out.shape[0], self.n_max + 1)
        ref_pose, ref_vel = self._references(k_first, k_limit - k_first)
        self.k = self._kernel(k_first, k_limit, ref_pose, ref_vel, out)
        if self.velocity and self.k < k_limit:
            # the kernel stopped early (end): the reference must not run ahead of it
            self._reference.pose = ref_pose[self.k - k_first].copy()
        return self.k - k_first

    def _kernel(self, k_first: int, k_limit: int, ref_pose: FloatArray, ref_vel: FloatArray,
                out: FloatArray) -> int:
        (plant, design), disc, wcfg = self._thesis(), self._disc, self._wcfg
        return int(_run_chunk(k_first, k_limit, self._z,
                              self._mode, self._hstate, self._sstate, self.waypoints,
                              self._thresholds, wcfg.handover == 'soft', wcfg.degree,
                              wcfg.distance_condition, self._end_at_last, self._hold_steps,
                              self.velocity, ref_pose, disc.phi_free, disc.gam_free, disc.phi_sat,
                              design.k_pos, design.k_vel, design.p_ref, design.input_poles,
                              design.v1_max, plant.damping, plant.gain, out, k_first, self._ev_k,
                              self._ev_index, self._ev_reason))

    def events(self) -> tuple[WaypointEvent, ...]:
        """Waypoint handovers so far."""
        stamps = stamps_ns(self.k + 1, self.sim_hz)
        return tuple(
            WaypointEvent(stamp_ns=int(stamps[self._ev_k[j]]),
                          waypoint_index=int(self._ev_index[j]),
                          reason=wp.REASON_NAMES[int(self._ev_reason[j])])
            for j in range(int(self._sstate[_N_EVENTS])))


class FossenStepper(ThesisStepper):
    """The Fossen 6-DOF vehicle (core.fossen) with its LQR.

    A subclass for the chunking, the reference and the end rules it shares with
    the thesis stepper; its own kernel advances the state.
    """

    def _fossen(self) -> tuple[FossenModel, FossenDesign]:
        plant, design = self.system.plant, self.system.design
        assert isinstance(plant, FossenModel) and isinstance(design, FossenDesign)
        return plant, design

    def _init_state(self) -> None:
        plant, design = self._fossen()
        self._state = np.zeros(12 + plant.thrust_matrix.shape[1])
        self._state[:6] = self.waypoints[0]
        # start in equilibrium: the thrusters already hold the restoring forces
        rest = restoring(euler_xyz_matrix(self.waypoints[0, 3:6]), plant.weight_n,
                         plant.buoyancy_n, plant.cg_m, plant.cb_m)
        self._state[12:] = design.allocation @ rest

    def _kernel(self, k_first: int, k_limit: int, ref_pose: FloatArray, ref_vel: FloatArray,
                out: FloatArray) -> int:
        (plant, design), wcfg = self._fossen(), self._wcfg
        k = run_fossen_chunk(  # type: ignore[call-arg]
            k_first, k_limit, self._state, self._hstate, self._sstate, self.waypoints,
            self._thresholds, wcfg.handover == 'soft', wcfg.degree, wcfg.distance_condition,
            self._end_at_last, self._hold_steps, self.velocity, ref_pose, ref_vel, design.K,
            design.allocation, plant.max_thrust_n, design.error_limits, 1.0 / self.sim_hz,
            *plant.params, out, k_first, self._ev_k, self._ev_index, self._ev_reason,
            chunk_scratch(self._state.shape[0]))
        return int(k)


def make_stepper(scenario: Scenario, vehicle: int = 0, *, system: System | None = None,
                 end_step: int | None = None, live: bool = False) -> ThesisStepper:
    """Return the stepper of the vehicle's model (thesis or Fossen)."""
    fossen = isinstance(scenario.vehicles[vehicle].vehicle, FossenConfig)
    cls = FossenStepper if fossen else ThesisStepper
    return cls(scenario, vehicle, system=system, end_step=end_step, live=live)


def simulate(scenario: Scenario, *, vehicle: int = 0, system: System | None = None,
             progress: Callable[[int, int], None] | None = None,
             end_step: int | None = None) -> Trajectory:
    """Run the closed-loop vehicle from the first waypoint until the sequence ends.

    Args:
        scenario: A validated scenario.
        vehicle: Index into ``scenario.vehicles``.
        system: Prebuilt plant and controller (built from the scenario if None).
        progress: Called as progress(steps_done, steps_max) before, between chunks and
            as progress(steps, steps) at the end.
        end_step: Run exactly to this sim step (overrides the scenario's end rule).

    Returns:
        The trajectory; the vehicle starts at rest at the first waypoint.
    """
    stepper = make_stepper(scenario, vehicle, system=system, end_step=end_step)
    out = np.zeros((stepper.n_max + 1, 24))
    if progress is not None:
        progress(0, stepper.n_max + 1)
    while not stepper.done:
        stepper.advance(out[stepper.k:stepper.k + _CHUNK_STEPS])
        if progress is not None and not stepper.done:
            progress(stepper.k, stepper.n_max + 1)
    k = stepper.k
    if progress is not None:
        progress(k, k)          # done: the end rule may stop it before the longest duration
    data = out if k == out.shape[0] else out[:k].copy()
    return Trajectory(stamps_ns=stamps_ns(k, stepper.sim_hz), data=data,
                      events=stepper.events(), last_waypoint_reached=stepper.last_waypoint_reached,
                      end_reason='last_waypoint' if stepper.end_step < stepper.n_max
                      else 'duration', sim_hz=stepper.sim_hz)


def simulate_all(scenario: Scenario, *, systems: list[System] | None = None,
                 progress: Callable[[int, int], None] | None = None) -> tuple[Trajectory, ...]:
    """Simulate every vehicle; all trajectories share the sequence's end.

    With several vehicles the sequence ends when the last of them ends; a vehicle
    that would have ended earlier keeps holding its final waypoint until then.
    ``systems`` are the prebuilt plants and controllers, one per vehicle.
    """
    if systems is None:
        systems = [build_system(scenario, i) for i in range(len(scenario.vehicles))]
    trajs = [simulate(scenario, vehicle=i, system=s, progress=progress if i == 0 else None)
             for i, s in enumerate(systems)]
    end = max(t.stamps_ns.size for t in trajs) - 1
    return tuple(t if t.stamps_ns.size - 1 == end else
                 simulate(scenario, vehicle=i, system=systems[i], end_step=end)
                 for i, t in enumerate(trajs))
