"""Independent reference for ONE time step of 2D rigid discs with Coulomb friction (no dilation), solved
with Siconos' 2D local frictional-contact solvers (fc2d NSGS, or lexicographic Lemke as a second opinion).
Pure numpy + siconos; no YADE, no gcd. Run with Debian's /usr/bin/python3 (python3-siconos 4.4).

Discrete problem (implicit Euler / Moreau-Jean, theta = 1), generalized velocity v = (vx, vy, w) per disc:
  v_free = v0 + dt M^-1 f_ext,  f_ext = (m gx, m gy, 0); a fixed disc keeps v0 (M^-1 = 0).
Contact c, unit normal n, tangent t = (-n_y, n_x) (n rotated +90 deg):
  disc-disc (a, b): n from centre a to centre b, g0 = |x_b - x_a| - r_a - r_b
      u_N = n.(v_b - v_a)                          separation rate (= -closing rate)
      u_T = t.(v_a - v_b) + r_a w_a + r_b w_b      slip rate (material of a relative to b at the contact)
  disc-wall (disc a, fixed wall): n = wall's inward unit normal, g0 = n.(x_a - x_w) - r_a
      u_N = n.v_a,  u_T = t.v_a - r_a w_a
  In matrix form u = H^T v with H (3 nd x 2 nc), columns ordered [N, T] per contact.
Laws (Siconos fc2d, on the velocity u' = u + (g0/dt, 0), i.e. Signorini on the new gap g0 + dt u_N):
  0 <= u'_N  _|_  r_N >= 0;   |r_T| <= mu r_N,  r_T = -mu r_N sign(u_T) if u_T != 0 (no dilation term).
Impulses act through the same Jacobian:  v = v_free + M^-1 H r, so  u' = W r + q with
  W = H^T M^-1 H,   q = H^T v_free + (g0/dt, 0).

Rolling resistance (rolling_limit given: Siconos' rolling fc2d): a third component per contact, the relative
rolling rate u_R = w_a - w_b (a wall contact: w_a), and the rolling impulse r_R with |r_R| <= rho r_N,
rho = rolling_limit [m]; the law adds rho |u_R| to the modified normal velocity, so rolling does not dilate
either. The impulse r_R turns a by +r_R and b by -r_R (gcd's moment m acts -m on a: m = -r_R / dt).

Returned forces, in gcd's sign convention (gcd rows: closing rate B_N v = -u_N, slip rate B_T v = u_T,
generalized contact force on the bodies = -B_N^T p - B_T^T q):
  Siconos' generalized force is H r / dt = (-B_N^T r_N + B_T^T r_T) / dt, hence
      p = r_N / dt  (>= 0, compressive),     q = -r_T / dt.
  Since Siconos' r_T opposes u_T, gcd's q has the SAME sign as the slip u_T when sliding (q = mu p sign u_T):
  the friction force is the force conjugate to slip, dissipation = q u_T >= 0.
  Force on disc a: -p n - q t (disc-disc; disc b gets the opposite), +p n - q t (wall).
  Torque on disc a: -r_a q (disc-disc; disc b: -r_b q), +r_a q (wall).
"""
import ctypes

import numpy as np
import siconos.numerics as sn

_libc = ctypes.CDLL(None)
_libc.malloc.restype = ctypes.c_void_p
_libc.malloc.argtypes = [ctypes.c_size_t]


def rolling_problem(dimension, W, q, mu, rho):
    """Siconos' RollingFrictionContactProblem (dimension 3 in 2D, 5 in 3D) of u' = W r + q with friction mu and
    rolling limits rho per contact. Siconos 4.4's Python wrapper cannot set its mu_r (no typemap for the
    double*): the pointer is written into the C struct {int dimension; int numberOfContacts; NumericsMatrix* M;
    double* q; double* mu; double* mu_r;} (RollingFrictionContactProblem.h), to memory from malloc, which the
    problem's destructor frees as it frees the others."""
    problem = sn.RollingFrictionContactProblem()
    problem.dimension = dimension
    problem.numberOfContacts = len(mu)
    problem.M = np.ascontiguousarray(W)
    problem.q = q.copy()
    problem.mu = np.asarray(mu, float).copy()
    n = len(mu)
    values = [float(x) for x in np.broadcast_to(np.asarray(rho, float), (n,))]
    buf = _libc.malloc(8 * n)
    ctypes.memmove(buf, (ctypes.c_double * n)(*values), 8 * n)
    offset = 2 * ctypes.sizeof(ctypes.c_int) + 3 * ctypes.sizeof(ctypes.c_void_p)
    ctypes.c_void_p.from_address(int(problem.this) + offset).value = buf
    return problem


