"""Integrators for the hybrid (contact / no contact) equations of motion.

`adaptive` is an explicit Dormand-Prince 5(4) method (the tableau of scipy's
RK45, with its 4th-order dense output) that treats contact make and break as
events: the contact flags are fixed inside a step, so the right-hand side is
smooth there; a step in which an event function changes sign is shortened to
end just past the root (located by bisection on the dense output), and the
flags switch at the step boundary. A run's peak force then does not depend on
where a step happened to fall, and the linear law's force jump at touchdown
lands exactly on a step boundary.

`fixed_step` is the thesis's family (Euler, Heun, RK4) with the force clipped
at every stage, as the thesis code did.
"""

import numpy as np
from numba import njit
from scipy.integrate._ivp.rk import RK45

from . import layout as L
from .dynamics import active_from_state, event_functions, point_kinematics, rhs

_C = np.array(RK45.C, dtype=np.float64)
_A = np.array(RK45.A, dtype=np.float64)
_B = np.array(RK45.B, dtype=np.float64)
_E = np.array(RK45.E, dtype=np.float64)
_DENSE = np.array(RK45.P, dtype=np.float64)
_N_STAGES = 6

# status codes shared with heelstrike.simulate
OK = 0
NON_FINITE = 1
STEP_UNDERFLOW = 2
TOO_MANY_STEPS = 3
RUNAWAY = 4
EVENT_OVERFLOW = 5
STATUS_TEXT = {
    OK: "ok",
    NON_FINITE: "the state became non-finite (NaN or infinite)",
    STEP_UNDERFLOW: "the step size fell below 1e-13 s (the problem is too stiff or is diverging)",
    TOO_MANY_STEPS: "the step limit was reached",
    RUNAWAY: "a velocity exceeded 1000 m/s or rad/s (energy blow-up)",
    EVENT_OVERFLOW: "more than the maximum number of contact events (chattering contact)",
}

# event kinds recorded in the event log
TOUCHDOWN = 0
LIFTOFF = 1
CLIP = 2
REENGAGE = 3
EVENT_NAMES = ("touchdown", "liftoff", "clip", "reengage")

MAX_SPEED = 1.0e3
# event roots closer than this (s) switch together (a flat foot lands on both points)
SIMULTANEOUS = 1e-10
# a run that stops this close to its end (relative) is complete
END_TOLERANCE = 1e-12


@njit(cache=True)
def _rk_step(P, t, y, h, active, K, y_new):
    """One Dormand-Prince step; K[0] must hold f(t, y). Fills K[1:] and y_new."""
    n = y.shape[0]
    ytmp = np.empty(n)
    f = np.empty(n)
    for s in range(1, _N_STAGES):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += _A[s, j] * K[j, i]
            ytmp[i] = y[i] + h * acc
        rhs(P, ytmp, active, f)
        K[s, :] = f
    for i in range(n):
        acc = 0.0
        for j in range(_N_STAGES):
            acc += _B[j] * K[j, i]
        y_new[i] = y[i] + h * acc
    rhs(P, y_new, active, f)
    K[_N_STAGES, :] = f


@njit(cache=True)
def _error_norm(K, h, y, y_new, rtol, atol):
    n = y.shape[0]
    total = 0.0
    for i in range(n):
        err = 0.0
        for j in range(_N_STAGES + 1):
            err += _E[j] * K[j, i]
        scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        r = h * err / scale
        total += r * r
    return np.sqrt(total / n)


@njit(cache=True)
def _dense(K, h, y, theta, out):
    """4th-order dense output at t + theta h."""
    n = y.shape[0]
    p1 = theta
    p2 = theta * theta
    p3 = p2 * theta
    p4 = p3 * theta
    for i in range(n):
        acc = 0.0
        for j in range(_N_STAGES + 1):
            kj = K[j, i]
            acc += kj * (_DENSE[j, 0] * p1 + _DENSE[j, 1] * p2 + _DENSE[j, 2] * p3
                         + _DENSE[j, 3] * p4)
        out[i] = y[i] + h * acc


