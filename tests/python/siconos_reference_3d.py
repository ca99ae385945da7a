"""Independent reference for ONE time step of 3D rigid spheres with Coulomb friction (no dilation), solved
with Siconos' 3D local frictional-contact solver (fc3d NSGS). Pure numpy + siconos; no YADE, no gcd.

Discrete problem (implicit Euler / Moreau-Jean, theta = 1), generalized velocity v = (v, omega) per sphere
(6 entries), M = diag(m, m, m, I1, I2, I3):
  v_free = v0 + dt M^-1 f_ext,  f_ext = (m g, 0); a fixed sphere keeps v0 (M^-1 = 0).
Contact c between bodies A and B with unit normal n from A to B; A is the wall for a sphere-wall contact (n
the wall's inward normal, B the sphere). The relative velocity of B's material at its surface point facing A
against A's at its surface point facing B (the lever arms are the radii, as in the 2D reference),
  u = (v_B - r_B w_B x n) - (v_A + r_A w_A x n),
is taken in the local frame (n, t1, t2): u_N = n.u (the separation rate), u_T = (t1.u, t2.u). In matrix form
u = H^T v with H (6 ns x 3 nc), columns [N, T1, T2] per contact.
Laws (Siconos fc3d, on u' = u + (g0/dt, 0, 0), i.e. Signorini on the new gap g0 + dt u_N, and De Saxce's
modified velocity u'_N + mu |u_T|): the reaction r lies in the cone |r_T| <= mu r_N, u'_N + mu|u_T| >= 0
complementary, r_T = -mu r_N u_T / |u_T| where u_T != 0 — Coulomb's law without dilation.
Impulses act on B through the same Jacobian (on A opposite): v = v_free + M^-1 H r, so u' = W r + q with
  W = H^T M^-1 H,   q = H^T v_free + (g0/dt, 0, 0).
The impulse on B over the step is r_N n + r_T1 t1 + r_T2 t2 at x_c; the forces are r / dt.
Rolling resistance (rolling_limit given: Siconos' rolling fc3d): two more components per contact, the
relative rolling rate u_R = (t1.(w_B - w_A), t2.(w_B - w_A)) (twisting, about n, stays free), and the rolling
impulse r_R with |r_R| <= rho r_N, rho = rolling_limit [m]; the law adds rho |u_R| to the modified normal
velocity, so rolling does not dilate either. The impulse turns B by r_R1 t1 + r_R2 t2 (A the opposite).
"""
import numpy as np
import siconos.numerics as sn

from siconos_reference import rolling_problem


def _skew(d):
    return np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])


