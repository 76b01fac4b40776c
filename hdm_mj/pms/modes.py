"""Modal analysis of a powertrain mounting system about its static equilibrium.

Two representations of the hydraulic mounts:

(a) **dynamic stiffness**: each HDM is a spring of rate |K*(f, X)| at the mode's own frequency f
    and mount amplitude X (from the virtual rig, time method), iterated until every mode's
    frequency and the rate it was computed with agree; undamped real modes of K phi = w^2 M phi;
(b) **full linearisation**: the scene's equations (MuJoCo dynamics with the HDM fluid states in
    act) linearised by central differences; complex modes of the first-order system, with their
    frequency |lambda| / 2 pi and damping ratio -Re(lambda) / |lambda|; the fluid's own modes
    (track resonance) appear as extra, heavily fluid-dominated modes.

They differ where the mounts' stiffness depends on frequency: (a) assigns each mode one rate and no
damping; (b) carries the fluid dynamics, so it gives damping and the track mode, but linearised at
zero amplitude (laminar track friction, no amplitude dependence).

Energy distribution per mode uses the full mass matrix in the joint coordinates:
share_i = phi_i (M phi)_i / phi^T M phi. The torque roll axis is TRA = I^-1 e_crank (normalised),
with I the inertia tensor about the CG in tensor convention (off-diagonals I_xy = -sum m x y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

__all__ = ["Mode", "ModalResult", "modal_analysis", "energy_distribution", "torque_roll_axis", "linearize_scene",
           "DOF_LABELS"]

DOF_LABELS = ("x", "y", "z", "roll", "pitch", "yaw")


@dataclass
class Mode:
    freq_hz: float
    damping_ratio: float
    shape: np.ndarray  # joint-space displacement (free DOFs)
    energy: np.ndarray  # kinetic-energy share per free DOF, %, sums to 100
    dominant: str
    decoupling: float  # largest share, %
    body_share: float = 100.0  # (b): share of the mode in the body coordinates (scaled states), %


@dataclass
class ModalResult:
    scene: str
    dof_labels: list[str]
    dynamic_stiffness: list[Mode]  # method (a)
    linearised: list[Mode]  # method (b): every oscillatory mode below 100 Hz, body and fluid mixed
    tra: np.ndarray | None = None
    tra_roll_angle_deg: float | None = None
    hdm_rates: dict = field(default_factory=dict)  # per mode (a): {actuator: N/m}
    amplitude_m: float = 0.0


def energy_distribution(phi: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Kinetic-energy share of each coordinate (%): phi_i (M phi)_i / phi^T M phi."""
    phi = np.real_if_close(phi)
    if np.iscomplexobj(phi):
        # a complex mode: its instantaneous shape at the phase of largest response
        k = int(np.argmax(np.abs(phi)))
        phi = np.real(phi * np.exp(-1j * np.angle(phi[k])))
    e = phi * (M @ phi)
    return 100.0 * e / e.sum()


def torque_roll_axis(inertia: np.ndarray, crank_axis=(1.0, 0.0, 0.0)) -> np.ndarray:
    """TRA = I^-1 e_crank, normalised (I about the CG, tensor convention)."""
    v = np.linalg.solve(np.asarray(inertia, float), np.asarray(crank_axis, float))
    return v / np.linalg.norm(v)


def _free_dofs(scene) -> list[int]:
    driven = set(scene._driven_dofs())
    return [k for k in range(scene.model.nv) if k not in driven]


def _at_equilibrium(scene):
    m = scene.model
    d = mujoco.MjData(m)
    scene._write_params()
    d.qpos[:] = scene.equilibrium_qpos
    d.act[:] = scene.equilibrium_act
    mujoco.mj_forward(m, d)
    return d


def linearize_scene(scene, *, h_q: float = 1e-7, h_v: float = 1e-6):
    """A of z' = A z with z = (q_free, v_free, act) about the equilibrium (central differences)."""
    m = scene.model
    free = _free_dofs(scene)
    nf, na = len(free), m.na
    d = _at_equilibrium(scene)
    q0, a0 = d.qpos.copy(), d.act.copy()
    act_scale = np.maximum(np.abs(a0), 1e-9)

    def f(z):
        d.qpos[:] = q0
        d.qvel[:] = 0.0
        d.act[:] = a0
        d.qpos[free] += z[:nf]
        d.qvel[free] = z[nf:2 * nf]
        d.act[:] += z[2 * nf:]
        d.time = 0.0
        mujoco.mj_forward(m, d)
        return np.concatenate([d.qvel[free], d.qacc[free], d.act_dot])

    n = 2 * nf + na
    A = np.empty((n, n))
    f0 = f(np.zeros(n))
    scale = np.abs(f0).max() + 1e-12
    steps = np.concatenate([np.full(nf, h_q), np.full(nf, h_v), 1e-6 * act_scale])
    for k in range(n):
        # a state far below its natural scale (a track momentum of zero, say) would be probed
        # at round-off: grow its step until the response stands clear of it
        for _ in range(6):
            e = np.zeros(n)
            e[k] = steps[k]
            col = (f(e) - f(-e)) / (2 * steps[k])
            if np.abs(col * steps[k]).max() > 1e-7 * scale or k < 2 * nf:
                break
            steps[k] *= 1e3
        A[:, k] = col
    f(np.zeros(n))
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    return A, M[np.ix_(free, free)], free