@njit(cache=True)
def _crossed(g, inside, pushing, p, k, layered):
    """Has event function (p, k) left the side the flags say it is on?

    MODEL.md laws: the depth (k = 0) is watched always, the pushing function
    (k = 1) while the point is inside. Layered law: an engaged chain watches only
    its force (k = 1, disengage at zero; its gap is zero by construction), a
    disengaged one only the gap (k = 0, engage when the foot reaches the chain).
    """
    if layered:
        if k == 0:
            return (not inside[p]) and g[p, 0] > 0.0
        return inside[p] and g[p, 1] <= 0.0
    if k == 0:
        return (g[p, 0] > 0.0) != inside[p]
    return inside[p] and ((g[p, 1] > 0.0) != pushing[p])


@njit(cache=True)
def _interpolate(D, hermite, h, y, theta, out):
    """The state at t + theta h inside a step from y: Dormand-Prince's dense output
    (D = its stages K) or the cubic Hermite interpolant (D = f(y), y_new, f(y_new))."""
    if hermite:
        _hermite(y, D[0], D[1], D[2], h, theta, out)
    else:
        _dense(D, h, y, theta, out)


@njit(cache=True)
def _locate(P, D, hermite, h, y, inside, pushing, p, k, layered):
    """Bisection on the step's interpolant: smallest theta in (0, 1] past the root."""
    n = y.shape[0]
    yt = np.empty(n)
    g = np.empty((L.N_POINTS, 2))
    lo = 0.0
    hi = 1.0
    for _ in range(60):
        if (hi - lo) * h < 1e-14:
            break
        mid = 0.5 * (lo + hi)
        _interpolate(D, hermite, h, y, mid, yt)
        event_functions(P, yt, g)
        if _crossed(g, inside, pushing, p, k, layered):
            hi = mid
        else:
            lo = mid
    return hi


@njit(cache=True)
def _scan_events(P, D, hermite, h, y, y_new, g, inside, pushing, layered, theta_fn):
    """Did any contact switching function change sign in this step? Fills theta_fn with
    each function's root (2.0: none) and returns the earliest."""
    event_functions(P, y_new, g)
    theta_event = 2.0
    for p in range(L.N_POINTS):
        for k in range(2):
            theta_fn[p, k] = 2.0
            if _crossed(g, inside, pushing, p, k, layered):
                theta_fn[p, k] = _locate(P, D, hermite, h, y, inside, pushing, p, k, layered)
                theta_event = min(theta_event, theta_fn[p, k])
    return theta_event


@njit(cache=True)
def _write_samples(D, hermite, h, y, t, sample_times, i_sample, samples):
    """Interpolate the samples that fall inside the step [t, t + h]; returns the next."""
    while i_sample < sample_times.shape[0] and sample_times[i_sample] <= t + h:
        # straight into the row: a slice copy per sample cost more than the interpolation
        _interpolate(D, hermite, h, y, (sample_times[i_sample] - t) / h, samples[i_sample])
        i_sample += 1
    return i_sample


@njit(cache=True)
def _hold(samples, sample_times, i_sample, y, t_until):
    """Write y into the samples up to t_until (the start; the end of a finished run)."""
    while i_sample < sample_times.shape[0] and sample_times[i_sample] <= t_until:
        samples[i_sample, :] = y
        i_sample += 1
    return i_sample


@njit(cache=True)
def _depth(P, y, p):
    _, py, _, _, _, _ = point_kinematics(P, y[L.Q:L.Q + 6], y[L.QD:L.QD + 6], p)
    return -py


@njit(cache=True)
def _diverged(y):
    for i in range(y.shape[0]):
        if not np.isfinite(y[i]):
            return NON_FINITE
    for j in range(6):
        if abs(y[L.QD + j]) > MAX_SPEED:
            return RUNAWAY
    return OK


@njit(cache=True)
def _initial_flags(P, y, g, inside, pushing, active, layered):
    """Contact flags at the start; written into the state."""
    event_functions(P, y, g)
    for p in range(L.N_POINTS):
        if layered:
            # engaged when the foot starts inside: the caller splits the depth
            # among the elements (gap 0), so test the depth itself
            inside[p] = _depth(P, y, p) > 0.0 and g[p, 1] > 0.0
            pushing[p] = inside[p]
        else:
            inside[p] = g[p, 0] > 0.0
            pushing[p] = g[p, 1] > 0.0
        active[p] = inside[p] and pushing[p]
        y[L.FLAGS + p] = 1.0 if active[p] else 0.0


