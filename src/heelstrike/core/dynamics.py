"""Equations of motion of the four-segment body on a compliant surface.

The physics of ``shared/MODEL.md``: six generalized coordinates
q = (x, y, phi, theta1, theta2, theta3), solved as one system. The foot is the
floating base (link 0, two sliding joints and one rotary joint, the "hard
constraint" of the thesis, section V.D); shank, thigh and trunk hang on it.

The mass matrix and bias forces come from the bodies' centre-of-mass Jacobians in
one pass (Kane's form, `mass_and_bias`). Recursive Newton-Euler inverse dynamics
(thesis Eqs. 4.4-4.8, `rnea`) gives the joint reaction forces every run reports,
and is the tests' cross-check of M (the unit-acceleration method, Eqs. 4.10-4.13)
and of h (zero accelerations).
"""

import numpy as np
from numba import njit

from . import layout as L


@njit(cache=True)
def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


@njit(cache=True)
def foot_offset(P, phi, u_index):
    """World offset of the foot point stored at P[u_index], P[u_index + 1]."""
    u = P[u_index]
    v = P[u_index + 1]
    c = np.cos(phi)
    s = np.sin(phi)
    return c * u - s * v, s * u + c * v


@njit(cache=True)
def rnea(P, q, qd, qdd, gravity, joint_force, joint_torque, support=0.0):
    """Recursive Newton-Euler inverse dynamics over the floating foot.

    Returns the generalized force Q = M(q) qdd + h(q, qd) - J_hip^T (0, support)
    (h with gravity `gravity` along -y; `support` a vertical force on the trunk at
    the hip). Fills `joint_force` (3, 2) with the force on the outboard segment
    from the inboard one at ankle, knee and hip, and `joint_torque` (3,) with the
    joint torques (ankle, knee, hip) that this motion requires, each acting
    counter-clockwise on the outboard segment.
    """
    # forward pass: joint and centre-of-mass accelerations, from the foot up
    dx, dy = foot_offset(P, q[2], L.ANKLE_U)
    w0 = qd[2]
    al0 = qdd[2]
    jx = q[0] + dx                      # distal joint of the current link
    jy = q[1] + dy
    ajx = qdd[0] - al0 * dy - w0 * w0 * dx
    ajy = qdd[1] + al0 * dx - w0 * w0 * dy
    # one allocation for the three small tables (this runs at every evaluation)
    scratch = np.empty((10, 2))
    joint_pos = scratch[0:4]            # ankle, knee, hip, trunk top
    com_pos = scratch[4:7]
    com_acc = scratch[7:10]
    joint_pos[0, 0] = jx
    joint_pos[0, 1] = jy
    for i in range(3):
        b = L.LINK0 + L.LINK_STRIDE * i
        length = P[b + L.L_LENGTH]
        frac = P[b + L.L_COM]
        th = q[3 + i]
        w = qd[3 + i]
        al = qdd[3 + i]
        ex = np.cos(th)
        ey = np.sin(th)
        # acceleration of a point at distance r along the link from its distal joint
        tx = al * -ey - w * w * ex
        ty = al * ex - w * w * ey
        com_pos[i, 0] = jx + frac * length * ex
        com_pos[i, 1] = jy + frac * length * ey
        com_acc[i, 0] = ajx + frac * length * tx
        com_acc[i, 1] = ajy + frac * length * ty
        jx += length * ex
        jy += length * ey
        ajx += length * tx
        ajy += length * ty
        joint_pos[i + 1, 0] = jx
        joint_pos[i + 1, 1] = jy

    # backward pass: Newton and Euler on each link, trunk down
    fx_out = 0.0        # force on the next link out from this one (its joint force)
    fy_out = 0.0
    tau_out = 0.0
    for i in range(2, -1, -1):
        b = L.LINK0 + L.LINK_STRIDE * i
        m = P[b + L.L_MASS]
        inertia = P[b + L.L_INERTIA]
        fx = m * com_acc[i, 0] + fx_out
        fy = m * (com_acc[i, 1] + gravity) + fy_out
        rx = com_pos[i, 0]
        ry = com_pos[i, 1]
        tau = (inertia * qdd[3 + i] + tau_out
               - _cross(joint_pos[i, 0] - rx, joint_pos[i, 1] - ry, fx, fy)
               + _cross(joint_pos[i + 1, 0] - rx, joint_pos[i + 1, 1] - ry, fx_out, fy_out))
        if i == 2:
            # the support acts at the trunk's distal joint, so it adds no moment
            # about that joint: the torque above holds, the joint force carries less
            fy -= support
        joint_force[i, 0] = fx
        joint_force[i, 1] = fy
        joint_torque[i] = tau
        fx_out = fx
        fy_out = fy
        tau_out = tau

    m0 = P[L.FOOT_MASS]
    f_ext_x = m0 * qdd[0] + fx_out
    f_ext_y = m0 * (qdd[1] + gravity) + fy_out
    m_ext = P[L.FOOT_INERTIA] * al0 + tau_out + _cross(dx, dy, fx_out, fy_out)
    Q = np.empty(6)
    Q[0] = f_ext_x
    Q[1] = f_ext_y
    Q[2] = m_ext - joint_torque[0]
    Q[3] = joint_torque[0] - joint_torque[1]
    Q[4] = joint_torque[1] - joint_torque[2]
    Q[5] = joint_torque[2]
    return Q