def _stiffness_parts(scene, free, d):
    """Stiffness of everything but the HDMs, and each HDM's deflection Jacobian (free DOFs)."""
    m = scene.model
    q0 = d.qpos.copy()
    hdm = [b.actuator_id for b in scene.mounts]

    def forces(q):
        d.qpos[:] = q
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        # generalised force of the non-HDM actuators and passive elements only
        f = d.qfrc_passive.copy()
        moment = np.zeros((m.nu, m.nv))
        mujoco.mju_sparse2dense(moment, d.actuator_moment, d.moment_rownnz, d.moment_rowadr, d.moment_colind)
        for i in range(m.nu):
            if i not in hdm and int(m.actuator_biastype[i]) == int(mujoco.mjtBias.mjBIAS_AFFINE):
                f += moment[i] * d.actuator_force[i]
        return f[free], d.actuator_length[hdm].copy()

    h = 1e-7
    n = len(free)
    K = np.empty((n, n))
    J = np.empty((len(hdm), n))
    for k in range(n):
        qp, qm = q0.copy(), q0.copy()
        qp[free[k]] += h
        qm[free[k]] -= h
        fp, lp = forces(qp)
        fm, lm = forces(qm)
        K[:, k] = -(fp - fm) / (2 * h)
        J[:, k] = (lp - lm) / (2 * h)
    forces(q0)
    return 0.5 * (K + K.T), J


def _modes_from_shapes(freqs, zetas, shapes, M, labels) -> list[Mode]:
    out = []
    for f, z, phi in zip(freqs, zetas, shapes):
        e = energy_distribution(phi, M)
        k = int(np.argmax(e))
        out.append(Mode(float(f), float(z), phi, e, labels[k], float(e[k])))
    return out