@njit(cache=True)
def _switch(P, y, t, g, theta_fn, theta_event, h, inside, pushing, active, layered,
            event_log, n_events):
    """Switch every function whose root lies within SIMULTANEOUS s of the first, log it,
    and write the new flags into the state. Returns the event count (-1: log full)."""
    for p in range(L.N_POINTS):
        for k in range(2):
            if (theta_fn[p, k] - theta_event) * h > SIMULTANEOUS:
                continue
            if n_events >= event_log.shape[0]:
                return -1
            if layered:
                # engage (the foot reaches the chain) or disengage (force zero)
                inside[p] = k == 0
                pushing[p] = k == 0
                kind = TOUCHDOWN if k == 0 else LIFTOFF
            elif k == 0:
                inside[p] = not inside[p]
                kind = TOUCHDOWN if inside[p] else LIFTOFF
                if inside[p]:
                    event_functions(P, y, g)
                    pushing[p] = g[p, 1] > 0.0
            else:
                pushing[p] = not pushing[p]
                kind = REENGAGE if pushing[p] else CLIP
            event_log[n_events, 0] = t
            event_log[n_events, 1] = p
            event_log[n_events, 2] = kind
            n_events += 1
    for p in range(L.N_POINTS):
        active[p] = inside[p] and pushing[p]
        y[L.FLAGS + p] = 1.0 if active[p] else 0.0
    return n_events


@njit(cache=True)
def _before_step(n_steps, max_steps, t, t_end, h, h_max, samples, sample_times, i_sample, y):
    """The checks before each step of an adaptive integrator: (go on?, status, the step
    size to try). A run that an event step ended a round-off short of t_end is complete:
    the rest of the samples hold y."""
    if n_steps >= max_steps:
        return False, TOO_MANY_STEPS, h
    if t_end - t <= END_TOLERANCE * max(1.0, abs(t_end)):
        _hold(samples, sample_times, i_sample, y, np.inf)
        return False, OK, h
    h = min(h, h_max, t_end - t)
    if h < 1e-13:
        return False, STEP_UNDERFLOW, h
    return True, OK, h


@njit(cache=True)
def _shrink(err, exponent):
    """Step-size factor after a rejected step of an embedded pair whose error goes as
    h^exponent (a non-finite error: the smallest factor)."""
    if not np.isfinite(err):
        return 0.2
    return max(0.2, 0.9 * err ** (-1.0 / exponent))


@njit(cache=True)
def _growth(err, exponent, cap, rejected):
    """Step-size factor for the next step after an accepted one (at most 1 right after
    a rejection)."""
    factor = cap if err == 0.0 else min(cap, 0.9 * err ** (-1.0 / exponent))
    return min(1.0, factor) if rejected else factor


@njit(cache=True)
def _record(stats, n_steps, n_rejected, n_rhs, n_events, t):
    stats[0] = n_steps
    stats[1] = n_rejected
    stats[2] = n_rhs
    stats[3] = n_events
    stats[4] = t