@njit(cache=True)
def mass_and_bias(P, q, qd, M, h, scratch):
    """M(q) and h(q, qd) in one pass, written into M (6, 6) and h (6,) (Kane's form):

        M = sum m J_v^T J_v + I J_w^T J_w,   h = sum m J_v^T (dJ_v/dt qd + g y_hat)

    over the four bodies. The centre-of-mass Jacobians of a planar chain are columns
    of unit vectors and lever arms, and its J_w are constant (so rotation adds
    nothing to h): a few dozen multiplications, no recursion. `scratch` is (4, 6).
    The tests check M against Lagrange's equations (SymPy) and against the thesis's
    unit-acceleration method (six passes of `rnea`, Eqs. 4.10-4.13), and h against
    both Lagrange and `rnea`.
    """
    g = P[L.GRAVITY]
    M[:, :] = 0.0
    m0 = P[L.FOOT_MASS]
    M[0, 0] = m0
    M[1, 1] = m0
    M[2, 2] = P[L.FOOT_INERTIA]
    for r in range(6):
        h[r] = 0.0
    h[1] = m0 * g
    dx, dy = foot_offset(P, q[2], L.ANKLE_U)
    w0 = qd[2]
    # J_v columns of the current link's centre of mass (x, y, phi, theta1..3), and the
    # lever arms l_j de/dtheta_j of the links
    jx = scratch[0]
    jy = scratch[1]
    lever_x = scratch[2]
    lever_y = scratch[3]
    # centripetal acceleration (zero joint accelerations) of the current link's distal
    # joint, starting at the ankle
    ax = -w0 * w0 * dx
    ay = -w0 * w0 * dy
    for i in range(3):
        b = L.LINK0 + L.LINK_STRIDE * i
        m = P[b + L.L_MASS]
        length = P[b + L.L_LENGTH]
        frac = P[b + L.L_COM]
        c = np.cos(q[3 + i])
        s = np.sin(q[3 + i])
        w = qd[3 + i]
        lever_x[i] = -length * s
        lever_y[i] = length * c
        jx[:] = 0.0
        jy[:] = 0.0
        jx[0] = 1.0
        jy[1] = 1.0
        jx[2] = -dy
        jy[2] = dx
        for j in range(i):
            jx[3 + j] = lever_x[j]
            jy[3 + j] = lever_y[j]
        jx[3 + i] = frac * lever_x[i]
        jy[3 + i] = frac * lever_y[i]
        com_ax = ax - frac * length * w * w * c
        com_ay = ay - frac * length * w * w * s + g
        for r in range(4 + i):
            h[r] += m * (jx[r] * com_ax + jy[r] * com_ay)
            for col in range(r, 4 + i):
                M[r, col] += m * (jx[r] * jx[col] + jy[r] * jy[col])
        M[3 + i, 3 + i] += P[b + L.L_INERTIA]
        ax -= length * w * w * c
        ay -= length * w * w * s
    for r in range(6):
        for col in range(r):
            M[r, col] = M[col, r]


@njit(cache=True)
def mass_matrix(P, q):
    """M(q) (`mass_and_bias`)."""
    M = np.empty((6, 6))
    h = np.empty(6)
    mass_and_bias(P, q, np.zeros(6), M, h, np.empty((4, 6)))
    return M


