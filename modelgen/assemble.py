"""Compose a hybrid model from chosen modules of the thesis.

Contract: assemble(description) -> HybridModelBuilder, where description is the structural
part of a crane description (a plain dict, the only input that changes the expression graph):

    {"name": str, "modules": ["crane", "hydraulics", ...],
     "crane": {"joints": ["revolute", ...], "alpha_deg": [90, 0, 0]},
     "hydraulics": {"joints": [2, 3]}}

What a missing module would provide becomes a prescribed input: without "hydraulics" every
joint torque is an input; with it, the joints it actuates take the cylinder torque (3.40) and
the others keep a torque input (the king has no slewing drive in the thesis). Without a
payload module the boom tip load is an input (force on the boom tip, n-frame).
"""
from __future__ import annotations

import math

import casadi as ca

from . import cylinder as cyl
from . import dh, frames, rnea, valve
from .joint_friction import joint_friction
from .model import HybridModelBuilder

KNOWN_MODULES = ("crane", "hydraulics")
LATCH_VALUES = {"free": 0, "extended_end": 1, "retracted_end": -1}


def _crane_chain(b: HybridModelBuilder, structure: dict) -> dh.DHChain:
    kinds = tuple(structure["joints"])
    n = len(kinds)
    return dh.DHChain(
        kinds=kinds,
        alpha=tuple(math.radians(a) for a in structure["alpha_deg"]),
        a=ca.vertcat(*[b.param(f"joint{i + 1}.a", "m") for i in range(n)]),
        d0=ca.vertcat(*[b.param(f"joint{i + 1}.d", "m") for i in range(n)]),
        theta0=ca.vertcat(*[b.param(f"joint{i + 1}.theta_offset", "rad") for i in range(n)]),
    )


def _links(b: HybridModelBuilder, n: int) -> list[rnea.LinkInertia]:
    links = []
    for i in range(1, n + 1):
        c = b.param(f"link{i}.inertia", "kg m^2", 6, "about the centre of mass in frame i: xx yy zz xy xz yz")
        inertia = ca.vertcat(ca.horzcat(c[0], c[3], c[4]), ca.horzcat(c[3], c[1], c[5]), ca.horzcat(c[4], c[5], c[2]))
        links.append(rnea.LinkInertia(b.param(f"link{i}.mass", "kg"), b.param(f"link{i}.com", "m", 3,
                                                                               "r_{i,Ci}^i"), inertia))
    return links


def _cylinder(b: HybridModelBuilder, j: int):
    pre = f"cyl{j}."
    geometry = cyl.CylinderGeometry(
        b.param(pre + "k_arm", "m"), b.param(pre + "l_arm", "m"), b.param(pre + "angle_offset", "rad"),
        b.param(pre + "rod_length", "m"), b.param(pre + "stroke", "m"), b.param(pre + "buffer_length", "m"))
    chambers = cyl.CylinderChambers(
        b.param(pre + "area_piston", "m^2"), b.param(pre + "area_annulus", "m^2"),
        b.param(pre + "dead_volume_piston_side", "m^3"), b.param(pre + "dead_volume_rod_side", "m^3"),
        b.param("hydraulics.bulk_modulus", "Pa"), b.param(pre + "internal_leakage", "m^3/(s Pa)"),
        b.param(pre + "external_leakage", "m^3/(s Pa)"), b.param(pre + "viscous_friction", "N s/m"))
    return geometry, chambers


