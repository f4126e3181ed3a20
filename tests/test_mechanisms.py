"""The mechanism registry and protocol: every registered mechanism has every protocol member
and every map kernel (each reached by its own branch of the integer dispatch), its design
variables pack into its kernel parameters, and the mechanism-specific public functions refuse
another mechanism's geometry."""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from samm import mechanisms
from samm.errors import ActuatorValueError, ConfigError, MechanismTypeError, NotAvailableError
from samm.mechanisms import _dispatch
from samm.mechanisms.base import (
    ACTUATOR_DOMAINS,
    CAPABILITIES,
    KINEMATICS,
    Actuator,
    MechanismBase,
    Solutions,
    protocol_problems,
)
from samm.mechanisms.rpr3 import Rpr3
from samm.mechanisms.serial2r import Serial2R

# One design and one reachable, non-singular pose per registered mechanism: a new mechanism
# must add its own here (the first test fails until it does).
EXAMPLES = {
    "rpr3": ({"type": "rpr3", "base_q": [10.0, 0.0], "base_r": [5.0, 8.0], "beta": 70.0,
              "alpha": 20.0}, [5.0, 3.0, math.radians(30.0)]),
    "serial2r": ({"type": "serial2r", "a1": 2.0, "a2": 1.2, "elbow": "down"}, [1.5, 1.0]),
    "fivebar": ({"type": "fivebar", "d": 0.04, "l1": 0.07, "l2": 0.08, "L1": 0.09, "L2": 0.1,
                 "working_mode": "-+"}, [0.03, 0.11]),
    "rrr3": ({"type": "rrr3", "base_radius": 1.0, "plate_radius": 0.3, "l1": 0.6, "l2": 0.6,
              "working_mode": "+-+", "assembly_mode": "+"}, [0.05, -0.03, math.radians(10.0)]),
    "prr3": ({"type": "prr3", "base_radius": 1.0, "plate_radius": 0.3, "l": 0.8,
              "rail_angle": 85.0, "rho_min": -0.8, "rho_max": 0.9},
             [0.03, 0.02, math.radians(5.0)]),
    # issue 35: the Delta, spatial (a pose (x, y, z)); the Novint Falcon's geometry
    "delta": ({"type": "delta", "a": 0.06, "b": 0.1025, "c": 0.01443, "d": 0.01125,
               "e": 0.01125, "f": -0.025, "r": 0.04, "s": -0.02309,
               "phi": [105.0, -15.0, -135.0]}, [0.01, -0.02, 0.11]),
}


OTHERS = {"rpr3": {"type": "rpr3", "base_q": [3.0, 1.0], "base_r": [2.0, 4.0]},
          "serial2r": {"type": "serial2r", "a1": 0.7, "a2": 0.4},
          "fivebar": {"type": "fivebar", "d": 0.0, "l1": 1.0, "l2": 1.0, "L1": 2.0, "L2": 2.0,
                      "assembly_mode": "-", "min_transmission": 0.2},
          "rrr3": {"type": "rrr3", "base_radius": 2.0, "plate_radius": 0.5, "l1": 1.0,
                   "l2": 1.5, "working_mode": "---", "assembly_mode": "+",
                   "min_transmission": 0.2},
          "prr3": {"type": "prr3", "base_radius": 2.0, "plate_radius": 0.5, "l": 1.7,
                   "rail_angle": 100.0, "rho_min": -1.0, "rho_max": 1.5,
                   "working_mode": "-+-", "assembly_mode": "-", "min_transmission": 0.2},
          "delta": {"type": "delta", "a": 4.0, "b": 5.8, "c": 5.0, "d": 0.1, "e": 0.1,
                    "r": 5.0, "phi": [0.0, 120.0, 240.0], "working_mode": [1, 0, 2]}}


def _designs(planar: bool = False):
    """Every example as a test parameter (``planar``: only those with the planar map stage;
    a spatial mechanism, the Delta, has no map kernels yet)."""
    return [pytest.param(mech, np.array(pose), id=kind)
            for kind, (table, pose) in EXAMPLES.items()
            for mech in [mechanisms.mechanism_from_table(table)]
            if not (planar and mech.spatial)]