@njit(cache=True)
def bias_forces(P, q, qd):
    """h(q, qd): centrifugal, Coriolis and gravity terms (`mass_and_bias`)."""
    M = np.empty((6, 6))
    h = np.empty(6)
    mass_and_bias(P, q, qd, M, h, np.empty((4, 6)))
    return h


@njit(cache=True)
def support_force(P, t):
    """Vertical force of the trailing leg on the trunk at the hip, N (layout.SUPPORT_*):
    F0 at t = 0, unloading smoothly (zero slope at both ends) to 0 at t = T."""
    duration = P[L.SUPPORT_DURATION]
    if duration <= 0.0 or t >= duration:
        return 0.0
    return P[L.SUPPORT_FORCE] * 0.5 * (1.0 + np.cos(np.pi * max(t, 0.0) / duration))


@njit(cache=True)
def hip_vertical_jacobian(P, q):
    """d(hip height)/dq: the generalized force of a unit vertical force at the hip."""
    J = np.zeros(6)
    dx, _ = foot_offset(P, q[2], L.ANKLE_U)
    J[1] = 1.0
    J[2] = dx
    for i in range(2):
        J[3 + i] = P[L.LINK0 + L.LINK_STRIDE * i + L.L_LENGTH] * np.cos(q[3 + i])
    return J


@njit(cache=True)
def point_kinematics(P, q, qd, point):
    """World position, velocity and COM offset of contact point `point`."""
    dx, dy = foot_offset(P, q[2], L.HEEL_U + 2 * point)
    w0 = qd[2]
    return (q[0] + dx, q[1] + dy, qd[0] - w0 * dy, qd[1] + w0 * dx, dx, dy)


@njit(cache=True)
def normal_law(P, depth, rate):
    """Unclipped normal-force expression and its spring part, for depth > 0.

    linear:        F = k depth + c rate               (Kelvin-Voigt)
    hunt-crossley: F = k depth^n (1 + 1.5 alpha rate)
    """
    k = P[L.STIFFNESS]
    if P[L.CONTACT_LAW] == L.LAW_LINEAR:
        spring = k * depth
        return spring + P[L.DAMPING] * rate, spring
    spring = k * max(depth, 0.0) ** P[L.EXPONENT]
    return spring * (1.0 + 1.5 * P[L.DISSIPATION] * rate), spring


@njit(cache=True)
def elastic_energy(P, depth):
    if depth <= 0.0:
        return 0.0
    n = 1.0 if P[L.CONTACT_LAW] == L.LAW_LINEAR else P[L.EXPONENT]
    return P[L.STIFFNESS] * depth ** (n + 1.0) / (n + 1.0)


@njit(cache=True)
def _spring(a, z, b):
    """a z^b, without the power function for the common linear element."""
    return a * z if b == 1.0 else a * z ** b


@njit(cache=True)
def _element(P, k, z, closes_chain, closing_deflection):
    """(deflection, spring force, damping) of layer element k; the element that closes
    an engaged chain takes the depth left over by the others."""
    b = L.LAYER0 + k * L.LAYER_STRIDE
    zi = max(closing_deflection if closes_chain else z[k], 0.0)
    spring = _spring(P[b + L.E_A], zi, P[b + L.E_B])
    return zi, spring, P[b + L.E_C0] + P[b + L.E_BETA] * spring


@njit(cache=True)
def _chain_rest(P, p, z):
    """Deflection of all but the last element of point p's chain."""
    first = p * L.MAX_LAYERS
    rest = 0.0
    for i in range(int(P[L.LAYER_COUNT + p]) - 1):
        rest += z[first + i]
    return rest


@njit(cache=True)
def _chain_force(P, p, depth, rate, z, engaged, rest):
    """(force, elastic energy) of point p's chain of elements in series (`layered_chain`)."""
    n = int(P[L.LAYER_COUNT + p])
    first = p * L.MAX_LAYERS
    # a second pass over the (at most MAX_LAYERS) elements in `layered_chain` instead
    # of scratch arrays: this runs at every right-hand-side evaluation
    num = rate
    den = 0.0
    elastic = 0.0
    for i in range(n):
        zi, spring, damper = _element(P, first + i, z, engaged and i == n - 1, depth - rest)
        elastic += spring * zi / (P[L.LAYER0 + (first + i) * L.LAYER_STRIDE + L.E_B] + 1.0)
        num += spring / damper
        den += 1.0 / damper
    return (num / den if engaged else 0.0), elastic


