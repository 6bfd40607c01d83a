# Copyright 2026 uw_dataset developers
# Licensed under the Apache License, Version 2.0
"""Rotations: Euler angles about world-fixed axes, body rates, quaternions.

The VCS rotation states theta = [theta_x, theta_y, theta_z] are total CCW
angles about the *world-fixed* x, y, z axes applied in that order, i.e.
R_WB = Rz(theta_z) Ry(theta_y) Rx(theta_x) (Blender's XYZ Euler mode). Their
rates are not the body angular velocity (docs/design.md, section 3): with
R = Rz Ry Rx,

    omega_W = dtheta_z e_z + Rz dtheta_y e_y + Rz Ry dtheta_x e_x,
    omega_B = R^T omega_W,   domega_B = R^T domega_W

(the second follows from d/dt (R^T omega_W) = R^T domega_W - omega_B x omega_B).
All functions take (N, 3) arrays (or (3,)) and return stacked results.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]      # (the annotations of this module)

__all__ = ['euler_xyz_matrix', 'matrix_euler_xyz', 'body_rates', 'matrix_quaternion_wxyz',
           'quaternion_wxyz_matrix', 'quaternion_wxyz_matrix_rows', 'skew', 'rotation_angle_rad',
           'quaternions_wxyz_matrices']


def _axis_rotations(theta: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    theta = np.atleast_2d(theta)
    n = theta.shape[0]
    cx, sx = np.cos(theta[:, 0]), np.sin(theta[:, 0])
    cy, sy = np.cos(theta[:, 1]), np.sin(theta[:, 1])
    cz, sz = np.cos(theta[:, 2]), np.sin(theta[:, 2])
    rx = np.zeros((n, 3, 3))
    ry = np.zeros((n, 3, 3))
    rz = np.zeros((n, 3, 3))
    rx[:, 0, 0] = 1.0
    rx[:, 1, 1], rx[:, 1, 2], rx[:, 2, 1], rx[:, 2, 2] = cx, -sx, sx, cx
    ry[:, 1, 1] = 1.0
    ry[:, 0, 0], ry[:, 0, 2], ry[:, 2, 0], ry[:, 2, 2] = cy, sy, -sy, cy
    rz[:, 2, 2] = 1.0
    rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1] = cz, -sz, sz, cz
    return rx, ry, rz


def euler_xyz_matrix(theta: FloatArray) -> FloatArray:
    """R = Rz(theta_z) Ry(theta_y) Rx(theta_x); (3,) -> (3, 3), (N, 3) -> (N, 3, 3)."""
    single = np.ndim(theta) == 1
    rx, ry, rz = _axis_rotations(np.asarray(theta, dtype=float))
    out: FloatArray = rz @ ry @ rx
    return out[0] if single else out


def matrix_euler_xyz(rotations: FloatArray) -> FloatArray:
    """Inverse of :func:`euler_xyz_matrix` for (N, 3, 3) rotations with |pitch| < 90 deg.

    Returns (N, 3) [roll, pitch, yaw]: Blender's XYZ Euler order (R = Rz Ry Rx).
    """
    r = np.asarray(rotations)
    return np.column_stack([np.arctan2(r[:, 2, 1], r[:, 2, 2]),
                            -np.arcsin(np.clip(r[:, 2, 0], -1.0, 1.0)),
                            np.arctan2(r[:, 1, 0], r[:, 0, 0])])


def body_rates(theta: FloatArray, dtheta: FloatArray,
               ddtheta: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Body angular velocity and acceleration (rad/s, rad/s^2) from Euler states.

    Args:
        theta, dtheta, ddtheta: (N, 3) Euler angles and their first two derivatives.

    Returns:
        (omega_B, domega_B), each (N, 3), expressed in the body frame.
    """
    theta = np.atleast_2d(theta)
    dtheta = np.atleast_2d(dtheta)
    ddtheta = np.atleast_2d(ddtheta)
    rx, ry, rz = _axis_rotations(theta)
    ez = np.array([0.0, 0.0, 1.0])
    ey_w = rz[:, :, 1]                        # Rz e_y
    ex_w = (rz @ ry)[:, :, 0]                 # Rz Ry e_x
    omega_w = (dtheta[:, 2:3] * ez + dtheta[:, 1:2] * ey_w + dtheta[:, 0:1] * ex_w)
    # time derivatives of the rotating axes
    wz = dtheta[:, 2:3] * ez                  # angular velocity of the Rz factor
    d_ey_w = np.cross(wz, ey_w)
    wzy = wz + dtheta[:, 1:2] * ey_w          # angular velocity of Rz Ry
    d_ex_w = np.cross(wzy, ex_w)
    domega_w = (ddtheta[:, 2:3] * ez + ddtheta[:, 1:2] * ey_w + dtheta[:, 1:2] * d_ey_w
                + ddtheta[:, 0:1] * ex_w + dtheta[:, 0:1] * d_ex_w)
    r_wb = rz @ ry @ rx
    omega_b = np.einsum('nji,nj->ni', r_wb, omega_w)
    domega_b = np.einsum('nji,nj->ni', r_wb, domega_w)
    return omega_b, domega_b