def test_every_registered_mechanism_has_an_example_and_the_whole_protocol():
    registry = mechanisms.registered_mechanisms()
    assert set(registry) == set(mechanisms.MECHANISM_TYPES) == set(EXAMPLES)
    assert mechanisms.DEFAULT_TYPE in registry
    ids = []
    for kind, cls in registry.items():
        assert cls.type == kind
        assert protocol_problems(cls, kinematics=True) == [], kind
        mech = mechanisms.mechanism_from_table(EXAMPLES[kind][0])
        # the registry's class, or one of its forms (the 3-RRR's symmetric form, issue 31)
        assert isinstance(mech, cls)
        assert protocol_problems(type(mech), kinematics=True) == [], kind
        if mech.spatial:  # no planar map kernels: the map stage refuses it, naming it
            with pytest.raises(NotAvailableError, match=f"mechanism {kind}: it moves in"):
                mech.kernel_id  # noqa: B018
            continue
        ids.append(mech.kernel_id)
    assert len(set(ids)) == len(ids)  # one id each
    assert sorted(ids) == sorted(_dispatch.KERNEL_IDS)  # ... each with its dispatch branches


@pytest.mark.parametrize(("mech", "pose"), _designs(planar=True))
def test_every_kernel_is_dispatched_to_the_mechanism_own(mech, pose):
    kernels = importlib.import_module(f"samm.mechanisms.{mech.type}._kernels")
    kind, p = mech.kernel_id, np.ascontiguousarray(mech.params)
    phis = np.linspace(0.1, 0.9, 5)
    for name in _dispatch.KERNELS:
        assert callable(getattr(kernels, f"map_{name}")), name
    table = kernels.map_prepare(p, phis)
    np.testing.assert_array_equal(_dispatch.prepare(kind, p, phis), table)
    assert _dispatch.box(kind, p) == kernels.map_box(p)
    assert _dispatch.grid(kind, p) == kernels.map_grid(p)
    assert _dispatch.span(kind, p, table, 1.0) == kernels.map_span(p, table, 1.0)
    x, y = float(pose[0]), float(pose[1])
    assert _dispatch.reject(kind, p, table, x, y) == kernels.map_reject(p, table, x, y)
    got = _dispatch.point(kind, p, table, 2, x, y, phis[2])
    assert got == kernels.map_point(p, table, 2, x, y, phis[2])
    out_a, out_b = np.zeros(5), np.zeros(5)
    assert (_dispatch.omega_all(kind, p, table, 0, 5, x, y, out_a)
            == kernels.map_omega_all(p, table, 0, 5, x, y, out_b))
    np.testing.assert_array_equal(out_a, out_b)
    # ... and the kernel agrees with the mechanism's NumPy reference at the pose
    ok, w = mech.reachable_manipulability(np.array([[x, y, phis[2]]]))
    assert bool(got[0]) == bool(ok[0])
    assert got[1] == pytest.approx(float(w[0]), rel=1e-9, abs=1e-12)


def test_an_unknown_kernel_id_runs_no_mechanism():
    p = np.ascontiguousarray(Serial2R(a1=1.0, a2=1.0).params)
    phis = np.array([0.0])
    table = _dispatch.prepare(99, p, phis)
    assert _dispatch.reject(99, p, table, 0.5, 0.5)
    assert _dispatch.point(99, p, table, 0, 1.0, 0.0, 0.0) == (False, 0.0)
    x0, x1, y0, y1 = _dispatch.box(99, p)
    assert x1 < x0
    assert y1 < y0
    with pytest.raises(ValueError, match="kernel id 99 has no map kernels"):
        _dispatch.check_kernel_id(99)


def test_the_sweep_refuses_an_unknown_kernel_id():
    from samm.designs import DesignSpace
    from samm.study import WorkspaceSettings
    from samm.sweep import sweep_designs

    @dataclass(frozen=True, kw_only=True)
    class Stray(Serial2R):
        @property
        def kernel_id(self) -> int:
            return 7

    space = DesignSpace(("a1",), np.array([[1.0]]), Stray(a1=1.0, a2=1.0))
    with pytest.raises(ValueError, match="kernel id 7"):
        sweep_designs(space, 0, 1, WorkspaceSettings())