@njit(cache=True)
def adaptive(P, x0, t0, t_end, sample_times, rtol, atol, h_max, max_steps,
             samples, event_log, stats):
    """Integrate from t0 to t_end, writing the state at `sample_times` into `samples`.

    event_log (max_events, 3) receives rows (t, point, kind); stats receives
    (n_steps, n_rejected, n_rhs, n_events, t_reached). Returns a status code.
    """
    n = x0.shape[0]
    y = x0.copy()
    y_new = np.empty(n)
    K = np.empty((_N_STAGES + 1, n))
    g = np.empty((L.N_POINTS, 2))
    inside = np.empty(L.N_POINTS, dtype=np.bool_)
    pushing = np.empty(L.N_POINTS, dtype=np.bool_)
    active = np.empty(L.N_POINTS, dtype=np.bool_)
    theta_fn = np.empty((L.N_POINTS, 2))
    layered = P[L.CONTACT_LAW] == L.LAW_LAYERED
    _initial_flags(P, y, g, inside, pushing, active, layered)

    t = t0
    i_sample = _hold(samples, sample_times, 0, y, t0)

    n_steps = 0
    n_rejected = 0
    n_rhs = 1
    n_events = 0
    rhs(P, y, active, K[0])
    h = min(h_max, 1e-5, t_end - t0)
    status = OK
    while t < t_end:
        go, status, h = _before_step(n_steps, max_steps, t, t_end, h, h_max, samples,
                                     sample_times, i_sample, y)
        if not go:
            break
        step_rejected = False
        while True:
            _rk_step(P, t, y, h, active, K, y_new)
            n_rhs += _N_STAGES
            err = _error_norm(K, h, y, y_new, rtol, atol)
            if err < 1.0 and np.isfinite(err):
                break
            n_rejected += 1
            step_rejected = True
            h *= _shrink(err, 5.0)
            if h < 1e-13:
                break
        if h < 1e-13:
            status = STEP_UNDERFLOW
            break
        factor = _growth(err, 5.0, 10.0, step_rejected)

        theta_event = _scan_events(P, K, False, h, y, y_new, g, inside, pushing, layered,
                                   theta_fn)
        h_taken = h
        if theta_event <= 1.0:
            # redo the step to just past the earliest root: smooth on that interval
            h_taken = max(theta_event * h, 1e-13)
            _rk_step(P, t, y, h_taken, active, K, y_new)
            n_rhs += _N_STAGES

        t_new = t + h_taken
        i_sample = _write_samples(K, False, h_taken, y, t, sample_times, i_sample, samples)
        y[:] = y_new
        t = t_new
        n_steps += 1
        status = _diverged(y)
        if status != OK:
            break

        if theta_event > 1.0:
            K[0, :] = K[_N_STAGES, :]        # first same as last
            h *= factor
            continue
        n_events = _switch(P, y, t, g, theta_fn, theta_event, h, inside, pushing, active,
                           layered, event_log, n_events)
        if n_events < 0:
            status = EVENT_OVERFLOW
            break
        rhs(P, y, active, K[0])
        n_rhs += 1
    _record(stats, n_steps, n_rejected, n_rhs, n_events, t)
    return status


# --- linearly implicit: ROS34PW2 ----------------------------------------------------
# Rang & Angermann (2005), BIT 45:761: a Rosenbrock-W method with 4 stages, order 3,
# an embedded order-2 solution, L-stable, and of order 3 with any approximation of
# the Jacobian (so one Jacobian serves many steps). Coefficients as in MATLODE
# (Coefficients_ROS34PW2.m) and PETSc's TSROSWRA34PW2.
_RGAMMA = 0.435866521508459
_RA = np.array([[0.0, 0.0, 0.0, 0.0],
                [0.87173304301691801, 0.0, 0.0, 0.0],
                [0.84457060015369423, -0.11299064236484185, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0]])
_RG = np.array([[0.0, 0.0, 0.0, 0.0],
                [-0.87173304301691801, 0.0, 0.0, 0.0],
                [-0.90338057013044082, 0.054180672388095326, 0.0, 0.0],
                [0.24212380706095346, -1.2232505839045147, 0.54526025533510214, 0.0]])
_RB = np.array([0.24212380706095346, -1.2232505839045147, 1.5452602553351020,
                0.43586652150845900])
_RBHAT = np.array([0.37810903145819369, -0.096042292212423178, 0.5,
                   0.21793326075422950])
_R_STAGES = 4
# the Jacobian's first columns are q then qdot, adjacent (`_jacobian_columns`, `_factor`)
assert L.Q == 0 and L.QD == L.N_Q
# a Jacobian older than this many accepted steps is recomputed
JACOBIAN_AGE = 5


@njit(cache=True)
def _jacobian_columns(P):
    """The state components the right-hand side depends on: q and qdot first, in
    order (`_factor` relies on it), then the layer deflections in use and the time.
    (The energy accumulators and the flags feed nothing back; their columns are zero.)"""
    cols = np.empty(L.N_STATE, dtype=np.int64)
    n = 0
    for j in range(2 * L.N_Q):
        cols[n] = L.Q + j
        n += 1
    if P[L.CONTACT_LAW] == L.LAW_LAYERED:
        for p in range(L.N_POINTS):
            for i in range(int(P[L.LAYER_COUNT + p])):
                cols[n] = L.LAYERS + p * L.MAX_LAYERS + i
                n += 1
    if P[L.SUPPORT_DURATION] > 0.0:
        cols[n] = L.TIME
        n += 1
    return cols[:n]


