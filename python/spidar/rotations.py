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


def matrix_quaternion(R):
    """(..., 4) unit quaternions (x, y, z, w), w >= 0, of rotation matrices R (..., 3, 3)."""
    R = np.asarray(R, dtype=float)
    # The largest of 4 w^2, 4 x^2, 4 y^2, 4 z^2 gives the best-conditioned formula.
    t = np.stack([1 + R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2],
                  1 + R[..., 0, 0] - R[..., 1, 1] - R[..., 2, 2],
                  1 - R[..., 0, 0] + R[..., 1, 1] - R[..., 2, 2],
                  1 - R[..., 0, 0] - R[..., 1, 1] + R[..., 2, 2]], axis=-1)
    k = np.argmax(t, axis=-1)
    s = 2.0 * np.sqrt(np.take_along_axis(t, k[..., None], axis=-1)[..., 0])
    d21, d02, d10 = R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]
    a01, a02, a12 = R[..., 0, 1] + R[..., 1, 0], R[..., 0, 2] + R[..., 2, 0], R[..., 1, 2] + R[..., 2, 1]
    q = np.where((k == 0)[..., None], np.stack([d21 / s, d02 / s, d10 / s, s / 4], axis=-1),
        np.where((k == 1)[..., None], np.stack([s / 4, a01 / s, a02 / s, d21 / s], axis=-1),
        np.where((k == 2)[..., None], np.stack([a01 / s, s / 4, a12 / s, d02 / s], axis=-1),
                 np.stack([a02 / s, a12 / s, s / 4, d10 / s], axis=-1))))
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:4] < 0, -q, q)