@pytest.mark.parametrize(("mech", "pose"), _designs())
def test_design_variables_pack_into_the_kernel_parameters(mech, pose):
    cls = type(mech)
    values = mech.variable_values()
    assert list(values) == list(cls.variable_names())
    names = cls.variable_names()
    row = np.array([[values[n] for n in names]])
    # every variable in table units packs back into exactly the design's parameters
    np.testing.assert_array_equal(cls.pack(mech, names, row)[0], mech.params)
    # ... from another design too, whose parameters fill only what no variable sets
    other = mechanisms.mechanism_from_table(OTHERS[mech.type])
    packed = cls.pack(other, names, row)[0]
    covered = np.zeros(mech.params.size, dtype=bool)
    for v in cls.variables:  # a linked variable (a symmetric shortcut) sets its links'
        covered[[i for i, _, _ in v.links] if v.links else [v.param]] = True
    np.testing.assert_array_equal(packed[covered], mech.params[covered])
    np.testing.assert_array_equal(packed[~covered], other.params[~covered])
    # changing one variable changes its table key, and only it
    v = cls.variables[-1]
    changed = mech.with_variables({v.name: values[v.name] * 0.5 + 1.0})
    rebuilt = mechanisms.mechanism_from_table(changed)
    assert rebuilt.variable_values()[v.name] == pytest.approx(values[v.name] * 0.5 + 1.0)
    assert {k for k, val in changed.items() if val != mech.to_table()[k]} == {v.key}
    assert not cls.invalid(mech.params[None])[0]
    bad = np.array(mech.params)[None].copy()
    bad[0, 0] = np.nan
    assert cls.invalid(bad)[0]


def test_invalid_designs_match_the_constructor(rng):
    """The vectorized check flags exactly the packed designs the constructor refuses."""
    base = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    names = ("h1", "e", "beta", "d_min", "d_max")
    values = np.column_stack([rng.choice([-1.0, 0.0, 2.0], 300), rng.choice([-0.5, 0.0, 1.0], 300),
                              rng.choice([0.0, 60.0, 180.0, 200.0], 300),
                              rng.choice([0.0, 3.0, 12.0], 300), rng.choice([2.0, 10.0], 300)])
    flagged = Rpr3.invalid(Rpr3.pack(base, names, values))
    for row, bad in zip(values, flagged, strict=True):
        table = base.with_variables(dict(zip(names, row.tolist(), strict=True)))
        try:
            Rpr3.from_table(table)
            refused = False
        except ConfigError:
            refused = True
        assert refused == bool(bad), row
    assert flagged.any()
    assert not flagged.all()


@pytest.mark.parametrize(("mech", "pose"), _designs())
def test_kinematics_behind_the_generic_interface_agree(mech, pose):
    q = mech.ik(pose)
    assert q.shape == (len(mech.actuators),)
    assert mech.actuators_within_limits(q).shape == q.shape
    sol = mech.fk(q)
    assert isinstance(sol, Solutions)
    assert len(sol) >= 1
    k = int(np.argmin(np.linalg.norm(sol.poses - pose, axis=1)))
    np.testing.assert_allclose(sol.poses[k], pose, atol=1e-9)  # the pose is one of them
    assert sol.det_j[k] == pytest.approx(mech.det_j_at(pose), rel=1e-9)
    tracked, status = mech.track_pose(q, pose)
    assert status == 0
    np.testing.assert_allclose(tracked, pose, atol=1e-9)
    j = mech.jacobian_at(pose)
    assert np.linalg.det(j) == pytest.approx(mech.det_j_at(pose), rel=1e-9)
    # statics both ways are inverses, and power balances: tau . qdot = F . xdot
    forces = np.linspace(1.0, 2.0, len(mech.actuators))
    wrench = mech.wrench_from_forces(pose, forces)
    assert wrench.shape == (len(mech.wrench),)
    np.testing.assert_allclose(mech.forces_for_wrench(pose, wrench), forces, rtol=1e-9)
    # finite differences of the inverse kinematics, dq/dx: the Jacobian in its convention
    h = 1e-6
    dq = np.column_stack([(mech.ik(pose + e) - mech.ik(pose - e)) / (2 * h)
                          for e in h * np.eye(len(pose))])
    expected = j if mech.jacobian_doc.startswith("qdot = J xdot") else np.linalg.inv(j)
    np.testing.assert_allclose(dq, expected, atol=1e-6)
    # ... and the statics balance power with it: tau . qdot = F . xdot for any velocity
    for xdot in np.eye(len(pose)) + 0.3:
        assert forces @ (dq @ xdot) == pytest.approx(wrench @ xdot, rel=1e-6)