def _frame(n):
    """Two unit tangents completing n to a right-handed orthonormal frame."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def solve_step(spheres, walls, contacts, dt, gravity, mu, tol=1e-12, max_iter=200000, max_residual=1e-9,
               rolling_limit=None):
    """One implicit step. spheres: dicts with pos, radius, mass, inertia (3 principal values, the axes those of
    the world: spheres), vel, angvel, fixed (optional). walls: dicts with point and normal (inward). contacts:
    pairs (i, j) of spheres (n from i to j) or (i, ("wall", w)). mu: scalar or one value per contact.
    With rolling_limit (rho [m], scalar or per contact): rolling fc3d NSGS.
    Returns {"contacts": [dict(pair, n, gap, force (on j, or on the sphere of a wall contact), p, u_N, u_T,
    moment (the rolling moment on j / the sphere, a 3-vector), u_R)],
    "vel": (ns, 6) array of (v, omega), "info", "iterations", "residual"}.
    Raises RuntimeError if Siconos does not reach max_residual."""
    ns, nc = len(spheres), len(contacts)
    x = np.array([s["pos"] for s in spheres], float).reshape(-1, 3)
    minv = np.zeros(6 * ns)
    fext = np.zeros(6 * ns)
    v0 = np.zeros(6 * ns)
    for i, s in enumerate(spheres):
        v0[6 * i:6 * i + 3] = s.get("vel", (0.0, 0.0, 0.0))
        v0[6 * i + 3:6 * i + 6] = s.get("angvel", (0.0, 0.0, 0.0))
        if not s.get("fixed", False):
            minv[6 * i:6 * i + 3] = 1.0 / s["mass"]
            minv[6 * i + 3:6 * i + 6] = 1.0 / np.asarray(s["inertia"], float)
            fext[6 * i:6 * i + 3] = s["mass"] * np.asarray(gravity, float)
    v_free = v0 + dt * minv * fext

    k = 3 if rolling_limit is None else 5  # unknowns per contact: (N, T1, T2) [, R1, R2]
    H = np.zeros((6 * ns, k * nc))
    geo = []
    for c, (i, j) in enumerate(contacts):
        if isinstance(j, tuple):  # a wall: A = the wall (no unknowns), B = sphere i
            wall = walls[j[1]]
            n = np.asarray(wall["normal"], float)
            n = n / np.linalg.norm(n)
            g0 = float(n @ (x[i] - np.asarray(wall["point"], float)) - spheres[i]["radius"])
            bodies = [(i, 1.0, -spheres[i]["radius"] * n)]
        else:
            d = x[j] - x[i]
            dist = np.linalg.norm(d)
            n = d / dist
            g0 = float(dist - spheres[i]["radius"] - spheres[j]["radius"])
            bodies = [(i, -1.0, spheres[i]["radius"] * n), (j, 1.0, -spheres[j]["radius"] * n)]
        t1, t2 = _frame(n)
        basis = np.vstack([n, t1, t2])  # rows: the local directions
        for b, sign, arm in bodies:
            # the velocity v_b + w_b x arm = v_b - arm x w_b of body b's surface point: d / d w_b = -skew(arm)
            H[6 * b:6 * b + 3, k * c:k * c + 3] = sign * basis.T
            H[6 * b + 3:6 * b + 6, k * c:k * c + 3] = sign * (-_skew(arm)).T @ basis.T
            if k == 5:  # u_R: the tangential components of w_B - w_A
                H[6 * b + 3:6 * b + 6, k * c + 3:k * c + 5] = sign * basis[1:].T
        geo.append((n, basis, g0))
    W = H.T @ (minv[:, None] * H)
    q = H.T @ v_free
    q[0::k] += np.array([g[2] for g in geo]) / dt
    mu = np.broadcast_to(np.asarray(mu, float), (nc,)).copy()

    r, u = np.zeros(k * nc), np.zeros(k * nc)
    if k == 5:
        problem = rolling_problem(5, W, q, mu, rolling_limit)
        options = sn.SolverOptions(sn.SICONOS_ROLLING_FRICTION_3D_NSGS)
    else:
        problem = sn.FrictionContactProblem(3, nc, np.ascontiguousarray(W), q.copy(), mu.copy())
        options = sn.SolverOptions(sn.SICONOS_FRICTION_3D_NSGS)
    options.iparam[sn.SICONOS_IPARAM_MAX_ITER] = max_iter
    options.dparam[sn.SICONOS_DPARAM_TOL] = tol
    info = (sn.rolling_fc3d_driver if k == 5 else sn.fc3d_driver)(problem, r, u, options)
    iterations = int(options.iparam[sn.SICONOS_IPARAM_ITER_DONE])
    residual = float(options.dparam[sn.SICONOS_DPARAM_RESIDU])
    # info = 0 may come with a large error: check the residual too.
    if info != 0 or not residual <= max_residual:
        raise RuntimeError(f"Siconos {'rolling ' if k == 5 else ''}fc3d NSGS failed: info={info}, "
                           f"iterations={iterations}, "
                           f"residual={residual:.3e} (limit {max_residual:g})")
    v = v_free + minv * (H @ r)
    u = H.T @ v
    out = []
    for c, pair in enumerate(contacts):
        n, basis, g0 = geo[c]
        rc = r[k * c:k * c + 3]
        rr = r[k * c + 3:k * c + 5] if k == 5 else np.zeros(2)
        out.append(dict(pair=pair, n=n, gap=g0, p=rc[0] / dt, force=basis.T @ rc / dt, u_N=u[k * c],
                        u_T=u[k * c + 1:k * c + 3], moment=basis[1:].T @ rr / dt,
                        u_R=u[k * c + 3:k * c + 5] if k == 5 else np.zeros(2)))
    return dict(contacts=out, vel=v.reshape(ns, 6), info=info, iterations=iterations, residual=residual)