@njit(cache=True)
def layered_chain(P, p, depth, rate, z, engaged, zdot):
    """Force of the chain of elements in series at point p; fills zdot for its elements.

    Each element i is a massless Kelvin-Voigt element with spring s_i = a_i z_i^b_i
    and damping d_i = c0_i + beta_i s_i. In series every element carries the same
    force F, so z_i' = (F - s_i) / d_i; while the chain is engaged the deflections
    add up to the point's depth, sum z_i' = depth rate, which gives
    F = (rate + sum s_i / d_i) / sum 1 / d_i. The last element's deflection is then
    depth - sum of the others (its state only tracks it). Disengaged, F = 0 and
    each element relaxes on its own. Returns (F, dissipated power, elastic energy).
    """
    n = int(P[L.LAYER_COUNT + p])
    first = p * L.MAX_LAYERS
    rest = _chain_rest(P, p, z)
    force, elastic = _chain_force(P, p, depth, rate, z, engaged, rest)
    dissipation = 0.0
    for i in range(n):
        _, spring, damper = _element(P, first + i, z, engaged and i == n - 1, depth - rest)
        rate_i = (force - spring) / damper
        zdot[first + i] = rate_i
        dissipation += damper * rate_i * rate_i
    return force, dissipation, elastic


@njit(cache=True)
def event_functions(P, x, g):
    """Fill g (N_POINTS, 2) with the functions whose zeros switch the contact.

    MODEL.md laws: g[p, 0] = depth of point p (touchdown / liftoff); g[p, 1] is
    positive while the law pushes (its zero is where the force would clip to
    zero): k depth + c rate for `linear`, 1 + 1.5 alpha rate for `hunt-crossley`.
    Layered law: g[p, 0] = depth - total deflection of the chain (the foot
    reaches the recovering chain), g[p, 1] = the engaged chain's force.
    """
    q = x[L.Q:L.Q + 6]
    qd = x[L.QD:L.QD + 6]
    law = P[L.CONTACT_LAW]
    zdot = np.empty(2 * L.MAX_LAYERS)
    for p in range(L.N_POINTS):
        _, y, _, vy, _, _ = point_kinematics(P, q, qd, p)
        depth = -y
        rate = -vy
        if law == L.LAW_LAYERED:
            total = 0.0
            for i in range(int(P[L.LAYER_COUNT + p])):
                total += x[L.LAYERS + p * L.MAX_LAYERS + i]
            g[p, 0] = depth - total
            g[p, 1], _, _ = layered_chain(P, p, depth, rate, x[L.LAYERS:L.FLAGS], True, zdot)
        else:
            g[p, 0] = depth
            if law == L.LAW_LINEAR:
                g[p, 1] = P[L.STIFFNESS] * depth + P[L.DAMPING] * rate
            else:
                g[p, 1] = 1.0 + 1.5 * P[L.DISSIPATION] * rate


@njit(cache=True)
def active_from_state(P, x, active):
    """Contact flags of the MODEL.md laws from the state alone: pushing iff both
    event functions > 0 (the thesis's clipping; used by the fixed-step methods)."""
    g = np.empty((L.N_POINTS, 2))
    event_functions(P, x, g)
    for p in range(L.N_POINTS):
        active[p] = g[p, 0] > 0.0 and g[p, 1] > 0.0