def _disc_arrays(discs):
    x = np.array([d["pos"] for d in discs], float).reshape(-1, 2)
    r = np.array([d["radius"] for d in discs], float)
    m = np.array([d["mass"] for d in discs], float)
    inertia = np.array([d.get("inertia", 0.5 * d["mass"] * d["radius"] ** 2) for d in discs], float)
    fixed = np.array([bool(d.get("fixed", False)) for d in discs])
    return x, r, m, inertia, fixed


def _geometry(discs, walls, contact):
    """(n, g0) of a contact (i, j) or (i, ('wall', w)), n as in the module docstring."""
    i, j = contact
    xa, ra = np.asarray(discs[i]["pos"], float), discs[i]["radius"]
    if isinstance(j, tuple):  # ('wall', w)
        wall = walls[j[1]]
        n = np.asarray(wall["normal"], float)
        n = n / np.linalg.norm(n)
        return n, float(n @ (xa - np.asarray(wall["point"], float)) - ra)
    d = np.asarray(discs[j]["pos"], float) - xa
    dist = np.linalg.norm(d)
    return d / dist, float(dist - ra - discs[j]["radius"])


def find_contacts(discs, walls, max_gap=0.0):
    """Every disc-disc pair (i < j) and disc-wall pair with gap <= max_gap, skipping fixed-fixed pairs."""
    fixed = [bool(d.get("fixed", False)) for d in discs]
    out = []
    for i in range(len(discs)):
        for j in range(i + 1, len(discs)):
            if not (fixed[i] and fixed[j]) and _geometry(discs, walls, (i, j))[1] <= max_gap:
                out.append((i, j))
        for w in range(len(walls)):
            if not fixed[i] and _geometry(discs, walls, (i, ("wall", w)))[1] <= max_gap:
                out.append((i, ("wall", w)))
    return out


def _own_residual(W, q, r, mu):
    """Independent check of the fc2d law: || r - P_K(r - rho (u' + mu|u_T| e_N)) || / scale per contact,
    P_K the projection on the cone |r_T| <= mu r_N, rho = 1/mean diag(W) (zero iff r solves the problem)."""
    u = W @ r + q
    rho = 1.0 / max(np.mean(np.diag(W)), 1e-300)
    err = 0.0
    for c in range(len(mu)):
        rc, uc = r[2 * c:2 * c + 2], u[2 * c:2 * c + 2]
        y = rc - rho * (uc + np.array([mu[c] * abs(uc[1]), 0.0]))
        yn, yt = y
        if abs(yt) <= mu[c] * yn:  # inside the cone
            proj = y
        elif mu[c] * abs(yt) <= -yn:  # inside the polar cone
            proj = np.zeros(2)
        else:  # onto the boundary ray (1, mu sign yt) / sqrt(1 + mu^2)
            s = (yn + mu[c] * abs(yt)) / (1.0 + mu[c] ** 2)
            proj = np.array([s, mu[c] * s * np.sign(yt)])
        err += float(np.sum((rc - proj) ** 2))
    scale = max(np.linalg.norm(r), rho * np.linalg.norm(q), 1e-300)
    return np.sqrt(err) / scale