def _add_hydraulic_joint(b: HybridModelBuilder, j: int, q, dq, fluid: valve.FluidProperties):
    """States, guards, events and outputs of the cylinder on joint j; returns (tau, p1, p2 states)."""
    geometry, chambers = _cylinder(b, j)
    pre = f"cyl{j}."
    p1 = b.state(f"p1_j{j}", "Pa", f"piston-side chamber pressure, cylinder of joint {j}")
    p2 = b.state(f"p2_j{j}", "Pa", f"rod-side chamber pressure, cylinder of joint {j}")
    spool = b.state(f"spool_j{j}", "1", f"relative spool position of the valve of joint {j}")
    spool_rate = b.state(f"spool_rate_j{j}", "1/s")
    command = b.input(f"spool_cmd_j{j}", "1", f"spool command of joint {j}, saturated to [-1, 1]")
    latch = b.mode(f"latch_j{j}", LATCH_VALUES, 0,
                   f"piston of joint {j} stopped in a buffer zone until a command away from that end")
    command_sat = ca.fmin(ca.fmax(command, -1), 1)
    reference = ca.if_else(latch == 0, command_sat, 0)  # (3.46): in a buffer zone the spool is closed
    supply = b.param(pre + "supply_pressure", "Pa")
    ret = b.param(pre + "return_pressure", "Pa")
    q1, q2 = valve.four_way_valve_flows(fluid, b.param(pre + "area_coefficient", "m^2"), spool, supply, ret, p1, p2)
    dp1, dp2 = chambers.pressure_rates(geometry, q, dq, p1, p2, q1, q2)
    b.derivative(p1, dp1)
    b.derivative(p2, dp2)
    b.derivative(spool, spool_rate)
    b.derivative(spool_rate, valve.spool_acceleration(
        spool, spool_rate, reference, b.param("hydraulics.spool_natural_frequency", "rad/s"),
        b.param("hydraulics.spool_damping_ratio", "1")))

    up = f"upper_buffer_j{j}"
    low = f"lower_buffer_j{j}"
    cmd = f"spool_cmd_j{j}"
    b.guard(up, "m", geometry.upper_buffer_guard(q), "x_p - (x_s - l_b): > 0 in the extended-end buffer")
    b.guard(low, "m", geometry.lower_buffer_guard(q), "l_b - x_p: > 0 in the retracted-end buffer")
    b.guard(cmd, "1", command, "the spool command's sign")
    x_p = geometry.piston_position(q)
    v1, v2 = chambers.volumes(geometry, x_p)
    b.guard(f"volume1_j{j}", "m^3", v1)
    b.guard(f"volume2_j{j}", "m^3", v2)
    mode = f"latch_j{j}"
    b.transition(f"piston j{j} enters the extended-end buffer", mode, 0, 1, {up: 1, cmd: 1})
    b.transition(f"piston j{j} enters the retracted-end buffer", mode, 0, -1, {low: 1, cmd: -1})
    b.transition(f"piston j{j} released by a retract command", mode, 1, 0, {cmd: -1})
    b.transition(f"piston j{j} released by an extend command", mode, -1, 0, {cmd: 1})
    for name, side in ((f"volume1_j{j}", "piston-side"), (f"volume2_j{j}", "rod-side")):
        b.termination(name, -1, f"the piston of joint {j} ran through its buffer zone into the end stop "
                                f"({side} chamber volume reached zero): the joint moved too fast for the "
                                f"buffer length cyl{j}.buffer_length, or, if the piston was not near its "
                                f"end, the integration went unstable (try a smaller dt)")

    tau = chambers.joint_torque(geometry, q, dq, p1, p2)
    b.output(f"x_p_j{j}", "m", x_p, f"piston position of joint {j}")
    b.output(f"v_p_j{j}", "m/s", geometry.moment_arm(q) * dq)
    b.output(f"p1_j{j}", "Pa", p1)
    b.output(f"p2_j{j}", "Pa", p2)
    b.output(f"spool_j{j}", "1", spool)
    b.output(f"spool_ref_j{j}", "1", reference, "spool reference after the buffer-zone latch")
    b.output(f"latch_j{j}", "1", latch)
    b.output(f"rod_force_j{j}", "N", chambers.rod_force(geometry, q, dq, p1, p2))
    b.output(f"tau_j{j}", "N m", tau)

    # (3.69)-(3.73): pressures that hold the static torque, with p1 + p2 = p_s + p_r.
    def equilibrium(static_torque):
        force = static_torque / geometry.moment_arm(q)
        p2_eq = (chambers.area_piston * (supply + ret) - force) / (chambers.area_piston + chambers.area_annulus)
        return supply + ret - p2_eq, p2_eq

    return tau, (p1, p2), equilibrium