@njit(cache=True)
def contact_forces(P, x, active, forces, energy, zdot):
    """Fill forces (N_POINTS, 2) with (Ft, Fn) at each point; return Q_contact.

    energy[0] receives the dissipated power (MODEL.md: sum_p (Fn - spring) rate -
    Ft xdot_p; layered: the dampers' sum d z'^2 - Ft xdot_p), energy[1] the
    elastic energy. zdot receives the layer deflection rates. A point with
    active[p] False carries no force (the flag, set by events, keeps the force law
    smooth inside an integration step).
    """
    q = x[L.Q:L.Q + 6]
    qd = x[L.QD:L.QD + 6]
    layered = P[L.CONTACT_LAW] == L.LAW_LAYERED
    Q = np.zeros(6)
    dissipation = 0.0
    elastic = 0.0
    zdot[:] = 0.0
    for p in range(L.N_POINTS):
        _, y, vx, vy, dx, dy = point_kinematics(P, q, qd, p)
        depth = -y
        rate = -vy
        fn = 0.0
        if layered:
            fn, chain_loss, chain_energy = layered_chain(P, p, depth, rate, x[L.LAYERS:L.FLAGS],
                                                         active[p], zdot)
            if not active[p]:
                fn = 0.0
            dissipation += chain_loss
            elastic += chain_energy
        else:
            spring = 0.0
            if active[p]:
                fn, spring = normal_law(P, depth, rate)
            elif depth > 0.0:
                _, spring = normal_law(P, depth, rate)
            dissipation += (fn - spring) * rate
            elastic += elastic_energy(P, depth)
        ft = 0.0
        if P[L.FRICTION] == L.FRICTION_COULOMB and fn != 0.0:
            ft = -P[L.MU] * fn * np.tanh(vx / P[L.SLIP_VELOCITY])
        forces[p, 0] = ft
        forces[p, 1] = fn
        Q[0] += ft
        Q[1] += fn
        Q[2] += _cross(dx, dy, ft, fn)
        dissipation -= ft * vx
    energy[0] = dissipation
    energy[1] = elastic
    return Q


@njit(cache=True)
def joint_torques(P, q, qd):
    """Controller torques (ankle, knee, hip), N*m, counter-clockwise on the outboard segment."""
    tau = np.zeros(3)
    kind = P[L.CONTROL]
    if kind == L.CONTROL_ABSOLUTE_PD:
        for j in range(3):
            tau[j] = -P[L.KP + j] * (q[3 + j] - P[L.GOAL + j]) - P[L.KD + j] * qd[3 + j]
    elif kind == L.CONTROL_RELATIVE_PD:
        for j in range(3):
            rel = q[3 + j] - q[2 + j]
            rel_rate = qd[3 + j] - qd[2 + j]
            tau[j] = -P[L.KP + j] * (rel - P[L.GOAL + j]) - P[L.KD + j] * rel_rate
    if P[L.GRAVITY_COMP] != 0.0:
        # torques that hold the current posture still on a fixed foot
        jf = np.empty((3, 2))
        jt = np.empty(3)
        rnea(P, q, np.zeros(6), np.zeros(6), P[L.GRAVITY], jf, jt)
        for j in range(3):
            tau[j] += jt[j]
    return tau


@njit(cache=True)
def torque_generalized(tau):
    """Q_tau = (0, 0, -ta, ta - tk, tk - th, th): virtual work on the relative angles."""
    Q = np.zeros(6)
    Q[2] = -tau[0]
    Q[3] = tau[0] - tau[1]
    Q[4] = tau[1] - tau[2]
    Q[5] = tau[2]
    return Q


@njit(cache=True)
def accelerations(P, q, qd, tau, Q_contact):
    """Solve M qdd = Q_tau + Q_contact - h on the free coordinates. Q_contact is
    overwritten with the right-hand side (the callers build it for this call only)."""
    # one allocation for M, h, qdd and mass_and_bias's scratch (this runs at every
    # evaluation, where allocations were a third of the cost)
    buf = np.empty((12, 6))
    M = buf[0:6]
    h = buf[6]
    qdd = buf[7]
    mass_and_bias(P, q, qd, M, h, buf[8:12])
    # Q_tau = (0, 0, -ta, ta - tk, tk - th, th), written out: no temporaries
    rhs = Q_contact
    rhs[0] -= h[0]
    rhs[1] -= h[1]
    rhs[2] += -tau[0] - h[2]
    rhs[3] += tau[0] - tau[1] - h[3]
    rhs[4] += tau[1] - tau[2] - h[4]
    rhs[5] += tau[2] - h[5]
    qdd[:] = 0.0
    for j in range(6):
        if not np.isfinite(rhs[j]):
            # a diverging trial stage: report NaN so the integrator rejects the step
            # (or stops with its status) instead of the solve failing
            qdd[:] = np.nan
            return qdd
    n = 0
    for j in range(6):
        if P[L.FREE + j] != 0.0:
            n += 1
    if n == 6:
        qdd[:] = rhs
        solve_spd(M, qdd)
        return qdd
    if n == 0:
        return qdd
    Mf = np.empty((n, n))
    bf = np.empty(n)
    a = 0
    for j in range(6):
        if P[L.FREE + j] == 0.0:
            continue
        bf[a] = rhs[j]
        c = 0
        for k in range(6):
            if P[L.FREE + k] != 0.0:
                Mf[a, c] = M[j, k]
                c += 1
        a += 1
    sol = solve_spd(Mf, bf)
    a = 0
    for j in range(6):
        if P[L.FREE + j] != 0.0:
            qdd[j] = sol[a]
            a += 1
    return qdd