def modal_analysis(scene, *, amplitude_m: float = 1e-4, iterations: int = 30, crank_axis=(1.0, 0.0, 0.0),
                   powertrain_body: str = "powertrain") -> ModalResult:
    """Both modal representations, energy distributions, decoupling, TRA and its angle to roll."""
    from ..rig import sweep

    m = scene.model
    A, M, free = linearize_scene(scene)
    labels = []
    for k in free:
        j = int(np.flatnonzero(m.jnt_dofadr == k)[0])
        labels.append(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or f"dof{k}")
    nf = len(free)

    # (b) complex modes of the full linearisation
    lam, vec = np.linalg.eig(A)
    keep = lam.imag > 1e-6
    lam, vec = lam[keep], vec[:, keep]
    order = np.argsort(np.abs(lam))
    lam, vec = lam[order], vec[:, order]
    # share of each mode in the body coordinates, states scaled by natural magnitudes (1 mm or
    # 1 mrad, 10 mm/s, the fluid states' probing scales): the track mode couples with the bounce
    # modes, so (b) can hold one more mode than there are DOFs
    S = np.concatenate([np.full(nf, 1e-3), np.full(nf, 1e-2), _act_scales(scene)])
    modes_b = []
    for l, v in zip(lam, vec.T):
        if abs(l) / (2 * math.pi) > 100.0:
            continue
        mode = _modes_from_shapes([abs(l) / (2 * math.pi)], [-l.real / abs(l)], [v[:nf]], M, labels)[0]
        mode.body_share = float(100 * np.linalg.norm(v[:2 * nf] / S[:2 * nf]) ** 2 / np.linalg.norm(v / S) ** 2)
        modes_b.append(mode)

    # (a) dynamic stiffness at each mode's frequency, iterated
    d = _at_equilibrium(scene)
    K0, J = _stiffness_parts(scene, free, d)
    grid = np.geomspace(0.5, 80.0, 120)  # fine: |K*| of an HDM dips sharply below the track resonance
    tables = []
    for b in scene.mounts:
        res = sweep(b.model, grid, [amplitude_m], [b.preload])
        tables.append(np.abs(res.K))

    def rates(f):
        return np.array([np.exp(np.interp(np.log(f), np.log(grid), np.log(t))) for t in tables])

    def solve(kh):
        K = K0 + (J.T * kh) @ J if len(kh) else K0
        w2, phi = _generalized_eig(K, M)
        return np.sqrt(np.maximum(w2, 0.0)) / (2 * math.pi), phi

    # follow each mode of the low-frequency-rate system by its shape (MAC) and find the frequency
    # at which it is consistent with the HDM rates: g(f) = f_mode(K(f)) - f = 0. |K*| of an HDM
    # dips and peaks around the track resonance, so plain fixed-point iteration can jump between
    # modes; a scan over f with a bracketing refinement does not.
    from scipy.optimize import brentq

    f_est, phi0 = solve(rates(grid[0]))
    scan = np.geomspace(grid[0], grid[-1], 240)

    def tracked(f, ref):
        fs, phi = solve(rates(f))
        mac = (ref @ M @ phi) ** 2 / ((ref @ M @ ref) * np.einsum("ij,ik,kj->j", phi, M, phi))
        j = int(np.argmax(mac))
        return fs[j], phi[:, j]

    modes_a, used = [], {}
    for i in range(nf):
        ref = phi0[:, i]
        g = np.array([tracked(f, ref)[0] - f for f in scan])
        roots = [brentq(lambda f: tracked(f, ref)[0] - f, scan[k], scan[k + 1], xtol=1e-10)
                 for k in range(len(scan) - 1) if g[k] * g[k + 1] < 0 and abs(g[k] - g[k + 1]) < 0.5 * scan[k + 1]]
        fi = min(roots, key=lambda r: abs(r - f_est[i])) if roots else float(scan[int(np.argmin(np.abs(g)))])
        # polish with rates computed at the frequency itself (not interpolated), by bracketing
        def direct(f):
            kh = np.array([abs(sweep(b.model, [f], [amplitude_m], [b.preload]).K[0]) for b in scene.mounts])
            K = K0 + (J.T * kh) @ J if len(kh) else K0
            w2, phi = _generalized_eig(K, M)
            fs = np.sqrt(np.maximum(w2, 0.0)) / (2 * math.pi)
            mac = (ref @ M @ phi) ** 2 / ((ref @ M @ ref) * np.einsum("ij,ik,kj->j", phi, M, phi))
            return float(fs[int(np.argmax(mac))]) - f, kh

        kh = np.zeros(0)
        if scene.mounts:
            lo, hi = fi * 0.97, fi * 1.03
            glo, ghi = direct(lo)[0], direct(hi)[0]
            if glo * ghi < 0:
                fi = brentq(lambda f: direct(f)[0], lo, hi, xtol=1e-9 * fi)
            kh = direct(fi)[1]
        _, shape = tracked(fi, ref)
        used[i] = {b.actuator: float(k) for b, k in zip(scene.mounts, kh)}
        modes_a += _modes_from_shapes([fi], [0.0], [shape], M, labels)
    order = np.argsort([md.freq_hz for md in modes_a])
    modes_a = [modes_a[k] for k in order]
    used = {n: used[int(k)] for n, k in enumerate(order)}
    # torque roll axis against the roll-dominated mode's rotation axis
    tra = angle = None
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, powertrain_body)
    rot = [labels.index(n) for n in ("roll", "pitch", "yaw") if n in labels]
    if bid >= 0 and len(rot) == 3:
        I = _inertia_tensor(m, bid)
        tra = torque_roll_axis(I, crank_axis)
        roll_mode = max(modes_a, key=lambda md: md.energy[rot[0]])
        axis = roll_mode.shape[rot] / np.linalg.norm(roll_mode.shape[rot])
        angle = float(np.degrees(np.arccos(min(1.0, abs(axis @ tra)))))
    return ModalResult(scene.path.stem, labels, modes_a, modes_b, tra, angle, used, amplitude_m)


def _act_scales(scene) -> np.ndarray:
    """Magnitude of each act state when its mount deflects 1 mm at 10 Hz (for mode shares)."""
    from ..mount.params import LumpedMount

    S = np.ones(scene.model.na)
    for b in scene.mounts:
        p = b.model.params
        if isinstance(p, LumpedMount):
            ap, inert = p.piston_area, p.track_inertance
        else:
            ap = float(p.piston_curve(b.model.equilibrium(b.preload).deflection))
            inert = p.track.inertance(p.fluid)
        for k, name in enumerate(b.model.compiled.state_names):
            S[b.act_adr + k] = {"K_up.q": ap * 1e-3, "K_low.q": ap * 1e-3,
                                "I_f.p": inert * ap * 1e-3 * 2 * math.pi * 10.0}.get(name, 1e-3)
    return S


def _generalized_eig(K, M):
    from scipy.linalg import eigh

    w2, phi = eigh(K, M)
    return w2, phi


def _inertia_tensor(m, body: int) -> np.ndarray:
    """Body inertia about its CG in the body frame (tensor convention), from MuJoCo's principal form."""
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, m.body_iquat[body])
    R = R.reshape(3, 3)
    return R @ np.diag(m.body_inertia[body]) @ R.T