def test_a_mechanism_without_kinematics_says_so():
    @dataclass(frozen=True, kw_only=True)
    class Bare(MechanismBase):
        a: float = 1.0
        type: str = field(default="bare", init=False, repr=False)

    bare = Bare()
    for name in KINEMATICS:
        method = getattr(bare, name)
        args = {"ik": ([0, 0],), "actuators_within_limits": ([0],), "fk": ([0],),
                "track_pose": ([0], [0]), "jacobian_at": ([0, 0],), "det_j_at": ([0, 0],),
                "wrench_from_forces": ([0, 0], [0]), "forces_for_wrench": ([0, 0], [0])}[name]
        with pytest.raises(NotAvailableError, match=r"is not available for mechanism bare$"):
            method(*args)
    with pytest.raises(NotAvailableError, match=r"^forward kinematics is not available"):
        bare.fk([1.0])
    problems = protocol_problems(Bare)
    assert "Bare has no from_table" in problems
    with pytest.raises(ValueError, match="cannot register"):
        mechanisms.register_mechanism(Bare)
    assert "bare" not in mechanisms.registered_mechanisms()


RPR3_FUNCTIONS = ["inverse_kinematics", "jacobian", "manipulability", "plate_joints",
                  "forward_kinematics", "forward_kinematics_batch", "within_limits"]


@pytest.mark.parametrize("name", RPR3_FUNCTIONS)
def test_rpr3_functions_refuse_another_mechanism(name):
    from samm.mechanisms import rpr3

    arm = Serial2R(a1=2.0, a2=1.0)
    arg = [[6.0, 6.0, 6.0]] if name == "forward_kinematics_batch" else [6.0, 6.0, 6.0]
    with pytest.raises(MechanismTypeError, match=rf"^{name} needs a 3-RPR design .* got a"
                                                 r" Serial2R \(mechanism serial2r\)"):
        getattr(rpr3, name)(arm, arg)
    with pytest.raises(TypeError):  # also a TypeError, for callers that catch those
        getattr(rpr3, name)(arm.params, arg)


def test_rpr3_statics_tracking_refuse_another_mechanism():
    from samm.mechanisms import rpr3

    arm = Serial2R(a1=2.0, a2=1.0)
    pose = [5.0, 3.0, 0.5]
    for call, name in ((lambda: rpr3.handle_wrench(arm, pose, [1, 2, 3]), "handle_wrench"),
                       (lambda: rpr3.actuator_forces(arm, pose, [1, 2, 3]), "actuator_forces"),
                       (lambda: rpr3.track(arm, [6, 6, 6], pose), "track"),
                       (lambda: rpr3.Tracker(arm, pose), "Tracker")):
        with pytest.raises(MechanismTypeError, match=f"^{name} needs a 3-RPR design"):
            call()
    # the case: no longer the 3-RPR kernel on the arm's three parameters
    with pytest.raises(MechanismTypeError):
        rpr3.forward_kinematics(arm, [6.0, 6.0, 6.0])


@pytest.mark.parametrize("name", ["forward_kinematics", "inverse_kinematics", "jacobian",
                                  "manipulability"])
def test_serial2r_functions_refuse_another_mechanism(name):
    from samm.mechanisms import serial2r

    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    with pytest.raises(MechanismTypeError, match=rf"^{name} needs a serial 2R arm .* got a Rpr3"
                                                 r" \(mechanism rpr3\)"):
        getattr(serial2r, name)(mech, [1.0, 0.5])


