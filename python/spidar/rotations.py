"""Roll, pitch, yaw as the log writes them (R = Rz(yaw) Ry(pitch) Rx(roll), URDF's convention),
vectorized over leading axes."""
import numpy as np


def rpy_matrix(rpy):
    """(..., 3, 3) rotation matrices of (..., 3) roll, pitch, yaw."""
    a = np.asarray(rpy, dtype=float)
    cr, sr = np.cos(a[..., 0]), np.sin(a[..., 0])
    cp, sp = np.cos(a[..., 1]), np.sin(a[..., 1])
    cy, sy = np.cos(a[..., 2]), np.sin(a[..., 2])
    rows = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def matrix_rpy(R):
    """(..., 3) roll, pitch, yaw of (..., 3, 3) rotation matrices (pitch in [-pi/2, pi/2])."""
    R = np.asarray(R, dtype=float)
    return np.stack([np.arctan2(R[..., 2, 1], R[..., 2, 2]), np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0)),
                     np.arctan2(R[..., 1, 0], R[..., 0, 0])], axis=-1)


def rpy_quaternion(rpy):
    """(..., 4) quaternions [x, y, z, w] of (..., 3) roll, pitch, yaw."""
    h = 0.5 * np.asarray(rpy, dtype=float)
    cr, sr = np.cos(h[..., 0]), np.sin(h[..., 0])
    cp, sp = np.cos(h[..., 1]), np.sin(h[..., 1])
    cy, sy = np.cos(h[..., 2]), np.sin(h[..., 2])
    return np.stack([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy], axis=-1)