@njit(cache=True)
def _coupled_rows():
    """The rows outside `_jacobian_columns` whose rates depend on the state: the energy
    accumulators. (The flags, unused layers and the time have constant rates; a test
    checks this on every contact law, layer count, support and fixed coordinates.)"""
    return np.array([L.DISSIPATED, L.ACTUATOR])


@njit(cache=True)
def _jacobian(P, y, active, f0, cols, J, work, f1):
    """Forward-difference Jacobian of rhs on the columns `cols`, stored compact:
    J[:, a] = d rhs / d y[cols[a]] (the other columns are zero). The rows of q are
    exact: q' = qdot. Returns the rhs count."""
    work[:] = y
    for a in range(cols.shape[0]):
        c = cols[a]
        step = 1.5e-8 * max(1.0, abs(y[c]))
        work[c] = y[c] + step
        rhs(P, work, active, f1)
        for i in range(y.shape[0]):
            J[i, a] = (f1[i] - f0[i]) / step
        work[c] = y[c]
    for i in range(L.N_Q):
        J[L.Q + i, :] = 0.0
        J[L.Q + i, L.N_Q + i] = 1.0
    return cols.shape[0]


@njit(cache=True)
def _factor(J, h, cols, W, piv):
    """Factor the step's matrix I - h gamma J on the columns `cols`.

    The rows of q say k_q = b_q + h gamma k_qdot, which eliminates k_q: what is left is
    the block of qdot, the layers and the time (`cols[6:]`, 11 of 17 unknowns for a
    two-layer chain), W = I - hg J_rr - hg^2 J_rq, LU-factored in place with partial
    pivoting. False if singular. `_solve_stage` recovers the rest."""
    m = cols.shape[0] - L.N_Q
    hg = h * _RGAMMA
    for a in range(m):
        row = cols[L.N_Q + a]
        for b in range(m):
            W[a, b] = -hg * J[row, L.N_Q + b]
        for b in range(L.N_Q):                  # through k_q = b_q + hg k_qdot
            W[a, b] -= hg * hg * J[row, b]
        W[a, a] += 1.0
    for k in range(m):
        p = k
        big = abs(W[k, k])
        for i in range(k + 1, m):
            if abs(W[i, k]) > big:
                big = abs(W[i, k])
                p = i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(m):
                tmp = W[k, j]
                W[k, j] = W[p, j]
                W[p, j] = tmp
        for i in range(k + 1, m):
            factor = W[i, k] / W[k, k]
            W[i, k] = factor
            if factor != 0.0:
                for j in range(k + 1, m):
                    W[i, j] -= factor * W[k, j]
    return True


@njit(cache=True)
def _solve_stage(W, piv, J, h, cols, others, b, work):
    """Solve (I - h gamma J) k = b in place with the factors of `_factor`: the reduced
    block, then k_q = b_q + hg k_qdot, then k_B = b_B + hg J_B k for the rows outside
    `cols` whose rates depend on the state (`others`)."""
    m = cols.shape[0] - L.N_Q
    hg = h * _RGAMMA
    for a in range(m):
        row = cols[L.N_Q + a]
        acc = 0.0
        for j in range(L.N_Q):
            acc += J[row, j] * b[L.Q + j]
        work[a] = b[row] + hg * acc
    _solve_factored(W, piv, work, m)
    for a in range(m):
        b[cols[L.N_Q + a]] = work[a]
    for j in range(L.N_Q):
        b[L.Q + j] += hg * work[j]
    for i in others:
        acc = 0.0
        for a in range(cols.shape[0]):
            acc += J[i, a] * b[cols[a]]
        b[i] += hg * acc


@njit(cache=True)
def _solve_factored(W, piv, b, n):
    """Solve with the LU factors of `_factor` for the first n entries of b, in place."""
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        acc = b[i]
        for j in range(i):
            acc -= W[i, j] * b[j]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= W[i, j] * b[j]
        b[i] = acc / W[i, i]