def test_registry_lookups():
    assert mechanisms.mechanism_class("rpr3") is Rpr3
    assert mechanisms.mechanism_class(Serial2R) is Serial2R
    assert mechanisms.mechanism_class(Serial2R(a1=1.0, a2=1.0)) is Serial2R
    with pytest.raises(ConfigError, match=r"type = 'hexapod': unknown mechanism \(known: rpr3,"
                                          r" serial2r, fivebar, rrr3, prr3, delta\)"):
        mechanisms.mechanism_class("hexapod")
    with pytest.raises(ConfigError, match="unknown mechanism"):
        mechanisms.mechanism_class(["rpr3"])
    assert type(mechanisms.mechanism_from_table({"base_q": [1, 0], "base_r": [1, 1]})) is Rpr3
    @dataclass(frozen=True, kw_only=True)
    class Other(Serial2R):
        pass

    with pytest.raises(ValueError, match="already registered"):
        mechanisms.register_mechanism(Other)
    assert mechanisms.register_mechanism(Serial2R) is Serial2R  # registering again is a no-op


def test_descriptions():
    mech = Rpr3(base_q=(10.0, 0.0), base_r=(5.0, 8.0))
    assert mech.describe() == "P=(0, 0) Q=(10, 0) R=(5, 8), legs 3..10"
    row = {"base_q_x": 2.2, "base_q_y": 0.0, "base_r_x": 2.2, "base_r_y": 2.2}
    assert Rpr3.describe_row(row, "in") == "Q = (2.2, 0), R = (2.2, 2.2) in"
    assert Rpr3.describe_row(row) == "Q = (2.2, 0), R = (2.2, 2.2)"
    assert Rpr3.key_variables() == ("base_q_x", "base_q_y", "base_r_x", "base_r_y")
    assert Serial2R(a1=2.0, a2=1.0).describe() == "links a1=2, a2=1, elbow up"
    assert Serial2R.describe_row({"a1": 2.0, "a2": 1.5}, "mm") == "a1 = 2, a2 = 1.5 mm"

    @dataclass(frozen=True, kw_only=True)
    class Keyless(Rpr3):  # no key groups: every variable names the design, with its unit
        key_groups = ()

    text = Keyless.describe_row({v.name: 1.0 for v in Rpr3.variables}, "in")
    assert "β = 1°" in text
    assert "h1 = 1 in" in text
    assert text.count(" = ") == 13


# ------------------------------------------------- capabilities, actuator domains, orientation
def _use(mech, pose, capability):
    """Exercise ``capability`` of ``mech`` at ``pose``; returns something to check."""
    q = np.asarray(mech.ik(pose)) if capability != "ik" else None
    if capability == "ik":
        return mech.ik(pose)
    if capability == "limits":
        return mech.actuators_within_limits(q)
    if capability == "fk":
        return mech.fk(q)
    if capability == "tracking":
        return mech.track_pose(q, pose)
    if capability == "jacobian":
        return mech.jacobian_at(pose), mech.det_j_at(pose)
    if capability == "statics":
        return mech.forces_for_wrench(pose, mech.wrench_from_forces(pose, np.ones(q.size)))
    if capability == "modes":
        return mech.solution_modes(q, pose)
    if capability == "characteristic_length":
        return mech.default_characteristic_length()
    if capability == "assembly_check":
        return mech.assembly_possible(q[None, :])
    if capability == "cusps":
        from samm.analysis.cusps import _limits

        return _limits(mech)
    raise AssertionError(capability)


@pytest.mark.parametrize(("mech", "pose"), _designs())
@pytest.mark.parametrize("capability", sorted(CAPABILITIES))
def test_each_declared_capability_works_and_each_other_one_says_so(mech, pose, capability):
    if capability in mech.capabilities:
        assert mech.offers(capability)
        out = _use(mech, pose, capability)
        if capability == "modes":
            assert out
            assert all(isinstance(v, str) for v in out.values())
        elif capability == "characteristic_length":
            assert math.isfinite(out)
            assert out > 0
        elif capability == "fk":
            assert len(out) >= 1
        elif capability == "tracking":
            np.testing.assert_allclose(out[0], pose, atol=1e-9)
        else:
            arrays = out if isinstance(out, tuple) else (out,)
            assert all(np.all(np.isfinite(np.asarray(a, dtype=np.float64))) for a in arrays)
    else:
        assert not mech.offers(capability)
        with pytest.raises(NotAvailableError, match=f"not available for mechanism {mech.type}"):
            _use(mech, pose, capability)