def _solve_rolling(W, q, mu, rho, tol, max_iter, max_residual):
    """Siconos' rolling fc2d NSGS on u' = W r + q, r = (r_N, r_T, r_R) per contact."""
    nc = len(mu)
    problem = rolling_problem(3, W, q, mu, rho)
    options = sn.SolverOptions(sn.SICONOS_ROLLING_FRICTION_2D_NSGS)
    options.iparam[sn.SICONOS_IPARAM_MAX_ITER] = max_iter
    options.dparam[sn.SICONOS_DPARAM_TOL] = tol
    r, u = np.zeros(3 * nc), np.zeros(3 * nc)
    info = sn.rolling_fc2d_driver(problem, r, u, options)
    iters = int(options.iparam[sn.SICONOS_IPARAM_ITER_DONE])
    res = float(options.dparam[sn.SICONOS_DPARAM_RESIDU])
    if info != 0 or not res <= max_residual:
        raise RuntimeError(f"Siconos rolling fc2d NSGS failed: info={info}, iterations={iters}, "
                           f"residual={res:.3e} (limit {max_residual:g})")
    return r, info, iters, res


def solve_step(discs, walls, contacts, dt, gravity, mu, solver="nsgs", tol=1e-12, max_iter=100000,
               max_residual=1e-8, max_gap=0.0, rolling_limit=None):
    """One implicit step (see module docstring). contacts: list of (i, j) or (i, ('wall', w)); None means
    find_contacts(discs, walls, max_gap). mu: scalar or one value per contact. solver: "nsgs" | "lemke"
    (rolling_limit given: rolling fc2d NSGS, rolling_limit rho [m] scalar or per contact).
    Returns {"contacts": [dict(pair, n, t, gap, gap_new, p, q, r_N, r_T, u_N, u_T, m, u_R)], "vel": (nd, 3) array
    of (vx, vy, omega), "info", "iterations", "residual" (Siconos dparam[1]), "check_residual" (own)}.
    Raises RuntimeError if either residual exceeds max_residual."""
    x, rad, m, inertia, fixed = _disc_arrays(discs)
    nd = len(discs)
    if contacts is None:
        contacts = find_contacts(discs, walls, max_gap)
    nc = len(contacts)
    mu = np.broadcast_to(np.asarray(mu, float), (nc,)).copy()
    minv = np.zeros(3 * nd)  # diagonal M^-1, zero for fixed discs
    for i in range(nd):
        if not fixed[i]:
            minv[3 * i:3 * i + 3] = (1.0 / m[i], 1.0 / m[i], 1.0 / inertia[i])
    v0 = np.array([[*d.get("vel", (0.0, 0.0)), d.get("angvel", 0.0)] for d in discs], float).reshape(-1)
    fext = np.zeros(3 * nd)
    fext[0::3], fext[1::3] = m * gravity[0], m * gravity[1]
    v_free = v0 + dt * minv * fext  # v_free = v0 + dt M^-1 f_ext

    k = 2 if rolling_limit is None else 3  # unknowns per contact: (N, T) or (N, T, R)
    H = np.zeros((3 * nd, k * nc))
    geo = []
    for c, (i, j) in enumerate(contacts):
        n, g0 = _geometry(discs, walls, (i, j))
        t = np.array([-n[1], n[0]])
        geo.append((n, t, g0))
        a = slice(3 * i, 3 * i + 2)
        if isinstance(j, tuple):  # wall: u_N = n.v_a, u_T = t.v_a - r_a w_a
            H[a, k * c], H[a, k * c + 1], H[3 * i + 2, k * c + 1] = n, t, -rad[i]
        else:  # u_N = n.(v_b - v_a), u_T = t.(v_a - v_b) + r_a w_a + r_b w_b
            b = slice(3 * j, 3 * j + 2)
            H[a, k * c], H[b, k * c] = -n, n
            H[a, k * c + 1], H[b, k * c + 1] = t, -t
            H[3 * i + 2, k * c + 1], H[3 * j + 2, k * c + 1] = rad[i], rad[j]
        if k == 3:  # u_R = w_a - w_b (a wall: w_a)
            H[3 * i + 2, k * c + 2] = 1.0
            if not isinstance(j, tuple):
                H[3 * j + 2, k * c + 2] = -1.0
    W = H.T @ (minv[:, None] * H)  # W = H^T M^-1 H
    q = H.T @ v_free
    q[0::k] += np.array([g[2] for g in geo]) / dt  # Signorini on the new gap: u'_N = u_N + g0/dt

    r, info, iters, res, own = np.zeros(k * nc), 0, 0, 0.0, 0.0
    if nc:
        if np.any(np.diag(W) <= 0.0):
            raise ValueError("a contact has a zero diagonal in W (both bodies fixed?)")
        if k == 3:
            rho = np.broadcast_to(np.asarray(rolling_limit, float), (nc,))
            r, info, iters, res = _solve_rolling(W, q, mu, rho, tol, max_iter, max_residual)
        else:
            sid = {"nsgs": sn.SICONOS_FRICTION_2D_NSGS, "lemke": sn.SICONOS_FRICTION_2D_LEMKE}[solver]
            options = sn.SolverOptions(sid)
            options.iparam[sn.SICONOS_IPARAM_MAX_ITER] = max_iter
            options.dparam[sn.SICONOS_DPARAM_TOL] = tol
            problem = sn.FrictionContactProblem(2, nc, np.ascontiguousarray(W), q.copy(), mu.copy())
            u = np.zeros(2 * nc)
            info = sn.fc2d_driver(problem, r, u, options)
            iters = int(options.iparam[sn.SICONOS_IPARAM_ITER_DONE])
            res = float(options.dparam[sn.SICONOS_DPARAM_RESIDU])
            own = _own_residual(W, q, r, mu)
            # info = 0 may come with a large error (Lemke on piles of a few rows does): check both residuals.
            if info != 0 or not res <= max_residual or not own <= max_residual:
                raise RuntimeError(f"Siconos fc2d {solver} failed: info={info}, iterations={iters}, "
                                   f"dparam residual={res:.3e}, own residual={own:.3e} (limit {max_residual:g})")
    v = v_free + minv * (H @ r)  # v = v_free + M^-1 H r
    u = H.T @ v  # u_N, u_T (, u_R) without the g0/dt shift
    out = []
    for c, pair in enumerate(contacts):
        n, t, g0 = geo[c]
        out.append(dict(pair=pair, n=n, t=t, gap=g0, gap_new=g0 + dt * u[k * c], r_N=r[k * c], r_T=r[k * c + 1],
                        p=r[k * c] / dt, q=-r[k * c + 1] / dt, u_N=u[k * c], u_T=u[k * c + 1],
                        m=-r[k * c + 2] / dt if k == 3 else 0.0, u_R=u[k * c + 2] if k == 3 else 0.0))
    return dict(contacts=out, vel=v.reshape(nd, 3), info=info, iterations=iters, residual=res,
                check_residual=own, W=W, q=q)