def assemble(description: dict) -> HybridModelBuilder:
    """Build the hybrid model of the described module set."""
    modules = list(description["modules"])
    unknown = [m for m in modules if m not in KNOWN_MODULES]
    if unknown or "crane" not in modules:
        raise ValueError(f"modules {modules}: 'crane' is required and the known modules are {list(KNOWN_MODULES)}")
    b = HybridModelBuilder(description["name"])
    structure = description["crane"]
    chain = _crane_chain(b, structure)
    n = chain.n
    links = _links(b, n)
    q_list = [b.state(f"q{i + 1}", "rad" if k == dh.REVOLUTE else "m") for i, k in enumerate(chain.kinds)]
    v_list = [b.state(f"dq{i + 1}", "rad/s" if k == dh.REVOLUTE else "m/s") for i, k in enumerate(chain.kinds)]
    q, v = ca.vertcat(*q_list), ca.vertcat(*v_list)

    hydraulic_joints = list(description.get("hydraulics", {}).get("joints", [])) if "hydraulics" in modules else []
    fluid = None
    if hydraulic_joints:
        fluid = valve.FluidProperties(b.param("hydraulics.density", "kg/m^3"), b.param("hydraulics.viscosity", "m^2/s"),
                                      b.param("hydraulics.discharge_coefficient", "1"),
                                      b.param("hydraulics.transition_reynolds", "1"))
    torques, equilibria = [], {}
    for i in range(n):
        j = i + 1
        if j in hydraulic_joints:
            tau_j, _, equilibria[j] = _add_hydraulic_joint(b, j, q[i], v[i], fluid)
        else:
            tau_j = b.input(f"tau_j{j}", "N m", f"prescribed torque (force) on joint {j}")
        torques.append(tau_j)
    tau = ca.vertcat(*torques)

    vessel = frames.VesselMotion.from_vector(ca.vertcat(*[b.input(f"vessel_{name}", unit)
                                                          for name, unit in frames.VESSEL_CHANNELS]))
    tip_load_n = ca.vertcat(*[b.input(f"tip_load_{axis}", "N", f"force on the boom tip along n-frame {axis}")
                              for axis in ("north", "east", "down")])
    gravity = b.param("crane.gravity", "m/s^2")
    base_position = b.param("crane.base_position_b", "m", 3, "p_b0^b, crane base in the vessel frame")
    base = frames.base_motion(vessel, base_position, gravity)
    h0 = frames.force_n_to_base(vessel, -tip_load_n)  # h: force of the boom tip on the cable
    friction = joint_friction(
        v, ca.vertcat(*[b.param(f"joint{i + 1}.viscous_friction", "N m s/rad") for i in range(n)]),
        ca.vertcat(*[b.param(f"joint{i + 1}.coulomb_friction", "N m") for i in range(n)]),
        b.param("crane.coulomb_smoothing_speed", "rad/s"))
    a = rnea.forward_dynamics(chain, links, q, v, tau, base, h0, friction)
    for i in range(n):
        b.derivative(q_list[i], v[i])
        b.derivative(v_list[i], a[i])

    static_torque = rnea.rnea(chain, links, q, ca.SX.zeros(n), ca.SX.zeros(n), base, h0)
    for j, equilibrium in equilibria.items():
        p1_eq, p2_eq = equilibrium(static_torque[j - 1])
        b.initial(b.state_symbol(f"p1_j{j}"), p1_eq)
        b.initial(b.state_symbol(f"p2_j{j}"), p2_eq)

    _crane_outputs(b, chain, links, q, v, a, vessel, base_position, base, h0, tip_load_n, gravity)
    return b


def _crane_outputs(b, chain, links, q, v, a, vessel, base_position, base, h0, tip_load_n, gravity):
    n = chain.n
    for i in range(n):
        b.output(f"q{i + 1}", b.states[i].unit, q[i])
    for i in range(n):
        b.output(f"dq{i + 1}", b.states[n + i].unit, v[i])
    for i in range(n):
        b.output(f"ddq{i + 1}", b.states[n + i].unit + "/s", a[i])
    transforms = dh.forward_kinematics(chain, q)
    p0 = transforms[-1][0:3, 3]
    jac = dh.geometric_jacobian(chain, q)
    v0 = jac[0:3, :] @ v
    acc0 = jac[0:3, :] @ a + dh.jacobian_dot_times_v(chain, q, v)[0:3]
    for axis, k in zip("xyz", range(3)):
        b.output(f"boom_tip_{axis}0", "m", p0[k], "boom tip in the crane base frame")
    pos_n, vel_n, acc_n = frames.boom_tip_in_n(vessel, base_position, p0, v0, acc0)
    for axis, k in zip(("north", "east", "down"), range(3)):
        b.output(f"boom_tip_{axis}", "m", pos_n[k], "boom tip in the n-frame")
    b.output("z_boom_tip", "m", -pos_n[2], "boom tip height above the mean free surface")
    b.output("vz_boom_tip", "m/s", -vel_n[2])
    b.output("az_boom_tip", "m/s^2", -acc_n[2])
    _, f1, mu1 = rnea.rnea_with_wrenches(chain, links, q, v, a, base, h0)
    force_b, moment_b = frames.base_reaction_b(base_position, f1, mu1)
    for axis, k in zip("xyz", range(3)):
        b.output(f"base_force_{axis}", "N", force_b[k], "force of the crane on the vessel, b-frame")
    for axis, k in zip("xyz", range(3)):
        b.output(f"base_moment_{axis}", "N m", moment_b[k], "moment of the crane on the vessel about the b-origin")
    # Mechanical energy in frame 0; conserved without friction for a still base and a constant tip load.
    kinetic = 0.5 * ca.dot(v, rnea.crba(chain, links, q) @ v)
    g0 = base.linear_acceleration_minus_gravity  # = -g0 for a still base
    potential = 0
    for i in range(n):
        com_0 = transforms[i + 1][0:3, 0:3] @ links[i].com + transforms[i + 1][0:3, 3]
        potential += links[i].mass * ca.dot(g0, com_0)
    potential += ca.dot(h0, p0)  # the tip load -h0 is a constant force on the boom tip
    b.output("mechanical_energy", "J", kinetic + potential,
             "kinetic + gravity + tip-load potential (meaningful for a still base)")
    b.output("tip_load_down", "N", tip_load_n[2])