def test_capabilities_are_declared_not_probed():
    with pytest.raises(ValueError, match="unknown capability"):
        Rpr3.offers("teleport")

    @dataclass(frozen=True, kw_only=True)
    class Quiet(Serial2R):
        """Implements solution_modes without declaring it."""

        def solution_modes(self, values, pose):
            return {"elbow": "up"}

    assert any("does not declare 'modes'" in p for p in protocol_problems(Quiet))

    @dataclass(frozen=True, kw_only=True)
    class Boastful(Serial2R):
        capabilities = Serial2R.capabilities | {"modes"}

    assert any("declares modes but does not implement solution_modes" in p
               for p in protocol_problems(Boastful))


@pytest.mark.parametrize(("mech", "pose"), _designs())
def test_actuator_values_are_checked_with_each_actuator_domain(mech, pose):
    q = mech.ik(pose)
    np.testing.assert_array_equal(mech.check_actuators(q), q)
    for i, a in enumerate(mech.actuators):
        assert a.domain in ACTUATOR_DOMAINS[a.kind]
        bad = q.copy()
        bad[i] = math.nan
        with pytest.raises(ActuatorValueError, match=f"^actuator {a.name} = nan: must be finite"):
            mech.check_actuators(bad)
        bad[i] = -abs(q[i]) - 1.0
        if a.domain == "positive":
            with pytest.raises(ActuatorValueError, match=f"^actuator {a.name} = -"):
                mech.check_actuators(bad)
        else:
            assert mech.check_actuators(bad)[i] == bad[i]
    with pytest.raises(ValueError, match=f"takes {len(q)} actuator values"):
        mech.check_actuators([*q, 1.0])


def test_the_domains_of_the_built_in_actuators():
    domains = {kind: {a.domain for a in cls.actuators}
               for kind, cls in mechanisms.registered_mechanisms().items()}
    assert domains == {"rpr3": {"positive"}, "prr3": {"signed"}, "rrr3": {"angle"},
                       "fivebar": {"angle"}, "serial2r": {"angle"}, "delta": {"angle"}}
    with pytest.raises(ValueError, match="domain 'signed' is not one of angle"):
        Actuator("q", "revolute", "signed")


@pytest.mark.parametrize(("mech", "pose"), _designs())
def test_orientation_and_pose_labels(mech, pose):
    if mech.spatial:  # (x, y, z): three lengths, no orientation
        assert not mech.has_orientation
        assert mech.orientation_index() is None
        assert mech.orientation(pose) is None
        assert mech.pose_label([1.25, -2.5, 0.5], unit="m") == "(1.25, -2.5, 0.5) m"
        return
    three = len(mech.pose) == 3
    assert mech.has_orientation is three
    assert mech.orientation_index() == (2 if three else None)
    label = mech.pose_label([1.25, -2.5, math.radians(30.0)], unit="in")
    if three:
        assert mech.orientation(pose) == pose[2]
        assert label == "(1.25, -2.5) in, φ = 30°"
    else:
        assert mech.orientation(pose) is None
        assert label == "(1.25, -2.5) in"


@pytest.mark.parametrize(("mech", "pose"), _designs())
def test_the_package_root_kinematics_take_any_mechanism(mech, pose):
    import samm

    q = samm.inverse_kinematics(mech, pose)
    np.testing.assert_array_equal(q, mech.ik(pose))
    sol = samm.forward_kinematics(mech, q)
    assert isinstance(sol, Solutions)
    assert np.min(np.linalg.norm(sol.poses - pose, axis=1)) < 1e-9
    np.testing.assert_array_equal(samm.jacobian(mech, pose), mech.jacobian_at(pose))
    wrench = samm.handle_wrench(mech, pose, np.ones(len(mech.actuators)))
    np.testing.assert_allclose(samm.actuator_forces(mech, pose, wrench),
                               np.ones(len(mech.actuators)), rtol=1e-9)
    if isinstance(mech, Rpr3):  # the 3-RPR's own functions, the same results
        from samm.mechanisms.rpr3 import forward_kinematics, inverse_kinematics, jacobian

        np.testing.assert_array_equal(q, inverse_kinematics(mech, pose))
        np.testing.assert_array_equal(sol.poses, forward_kinematics(mech, q).poses)
        np.testing.assert_array_equal(samm.jacobian(mech, pose), jacobian(mech, pose))