@njit(cache=True)
def _ros_step(P, y, h, active, f0, J, W, piv, cols, others, K, y_new, y_hat, arg, f, g, work):
    """One ROS34PW2 step of size h (W already factored for this h):
    (I - h gamma J) k_i = h f(y + sum a_ij k_j) + h J sum g_ij k_j."""
    n = y.shape[0]
    m = cols.shape[0]
    for s in range(_R_STAGES):
        if s == 0:
            f[:] = f0
        else:
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += _RA[s, j] * K[j, i]
                arg[i] = y[i] + acc
            rhs(P, arg, active, f)
        # g = sum_j g_sj k_j on the Jacobian's columns, then K_s = h (f + J g)
        for a in range(m):
            acc = 0.0
            for j in range(s):
                acc += _RG[s, j] * K[j, cols[a]]
            g[a] = acc
        for i in range(n):
            acc = f[i]
            if s > 0:
                for a in range(m):
                    acc += J[i, a] * g[a]
            K[s, i] = h * acc
        _solve_stage(W, piv, J, h, cols, others, K[s], work)
    for i in range(n):
        a = 0.0
        b = 0.0
        for s in range(_R_STAGES):
            a += _RB[s] * K[s, i]
            b += _RBHAT[s] * K[s, i]
        y_new[i] = y[i] + a
        y_hat[i] = y[i] + b


@njit(cache=True)
def _hermite(y0, f0, y1, f1, h, theta, out):
    """Cubic Hermite interpolant on a step (third order, as the method)."""
    t2 = theta * theta
    t3 = t2 * theta
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = t3 - 2.0 * t2 + theta
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = t3 - t2
    for i in range(y0.shape[0]):
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i]


@njit(cache=True)
def rosenbrock(P, x0, t0, t_end, sample_times, rtol, atol, h_max, max_steps,
               samples, event_log, stats):
    """As `adaptive`, with the linearly implicit ROS34PW2 method: for stiff contact and
    friction, where the explicit method's step is bounded by stability. Events and
    samples use the cubic Hermite interpolant of each step."""
    n = x0.shape[0]
    y = x0.copy()
    H = np.empty((3, n))        # the step's Hermite data: f(y), y_new, f(y_new)
    f0 = H[0]
    y_new = H[1]
    f1 = H[2]
    y_hat = np.empty(n)
    arg = np.empty(n)
    f = np.empty(n)
    g_stage = np.empty(n)
    K = np.empty((_R_STAGES, n))
    cols = _jacobian_columns(P)
    J = np.zeros((n, cols.shape[0]))      # compact: J[:, a] is the column cols[a]
    W = np.empty((cols.shape[0], cols.shape[0]))
    piv = np.empty(n, dtype=np.int64)
    work = np.empty(n)
    g = np.empty((L.N_POINTS, 2))
    inside = np.empty(L.N_POINTS, dtype=np.bool_)
    pushing = np.empty(L.N_POINTS, dtype=np.bool_)
    active = np.empty(L.N_POINTS, dtype=np.bool_)
    theta_fn = np.empty((L.N_POINTS, 2))
    layered = P[L.CONTACT_LAW] == L.LAW_LAYERED
    others = _coupled_rows()
    _initial_flags(P, y, g, inside, pushing, active, layered)

    t = t0
    i_sample = _hold(samples, sample_times, 0, y, t0)

    n_steps = 0
    n_rejected = 0
    n_events = 0
    rhs(P, y, active, f0)
    n_rhs = 1 + _jacobian(P, y, active, f0, cols, J, work, f1)
    age = 0
    h = min(h_max, 1e-5, t_end - t0)
    status = OK
    while t < t_end:
        go, status, h = _before_step(n_steps, max_steps, t, t_end, h, h_max, samples,
                                     sample_times, i_sample, y)
        if not go:
            break
        step_rejected = False
        while True:
            ok = _factor(J, h, cols, W, piv)
            err = np.inf
            if ok:
                _ros_step(P, y, h, active, f0, J, W, piv, cols, others, K, y_new, y_hat, arg,
                          f, g_stage, work)
                n_rhs += _R_STAGES - 1
                total = 0.0
                for i in range(n):
                    scale = atol + rtol * max(abs(y[i]), abs(y_new[i]))
                    r = (y_new[i] - y_hat[i]) / scale
                    total += r * r
                err = np.sqrt(total / n)
            if err < 1.0 and np.isfinite(err):
                break
            n_rejected += 1
            if step_rejected and age > 0:
                # rejected twice in a row: a stale Jacobian may be the reason
                n_rhs += _jacobian(P, y, active, f0, cols, J, work, f1)
                age = 0
            step_rejected = True
            h *= _shrink(err, 3.0)
            if h < 1e-13:
                break
        if h < 1e-13:
            status = STEP_UNDERFLOW
            break
        factor = _growth(err, 3.0, 5.0, step_rejected)
        rhs(P, y_new, active, f1)
        n_rhs += 1

        theta_event = _scan_events(P, H, True, h, y, y_new, g, inside, pushing, layered,
                                   theta_fn)
        h_taken = h
        if theta_event <= 1.0:
            # redo the step to just past the earliest root: smooth on that interval
            h_taken = max(theta_event * h, 1e-13)
            if not _factor(J, h_taken, cols, W, piv):
                status = NON_FINITE
                break
            _ros_step(P, y, h_taken, active, f0, J, W, piv, cols, others, K, y_new, y_hat,
                      arg, f, g_stage, work)
            rhs(P, y_new, active, f1)
            n_rhs += _R_STAGES

        t_new = t + h_taken
        i_sample = _write_samples(H, True, h_taken, y, t, sample_times, i_sample, samples)
        y[:] = y_new
        t = t_new
        n_steps += 1
        age += 1
        status = _diverged(y)
        if status != OK:
            break

        if theta_event > 1.0:
            f0[:] = f1
            h *= factor
            if age >= JACOBIAN_AGE:
                n_rhs += _jacobian(P, y, active, f0, cols, J, work, f1)
                age = 0
            continue
        n_events = _switch(P, y, t, g, theta_fn, theta_event, h, inside, pushing, active,
                           layered, event_log, n_events)
        if n_events < 0:
            status = EVENT_OVERFLOW
            break
        rhs(P, y, active, f0)
        n_rhs += 1 + _jacobian(P, y, active, f0, cols, J, work, f1)
        age = 0
    _record(stats, n_steps, n_rejected, n_rhs, n_events, t)
    return status