def _disc(x, y, r=0.5, m=1.0, **kw):
    return dict(pos=(x, y), radius=r, mass=m, inertia=0.5 * m * r * r, **kw)


def _show(name, res):
    print(f"== {name}: info {res['info']}, {res['iterations']} iterations, residual {res['residual']:.2e}, "
          f"own check {res['check_residual']:.2e}")
    for c in res["contacts"]:
        print(f"   {str(c['pair']):16s} gap {c['gap']:+.4e}  p {c['p']:+.6f}  q {c['q']:+.6f}  "
              f"u_N {c['u_N']:+.2e}  u_T {c['u_T']:+.2e}")
    for i, vel in enumerate(res["vel"]):
        print(f"   disc {i}: v = ({vel[0]:+.6e}, {vel[1]:+.6e}), omega = {vel[2]:+.6e}")


if __name__ == "__main__":
    g, floor = (0.0, -9.81), [dict(point=(0.0, 0.0), normal=(0.0, 1.0))]
    R = 0.5

    # 1. One disc resting on the floor: p = m g, q = 0, v = 0.
    res = solve_step([_disc(0, R)], floor, None, 1e-3, g, 0.3)
    _show("1 disc at rest", res)
    c = res["contacts"][0]
    assert abs(c["p"] - 9.81) < 1e-9 and abs(c["q"]) < 1e-9 and np.abs(res["vel"]).max() < 1e-12

    # 2. Vertical stack of 3 discs: p = 3mg, 2mg, mg.
    res = solve_step([_disc(0, R + 2 * R * k) for k in range(3)], floor, None, 1e-3, g, 0.3)
    _show("stack of 3", res)
    p = sorted((c["p"] for c in res["contacts"]), reverse=True)
    assert np.allclose(p, [29.43, 19.62, 9.81], rtol=1e-9) and np.abs(res["vel"]).max() < 1e-12

    # 3. Sliding disc, v0 = 1: t = (-1, 0) so u_T = -vx - r w < 0, q = mu p sign(u_T) = -mu p;
    #    vx = v0 - mu g dt, vy = 0, omega = (torque r q) dt / I < 0 (friction spins it towards rolling).
    dt, mu = 1e-3, 0.3
    res = solve_step([_disc(0, R, vel=(1.0, 0.0), angvel=0.0)], floor, None, dt, g, mu)
    _show("sliding disc", res)
    c, vel = res["contacts"][0], res["vel"][0]
    assert abs(c["p"] - 9.81) < 1e-9 and c["u_T"] < 0 and abs(c["q"] + mu * c["p"]) < 1e-9
    assert abs(vel[0] - (1.0 - mu * 9.81 * dt)) < 1e-12 and abs(vel[1]) < 1e-12
    assert abs(vel[2] - R * c["q"] * dt / (0.5 * R * R)) < 1e-12 and vel[2] < 0

    # 4. 3-disc pyramid, base discs 0.01 r apart, mu = 0.5: static, ground forces 1.5 m g.
    s = 0.01 * R
    xb = R + s / 2
    h = np.sqrt((2 * R) ** 2 - xb ** 2)
    discs = [_disc(-xb, R), _disc(xb, R), _disc(0, R + h)]
    res = solve_step(discs, floor, find_contacts(discs, floor, 0.1 * R), 1e-3, g, 0.5)
    _show("3-disc pyramid", res)
    ground = [c["p"] for c in res["contacts"] if isinstance(c["pair"][1], tuple)]
    assert np.allclose(ground, 1.5 * 9.81, rtol=1e-9) and np.abs(res["vel"]).max() < 1e-9

    # 5. 6-disc pyramid (base 3 with gaps, 2, 1), from rest, dt = 0.01: NSGS vs Lemke.
    #    mu = 0.5 has (at least) two exact solutions of the same (W, q, mu): Lemke finds the static one, NSGS
    #    (with this contact order) a collapse where the outer base discs roll outward without slip and every
    #    loaded contact sticks. The pile is also hyperstatic (loop ground-0-3-1-ground), so static forces are
    #    not unique either (mu = 0.6: same v = 0, forces differ). Both are checked as solutions, and
    #    agreement to 1e-6 is asserted at mu = 0.3, where the pile slides and the solution is unique.
    xs = [-2 * xb, 0.0, 2 * xb]
    discs = [_disc(x, R) for x in xs] + [_disc(-xb, R + h), _disc(xb, R + h), _disc(0, R + 2 * h)]
    cts = find_contacts(discs, floor, 0.1 * R)
    for mu in (0.5, 0.3):
        res, lem = (solve_step(discs, floor, cts, 0.01, g, mu, solver=sv) for sv in ("nsgs", "lemke"))
        _show(f"6-disc pyramid, mu = {mu}, NSGS", res)
        _show(f"6-disc pyramid, mu = {mu}, Lemke", lem)
        f_n = np.array([[c["p"], c["q"]] for c in res["contacts"]])
        f_l = np.array([[c["p"], c["q"]] for c in lem["contacts"]])
        df, dv = np.abs(f_n - f_l).max() / np.abs(f_n).max(), np.abs(res["vel"] - lem["vel"]).max()
        print(f"   NSGS vs Lemke: max force difference {df:.2e} (relative), max velocity difference {dv:.2e}"
              + ("  -> two different exact solutions (non-uniqueness)" if df > 1e-6 else "  -> agree"))
        if mu == 0.3:
            assert df < 1e-6 and dv < 1e-6 * np.abs(res["vel"]).max()
    print("all self-checks passed")