def skew(v: FloatArray) -> FloatArray:
    """[v]x for a (3,) vector."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def matrix_quaternion_wxyz(rot: FloatArray) -> FloatArray:
    """Return unit quaternions [w, x, y, z], w >= 0, of (N, 3, 3) or (3, 3) matrices."""
    single = rot.ndim == 2
    r = np.atleast_3d(rot) if not single else rot[None]
    n = r.shape[0]
    q = np.empty((n, 4))
    tr = r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2]
    # Shepperd's method: pick the numerically largest of w, x, y, z
    cand = np.stack([tr, r[:, 0, 0], r[:, 1, 1], r[:, 2, 2]], axis=1)
    pick = np.argmax(cand, axis=1)
    for case in range(4):
        m = pick == case
        if not np.any(m):
            continue
        rr = r[m]
        if case == 0:
            s = np.sqrt(1.0 + tr[m]) * 2.0
            q[m] = np.stack([0.25 * s, (rr[:, 2, 1] - rr[:, 1, 2]) / s,
                             (rr[:, 0, 2] - rr[:, 2, 0]) / s, (rr[:, 1, 0] - rr[:, 0, 1]) / s], 1)
        elif case == 1:
            s = np.sqrt(1.0 + rr[:, 0, 0] - rr[:, 1, 1] - rr[:, 2, 2]) * 2.0
            q[m] = np.stack([(rr[:, 2, 1] - rr[:, 1, 2]) / s, 0.25 * s,
                             (rr[:, 0, 1] + rr[:, 1, 0]) / s, (rr[:, 0, 2] + rr[:, 2, 0]) / s], 1)
        elif case == 2:
            s = np.sqrt(1.0 + rr[:, 1, 1] - rr[:, 0, 0] - rr[:, 2, 2]) * 2.0
            q[m] = np.stack([(rr[:, 0, 2] - rr[:, 2, 0]) / s, (rr[:, 0, 1] + rr[:, 1, 0]) / s,
                             0.25 * s, (rr[:, 1, 2] + rr[:, 2, 1]) / s], 1)
        else:
            s = np.sqrt(1.0 + rr[:, 2, 2] - rr[:, 0, 0] - rr[:, 1, 1]) * 2.0
            q[m] = np.stack([(rr[:, 1, 0] - rr[:, 0, 1]) / s, (rr[:, 0, 2] + rr[:, 2, 0]) / s,
                             (rr[:, 1, 2] + rr[:, 2, 1]) / s, 0.25 * s], 1)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0] *= -1.0
    return q[0] if single else q


def quaternion_wxyz_matrix(q: FloatArray) -> FloatArray:
    """Rotation matrix of a unit quaternion [w, x, y, z]."""
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quaternion_wxyz_matrix_rows(q: FloatArray) -> FloatArray:
    """(N, 3, 3) :func:`quaternion_wxyz_matrix` of each row of (N, 4) q, not normalised.

    The same expressions per element, so the same bits as the one-row function.
    """
    w, x, y, z = np.asarray(q, dtype=float).T
    out = np.empty((w.shape[0], 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 0, 2] = (1 - 2 * (y * y + z * z), 2 * (x * y - z * w),
                                                2 * (x * z + y * w))
    out[:, 1, 0], out[:, 1, 1], out[:, 1, 2] = (2 * (x * y + z * w), 1 - 2 * (x * x + z * z),
                                                2 * (y * z - x * w))
    out[:, 2, 0], out[:, 2, 1], out[:, 2, 2] = (2 * (x * z - y * w), 2 * (y * z + x * w),
                                                1 - 2 * (x * x + y * y))
    return out


def quaternions_wxyz_matrices(quats: FloatArray) -> FloatArray:
    """(N, 3, 3) rotation matrices of (N, 4) quaternions [w, x, y, z], normalised first."""
    q = np.asarray(quats, dtype=float)
    return np.array([quaternion_wxyz_matrix(row / np.linalg.norm(row)) for row in q])


def rotation_angle_rad(r_a: FloatArray, r_b: FloatArray) -> FloatArray:
    """Angle of R_a^T R_b, (N,) for stacks, robust near 0.

    atan2 of the sine (from the skew part) and the cosine (from the trace): arccos of
    the trace alone loses half the digits of small angles (1e-8 rad at best).
    """
    rel = np.swapaxes(r_a, -1, -2) @ r_b
    cos = (np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0
    sin = 0.5 * np.linalg.norm(np.stack([rel[..., 2, 1] - rel[..., 1, 2],
                                         rel[..., 0, 2] - rel[..., 2, 0],
                                         rel[..., 1, 0] - rel[..., 0, 1]], axis=-1), axis=-1)
    angle: FloatArray = np.arctan2(sin, cos)
    return angle