@njit(cache=True)
def solve_spd(A, b):
    """Solve A x = b for a symmetric positive definite A by Cholesky, in place
    (A and b are overwritten). For the 6 x 6 mass matrix this is several times
    cheaper than a LAPACK call from compiled code."""
    n = b.shape[0]
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        d = np.sqrt(d)
        A[j, j] = d
        for i in range(j + 1, n):
            v = A[i, j]
            for k in range(j):
                v -= A[i, k] * A[j, k]
            A[i, j] = v / d
    for i in range(n):                  # L y = b
        v = b[i]
        for k in range(i):
            v -= A[i, k] * b[k]
        b[i] = v / A[i, i]
    for i in range(n - 1, -1, -1):      # L^T x = y
        v = b[i]
        for k in range(i + 1, n):
            v -= A[k, i] * b[k]
        b[i] = v / A[i, i]
    return b


@njit(cache=True)
def _forward(P, x, active, forces, energy, zdot):
    """Contact and support forces, joint torques and accelerations at state x:
    (tau, qdd, support force, its power)."""
    q = x[L.Q:L.Q + 6]
    qd = x[L.QD:L.QD + 6]
    Qc = contact_forces(P, x, active, forces, energy, zdot)
    support = support_force(P, x[L.TIME])
    power = 0.0
    if support != 0.0:
        J = hip_vertical_jacobian(P, q)
        for j in range(6):
            Qc[j] += J[j] * support
            power += J[j] * qd[j] * support
    tau = joint_torques(P, q, qd)
    return tau, accelerations(P, q, qd, tau, Qc), support, power


@njit(cache=True)
def rhs(P, x, active, xdot):
    """Time derivative of the state x (layout.py) with contact flags `active`."""
    qd = x[L.QD:L.QD + 6]
    forces = np.empty((L.N_POINTS, 2))
    energy = np.empty(2)
    zdot = np.empty(2 * L.MAX_LAYERS)
    tau, qdd, _, support_power = _forward(P, x, active, forces, energy, zdot)
    for j in range(6):
        xdot[L.Q + j] = qd[j]
        xdot[L.QD + j] = qdd[j]
    xdot[L.DISSIPATED] = energy[0]
    xdot[L.ACTUATOR] = (tau[0] * (qd[3] - qd[2]) + tau[1] * (qd[4] - qd[3])
                        + tau[2] * (qd[5] - qd[4])) + support_power
    for i in range(2 * L.MAX_LAYERS):
        xdot[L.LAYERS + i] = zdot[i]
    for p in range(L.N_POINTS):
        xdot[L.FLAGS + p] = 0.0
    xdot[L.TIME] = 1.0