FIXED_EULER = 0
FIXED_HEUN = 1
FIXED_RK4 = 2


@njit(cache=True)
def _rhs_clipped(P, y, active, out):
    # the thesis's stepping: the contact force is clipped at every evaluation
    active_from_state(P, y, active)
    rhs(P, y, active, out)


@njit(cache=True)
def _store_flags(P, y, active):
    active_from_state(P, y, active)
    for p in range(L.N_POINTS):
        y[L.FLAGS + p] = 1.0 if active[p] else 0.0


@njit(cache=True)
def fixed_step(P, x0, t0, n_steps, dt, stride, method, samples, stats):
    """Fixed-step Euler, Heun or classical RK4; stores every `stride`-th state.

    stats receives (n_steps, 0, n_rhs, 0, t_reached). Returns a status code.
    """
    n = x0.shape[0]
    y = x0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    ytmp = np.empty(n)
    active = np.empty(L.N_POINTS, dtype=np.bool_)
    _store_flags(P, y, active)
    samples[0, :] = y
    n_rhs = 0
    status = OK
    step = 0
    t = t0
    for step in range(1, n_steps + 1):
        _rhs_clipped(P, y, active, k1)
        if method == FIXED_EULER:
            y += dt * k1
            n_rhs += 1
        elif method == FIXED_HEUN:
            ytmp[:] = y + dt * k1
            _rhs_clipped(P, ytmp, active, k2)
            y += 0.5 * dt * (k1 + k2)
            n_rhs += 2
        else:
            ytmp[:] = y + 0.5 * dt * k1
            _rhs_clipped(P, ytmp, active, k2)
            ytmp[:] = y + 0.5 * dt * k2
            _rhs_clipped(P, ytmp, active, k3)
            ytmp[:] = y + dt * k3
            _rhs_clipped(P, ytmp, active, k4)
            y += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            n_rhs += 4
        t = t0 + step * dt
        status = _diverged(y)
        if status != OK:
            break
        if step % stride == 0:
            _store_flags(P, y, active)
            samples[step // stride, :] = y
    _record(stats, step, 0, n_rhs, 0, t)
    return status