@njit(cache=True)
def observe(P, x, out):
    """Fill `out` (N_OBS,) with the reported quantities at state x (see layout.OBS_NAMES)."""
    q = x[L.Q:L.Q + 6]
    qd = x[L.QD:L.QD + 6]
    active = np.empty(L.N_POINTS, dtype=np.bool_)
    for p in range(L.N_POINTS):
        active[p] = x[L.FLAGS + p] > 0.5        # the flags the integrator used
    forces = np.empty((L.N_POINTS, 2))
    energy = np.empty(2)
    zdot = np.empty(2 * L.MAX_LAYERS)
    tau, qdd, support, _ = _forward(P, x, active, forces, energy, zdot)
    jf = np.empty((3, 2))
    jt = np.empty(3)
    rnea(P, q, qd, qdd, P[L.GRAVITY], jf, jt, support)

    fn_sum = 0.0
    moment = 0.0
    point_y = np.empty(L.N_POINTS)
    for p in range(L.N_POINTS):
        px, py, _, _, _, _ = point_kinematics(P, q, qd, p)
        point_y[p] = py
        fn_sum += forces[p, 1]
        moment += forces[p, 1] * px
    M = mass_matrix(P, q)
    kinetic = 0.5 * qd @ (M @ qd)
    g = P[L.GRAVITY]
    potential = P[L.FOOT_MASS] * g * q[1]
    dx, dy = foot_offset(P, q[2], L.ANKLE_U)
    jy = q[1] + dy
    for i in range(3):
        b = L.LINK0 + L.LINK_STRIDE * i
        length = P[b + L.L_LENGTH]
        s = np.sin(q[3 + i])
        potential += P[b + L.L_MASS] * g * (jy + P[b + L.L_COM] * length * s)
        jy += length * s

    out[0] = forces[0, 0] + forces[1, 0]
    out[1] = fn_sum
    out[2] = forces[0, 0]
    out[3] = forces[0, 1]
    out[4] = forces[1, 0]
    out[5] = forces[1, 1]
    out[6] = moment / fn_sum if fn_sum > 0.0 else np.nan
    for j in range(3):
        out[7 + 2 * j] = jf[j, 0]
        out[8 + 2 * j] = jf[j, 1]
    out[13] = jf[1, 0] * np.cos(q[3]) + jf[1, 1] * np.sin(q[3])
    out[14] = tau[0]
    out[15] = tau[1]
    out[16] = tau[2]
    out[17] = kinetic
    out[18] = potential
    out[19] = energy[1]
    out[20] = point_y[0]
    out[21] = point_y[1]
    for j in range(6):
        out[22 + j] = qdd[j]
    out[28] = support


@njit(cache=True)
def observe_grf(P, states):
    """Vertical GRF (N) per row of `states`: the normal contact law alone (no friction,
    energy or dynamics), as `contact_forces` computes it."""
    out = np.empty(states.shape[0])
    layered = P[L.CONTACT_LAW] == L.LAW_LAYERED
    for i in range(states.shape[0]):
        x = states[i]
        q = x[L.Q:L.Q + 6]
        qd = x[L.QD:L.QD + 6]
        z = x[L.LAYERS:L.FLAGS]
        total = 0.0
        for p in range(L.N_POINTS):
            if x[L.FLAGS + p] <= 0.5:
                continue
            _, y, _, vy, _, _ = point_kinematics(P, q, qd, p)
            if layered:
                fn, _ = _chain_force(P, p, -y, -vy, z, True, _chain_rest(P, p, z))
            else:
                fn, _ = normal_law(P, -y, -vy)
            total += fn
        out[i] = total
    return out


@njit(cache=True)
def observe_knee(P, states, rows, out):
    """Knee axial force (N) and knee torque (N*m) of observe() for the listed rows of
    `states`, into out[row, 0:2]."""
    forces = np.empty((L.N_POINTS, 2))
    energy = np.empty(2)
    zdot = np.empty(2 * L.MAX_LAYERS)
    active = np.empty(L.N_POINTS, dtype=np.bool_)
    jf = np.empty((3, 2))
    jt = np.empty(3)
    for row in rows:
        x = states[row]
        for p in range(L.N_POINTS):
            active[p] = x[L.FLAGS + p] > 0.5
        tau, qdd, support, _ = _forward(P, x, active, forces, energy, zdot)
        q = x[L.Q:L.Q + 6]
        rnea(P, q, x[L.QD:L.QD + 6], qdd, P[L.GRAVITY], jf, jt, support)
        out[row, 0] = jf[1, 0] * np.cos(q[3]) + jf[1, 1] * np.sin(q[3])
        out[row, 1] = tau[1]


@njit(cache=True)
def observe_all(P, states):
    """observe() for every row of `states`."""
    out = np.empty((states.shape[0], L.N_OBS))
    for i in range(states.shape[0]):
        observe(P, states[i], out[i])
    return out


@njit(cache=True)
def body_points(P, q):
    """World positions (6, 2) of heel, toe, ankle, knee, hip and trunk top, for drawing."""
    out = np.empty((6, 2))
    for k, index in enumerate((L.HEEL_U, L.TOE_U, L.ANKLE_U)):
        dx, dy = foot_offset(P, q[2], index)
        out[k, 0] = q[0] + dx
        out[k, 1] = q[1] + dy
    for i in range(3):
        length = P[L.LINK0 + L.LINK_STRIDE * i + L.L_LENGTH]
        out[3 + i, 0] = out[2 + i, 0] + length * np.cos(q[3 + i])
        out[3 + i, 1] = out[2 + i, 1] + length * np.sin(q[3 + i])
    return out
