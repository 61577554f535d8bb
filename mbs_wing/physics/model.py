"""Model builder: Exudyn geometrically exact beam members, lumped masses, point loads, gravity
and the root condition (clamped, free-floating rigid body, prescribed root motion).

The builder knows nothing of aerodynamics: the aero coupling adds its loads on top of a built
model (`BeamModel.mbs` can take more items; call `BeamModel.assemble()` again afterwards).

Nodes are `NodeRigidBodyRxyz` (see shared notes: rotation-vector Lie-group nodes degrade the
static Newton and the implicit integrators). Node ODE2 coordinates are [u_x, u_y, u_z, dphi,
dtheta, dpsi]: displacement in G and the change of the Tait-Bryan xyz angles from the reference.

Sections whose centre of mass is off the reference axis are modelled with the translational
mass lumped at the nodes in rigid bodies sharing the beam node (exact offset kinematics, mass
lumped by tributary length), while the beam keeps the rotary inertia about the centre of mass
as consistent mass. Sections without offset keep Exudyn's consistent mass.
"""
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.rigidBodyUtilities import HomogeneousTransformation, RigidBodyInertia, RotationMatrix2RotXYZ, RotXYZ2RotationMatrix

from ..errors import InputError
from .geometry import discretise_axis, AxisDiscretisation
from .sections import Section

#: strain indices (shear y, shear z) whose damping the section connector cannot carry
SHEAR_STRAINS = [1, 2]

OVT = exu.OutputVariableType
CFG = exu.ConfigurationType


@dataclass
class AttachmentSpec:
    """Rigid attachment of a member's root (its first node): to 'body' (the free-floating body,
    at the member's start point, which may lie off the body node), 'ground' (clamped) or the name
    of another member, at its node at arc length s (m), which must coincide with the start point.
    end: the member's last node (its end point) is the one attached (a member running toward its
    attachment, e.g. the mirrored left half of a full-span wing, built from its tip inward so that
    its section frames are the mirror images of the right half's)."""

    to: str
    s: float = 0.0
    end: bool = False


@dataclass
class MemberSpec:
    """One beam member: name, start_G (3,) m, segments (geometry.StraightSegment/ArcSegment),
    chord_direction_G (3,) leading-to-trailing-edge reference direction; attach: its root's
    rigid attachment (AttachmentSpec) or None; rigid: every node of the member follows the
    attachment rigidly (no flexible coordinates: the beam keeps its mass, its strains stay zero)."""

    name: str
    start_G: tuple
    segments: list
    chord_direction_G: tuple = (1.0, 0.0, 0.0)
    attach: Optional[AttachmentSpec] = None
    rigid: bool = False


@dataclass
class PointMassSpec:
    """Lumped mass rigidly attached to the beam node nearest to arc length s (m) of member.

    mass: kg. offset_S: (3,) position of its centre of mass from the node, section frame, m.
    inertia_S: (3, 3) inertia about its own centre of mass, section frame, kg m^2."""

    member: str
    s: float
    mass: float
    offset_S: tuple = (0.0, 0.0, 0.0)
    inertia_S: Optional[np.ndarray] = None
    name: str = "point_mass"


@dataclass
class PointForceSpec:
    """Point force/torque at arc length s (m) of member, applied at offset_S (3,) m from the axis.

    force, moment: (3,) N, N m; components in G for a dead load, in the section frame for a
    follower load (follower=True). time_function: optional f(t) -> factor for dynamic runs (it
    multiplies force and moment; in static solves the load factor ramps the load instead)."""

    member: str
    s: float
    force: tuple = (0.0, 0.0, 0.0)
    moment: tuple = (0.0, 0.0, 0.0)
    follower: bool = False
    offset_S: tuple = (0.0, 0.0, 0.0)
    time_function: Optional[Callable] = None
    name: str = "point_force"


@dataclass
class RigidBodySpec:
    """Free-floating rigid body (fuselage + tail) sharing the wing node at arc length s.

    mass: kg. cg_G: (3,) centre of mass in G at the reference state, m. inertia_G: (3, 3) about
    the centre of mass, global axes, kg m^2. symmetric_half: constrain lateral translation, roll
    and yaw of the body (symmetric half model)."""

    member: str
    s: float
    mass: float
    cg_G: tuple
    inertia_G: np.ndarray
    symmetric_half: bool = False
    name: str = "body"


@dataclass
class PrescribedRootSpec:
    """Root motion prescribed as six functions of time t (s): x, y, z (m, displacement of the root
    point in G) and phi, theta, psi (rad, Tait-Bryan xyz angles of an extra rotation applied to
    the root frame in G). method: 'boundary' (the root node coordinates follow the motion) or
    'rigid_body' (a rigid reference body follows the motion and carries the wing through a
    rigid joint; the flexible DOFs stay free)."""

    member: str
    functions: tuple
    method: str = "boundary"


@dataclass
class ModelSpec:
    """Everything the builder needs. sections: name -> Section. clamped: list of (member, s)
    nodes fixed to ground. gravity_G: (3,) m/s^2 or None."""

    members: list
    sections: dict
    clamped: list = field(default_factory=list)
    body: Optional[RigidBodySpec] = None
    prescribed_root: Optional[PrescribedRootSpec] = None
    point_masses: list = field(default_factory=list)
    point_forces: list = field(default_factory=list)
    gravity_G: Optional[tuple] = None


@dataclass
class MemberHandle:
    """Exudyn items of a built member: nodes (root to tip), elements, reference discretisation,
    sections per element and the section connectors (couplings and damping, see
    BeamModel._add_section_connector)."""

    name: str
    nodes: list
    elements: list
    axis: AxisDiscretisation
    sections: list
    connectors: list = field(default_factory=list)

    def locate(self, s, field_name):
        """Element index and local coordinate x (m, in [-L/2, L/2]) at arc length s."""
        total = self.axis.s[-1]
        if not (np.isfinite(s) and -1e-9 * total <= s <= total * (1 + 1e-9)):
            raise InputError(field_name, f"arc length must be within [0, {total:g}] m, got {s!r}")
        k = int(np.clip(np.searchsorted(self.axis.s, s) - 1, 0, len(self.elements) - 1))
        return k, float(s - 0.5 * (self.axis.s[k] + self.axis.s[k + 1]))

    def nearest_node(self, s, field_name):
        """Index (into self.nodes) of the node nearest to arc length s."""
        self.locate(s, field_name)
        return int(np.argmin(np.abs(self.axis.s - s)))


@dataclass
class SystemState:
    """State of a built model: q, q_t (n_ode2,) ODE2 coordinates (node displacements in G and
    Tait-Bryan angle changes) and velocities, x (n_ode1,) first-order (aerodynamic) states or
    None. Returned by the static and trim solvers; linearisation, modes and time integration
    take it as their starting point."""

    q: np.ndarray
    q_t: np.ndarray = None
    x: np.ndarray = None

    def copy(self):
        return SystemState(np.array(self.q), None if self.q_t is None else np.array(self.q_t),
                           None if self.x is None else np.array(self.x))


class BeamModel:
    """A built Exudyn model. Attributes: mbs, SC, spec, members (name -> MemberHandle),
    body_node / body_object (free-floating body or None), fixed_coordinates (ODE2 indices held
    by clamps), load_numbers (name -> Exudyn load numbers), load_factor (static ramp set by the
    solvers; time functions are used in dynamics), time_step_hooks (callables hook(t) that
    dynamic.simulate calls after every time step, e.g. a lattice that follows the wing)."""

    def __init__(self, spec: ModelSpec):
        self.spec = spec
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        self.members = {}
        self.body_node = None
        self.body_object = None
        self.reference_body_node = None
        self.clamped_nodes = []
        self.constraint_objects = []
        self.point_mass_objects = []
        self.offset_mass_objects = []
        self.section_connectors = []
        self.rigid_links = []
        self._link_hosts = {}
        self.load_numbers = {}
        self.time_step_hooks = []
        self._static_loading = False
        self._ground_node = self.mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0, 0, 0]))
        self._ground_marker = self.mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=self._ground_node, coordinate=0))
        self._build()
        self.assemble()

    # ------------------------------------------------------------------ building
    def _build(self):
        spec = self.spec
        if not spec.members:
            raise InputError("members", "at least one beam member is required")
        for name, sec in spec.sections.items():
            if not isinstance(sec, Section):
                raise InputError(f"sections.{name}", "must be a Section")
        names = [m.name for m in spec.members]
        if len(set(names)) != len(names):
            raise InputError("members", f"member names must be unique, got {names}")
        for member in spec.members:
            self._build_member(member)
        for i, pm in enumerate(spec.point_masses):
            self._add_point_mass(pm, f"point_masses[{i}]")
        if spec.body is not None:
            self._add_body(spec.body)
        self._add_attachments()
        for i, (mname, s) in enumerate(spec.clamped):
            h = self._member(mname, f"clamped[{i}].member")
            node = h.nodes[h.nearest_node(s, f"clamped[{i}].s")]
            self._fix_node(node)
            self.clamped_nodes.append(node)
        if spec.prescribed_root is not None:
            self._add_prescribed_root(spec.prescribed_root)
        if spec.gravity_G is not None:
            g = np.asarray(spec.gravity_G, dtype=float)
            if g.shape != (3,) or not np.all(np.isfinite(g)):
                raise InputError("gravity", f"must be three finite numbers in m/s^2, got {spec.gravity_G!r}")
            self._add_gravity(g)
        for i, pf in enumerate(spec.point_forces):
            self._add_point_force(pf, f"point_forces[{i}]")
        grounded = any(m.attach is not None and m.attach.to == "ground" for m in spec.members)
        if not (spec.clamped or spec.body or spec.prescribed_root or grounded):
            raise InputError("root", "the model has no support: clamp a node, attach a free body, or prescribe the root motion")

    def _member(self, name, field_name):
        if name not in self.members:
            raise InputError(field_name, f"unknown member {name!r}; members are {sorted(self.members)}")
        return self.members[name]

    def _build_member(self, member: MemberSpec):
        axis = discretise_axis(member.start_G, member.segments, member.chord_direction_G, name=f"members.{member.name}")
        sections = []
        for k, sname in enumerate(axis.element_sections):
            if sname not in self.spec.sections:
                seg = axis.element_segment[k]
                raise InputError(f"members.{member.name}.segments[{seg}].section",
                                 f"unknown section {sname!r}; sections are {sorted(self.spec.sections)}")
            sections.append(self.spec.sections[sname])
        mbs = self.mbs
        nodes = []
        for r, C in zip(axis.r_G, axis.C_GS):
            angles = RotationMatrix2RotXYZ(C)
            nodes.append(mbs.AddNode(eii.NodeRigidBodyRxyz(referenceCoordinates=list(r) + list(angles),
                                                            initialCoordinates=[0.0] * 6,
                                                            initialVelocities=[0.0] * 6)))
        elements = []
        lumped = np.zeros(len(nodes))
        lumped_first = np.zeros((len(nodes), 2))
        for k, sec in enumerate(sections):
            bs = exu.BeamSection()
            # Exudyn's beam takes only the diagonal of the stiffness and drops its damping matrix
            # (measured, Exudyn 1.13.6): couplings and damping go to a section connector below
            bs.stiffnessMatrix = np.diag(np.diag(sec.stiffness)).tolist()
            if sec.has_offset:
                bs.massPerLength = 0.0
                bs.inertia = sec.inertia.tolist()
                half = 0.5 * sec.mass_per_length * axis.element_lengths[k]
                lumped[k:k + 2] += half
                lumped_first[k:k + 2] += half * sec.cg_offset
            else:
                bs.massPerLength = sec.mass_per_length
                bs.inertia = sec.inertia.tolist()
            elements.append(mbs.AddObject(eii.ObjectBeamGeometricallyExact(
                nodeNumbers=[nodes[k], nodes[k + 1]], length=float(axis.element_lengths[k]), sectionData=bs,
                visualization=eii.VObjectBeamGeometricallyExact(show=True))))
        section_connectors = [self._add_section_connector(nodes[k], nodes[k + 1], sec, float(axis.element_lengths[k]),
                                                          reference_relative_pose(axis.r_G[k], axis.C_GS[k],
                                                                                  axis.r_G[k + 1], axis.C_GS[k + 1]))
                              for k, sec in enumerate(sections)]
        for i in np.nonzero(lumped)[0]:
            d = np.array([0.0, *(lumped_first[i] / lumped[i])])
            inertia = RigidBodyInertia(mass=lumped[i], inertiaTensor=np.zeros((3, 3)), com=d, inertiaTensorAtCOM=True)
            self.offset_mass_objects.append(mbs.AddObject(eii.ObjectRigidBody(
                nodeNumber=nodes[i], mass=float(lumped[i]), inertia=list(inertia.GetInertia6D()),
                centerOfMass=list(d))))
        self.members[member.name] = MemberHandle(member.name, nodes, elements, axis, sections,
                                                 [c for c in section_connectors if c is not None])

    def _add_section_connector(self, node0, node1, sec, length, reference_log):
        """Connector carrying a section's stiffness couplings (K - diag K) and its damping over one
        element of length `length` (m), or None when the section has neither.

        An intrinsic `ObjectConnectorRigidBodySpringDamper` between the element's two nodes
        measures the SE(3) logarithm of their relative pose, which is the beam's own strain vector
        [axial, shear y, shear z, twist, curvature y, curvature z] times the element length; its
        offset, that logarithm in the reference configuration (`reference_log`, (6,): [length,
        0, ...] for a straight element, with the reference twist and curvature of a curved or
        kinked one), makes the reference shape stress-free. Stiffness and damping per unit
        strain are therefore the section's divided by the length. The non-intrinsic
        formulation shear-locks.

        Damping acts on the axial, twist and curvature rates only (rows and columns of the
        shear strains are left out): the connector's damping force uses the relative velocity of
        the nodes, which for the rotation-free strains (axial, twist, curvature) is their strain
        rate times the length, but for the shear strains misses the -omega x L e1 part (measured:
        a bending mode then gets twice its damping, and a rigid rotation would be damped). In a
        slender beam the shear strain energy is a negligible part of every low mode."""
        coupling = sec.stiffness - np.diag(np.diag(sec.stiffness))
        damping = np.array(sec.damping)
        damping[SHEAR_STRAINS, :] = 0.0
        damping[:, SHEAR_STRAINS] = 0.0
        if not np.any(coupling) and not np.any(damping):
            return None
        mbs = self.mbs
        markers = [mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=n)) for n in (node0, node1)]
        obj = mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(
            markerNumbers=markers, stiffness=(coupling / length).tolist(), damping=(damping / length).tolist(),
            offset=[float(v) for v in reference_log], useIntrinsicFormulation=True,
            visualization=eii.VObjectConnectorRigidBodySpringDamper(show=False)))
        self.section_connectors.append(obj)
        return obj

    def _add_point_mass(self, pm: PointMassSpec, where):
        h = self._member(pm.member, f"{where}.member")
        i = h.nearest_node(pm.s, f"{where}.s")
        if not (np.isfinite(pm.mass) and pm.mass > 0):
            raise InputError(f"{where}.mass", f"must be > 0, got {pm.mass!r}")
        d = _vec3(pm.offset_S, f"{where}.offset_S")
        J = np.zeros((3, 3)) if pm.inertia_S is None else np.asarray(pm.inertia_S, dtype=float)
        if J.shape != (3, 3) or np.linalg.eigvalsh(0.5 * (J + J.T)).min() < 0:
            raise InputError(f"{where}.inertia_S", "must be a symmetric positive semi-definite 3x3 matrix")
        inertia = RigidBodyInertia(mass=pm.mass, inertiaTensor=J, com=d, inertiaTensorAtCOM=True)
        self.point_mass_objects.append(self.mbs.AddObject(eii.ObjectRigidBody(
            nodeNumber=h.nodes[i], mass=float(pm.mass), inertia=list(inertia.GetInertia6D()),
            centerOfMass=list(d), name=pm.name)))

    def _add_body(self, body: RigidBodySpec):
        h = self._member(body.member, "body.member")
        i = h.nearest_node(body.s, "body.s")
        if not (np.isfinite(body.mass) and body.mass > 0):
            raise InputError("body.mass", f"must be > 0, got {body.mass!r}")
        J_G = np.asarray(body.inertia_G, dtype=float)
        if J_G.shape != (3, 3) or not np.allclose(J_G, J_G.T) or np.linalg.eigvalsh(J_G).min() <= 0:
            raise InputError("body.inertia_G", "must be a symmetric positive-definite 3x3 matrix (kg m^2)")
        C0 = h.axis.C_GS[i]
        d_S = C0.T @ (_vec3(body.cg_G, "body.cg_G") - h.axis.r_G[i])
        inertia = RigidBodyInertia(mass=body.mass, inertiaTensor=C0.T @ J_G @ C0, com=d_S, inertiaTensorAtCOM=True)
        node = h.nodes[i]
        self.body_node = node
        self.body_object = self.mbs.AddObject(eii.ObjectRigidBody(
            nodeNumber=node, mass=float(body.mass), inertia=list(inertia.GetInertia6D()),
            centerOfMass=list(d_S), name=body.name))
        if body.symmetric_half:
            # Tait-Bryan xyz: at phi = theta = 0 the three angle rates are rotations about x_G, y_G, z_G.
            if abs(RotationMatrix2RotXYZ(C0)[0]) > 1e-9 or abs(RotationMatrix2RotXYZ(C0)[1]) > 1e-9:
                raise InputError("body.symmetric_half", "the body node frame must be a pure yaw of G for the symmetry constraints")
            for coordinate in (1, 3, 5):
                self.constrain_coordinate(node, coordinate)

    # ------------------------------------------------------------------ joined members
    def _add_attachments(self):
        """Join the members whose MemberSpec has `attach`: the root node (every node of a rigid
        member) is held rigidly to its attachment by a generic joint (all six axes), clamped for
        'ground'. Each joint is recorded in `rigid_links` as (master node, slave node, offset of
        the slave from the master in the master's reference frame); the linearisation eliminates
        the slave coordinates through these links (linear.reduction)."""
        parents = {}
        for m in self.spec.members:
            where = f"members.{m.name}"
            if m.attach is None:
                if m.rigid:
                    raise InputError(f"{where}.rigid", "a rigid member must be attached (`attach`)")
                continue
            to = m.attach.to
            if to not in ("body", "ground"):
                self._member(to, f"{where}.attach.to")
                if to == m.name:
                    raise InputError(f"{where}.attach.to", "a member cannot be attached to itself")
                parents[m.name] = to
        check_attachment_cycles(parents)
        for m in self.spec.members:
            if m.attach is None:
                continue
            h, where = self.members[m.name], f"members.{m.name}"
            to = m.attach.to
            if to == "ground":
                master = None
            elif to == "body":
                if self.body_node is None:
                    raise InputError(f"{where}.attach.to", "'body' needs a free-floating body ([root] type "
                                     "'free_body')")
                master = self.body_node
            else:
                parent = self.members[to]
                master = parent.nodes[attachment_node(parent.axis, h.axis, m.attach.s, to, where, m.attach.end)]
            for node in (h.nodes if m.rigid else h.nodes[-1:] if m.attach.end else h.nodes[:1]):
                if master is None:
                    self._fix_node(node)
                    self.clamped_nodes.append(node)
                elif node != master:
                    self._add_rigid_link(master, node)

    def _node_reference(self, node):
        """Reference position (3,) and frame C_GS (3, 3) of an Exudyn node."""
        ref = np.asarray(self.mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
        return ref[:3], np.asarray(RotXYZ2RotationMatrix(ref[3:6]))

    def _add_rigid_link(self, master, slave):
        """Generic joint (six axes) holding node `slave` rigidly to node `master` in their
        reference relative pose: the master's marker sits at the slave's reference position and
        frame (its localHT), the slave's marker is the node itself."""
        mbs = self.mbs
        r_m, C_m = self._node_reference(master)
        r_s, C_s = self._node_reference(slave)
        d_M = C_m.T @ (r_s - r_m)
        if np.linalg.norm(d_M) <= 1e-12 * max(1.0, np.linalg.norm(r_m)):
            d_M = np.zeros(3)
        local = HomogeneousTransformation(C_m.T @ C_s, d_M).tolist()
        if np.any(d_M):
            # a node marker cannot sit away from its node: a massless rigid body on the master
            # node carries the offset point
            if master not in self._link_hosts:
                self._link_hosts[master] = mbs.AddObject(eii.ObjectRigidBody(nodeNumber=master, mass=0.0,
                                                                             inertia=[0.0] * 6))
            marker_m = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=self._link_hosts[master], localHT=local))
        else:
            marker_m = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=master, localHT=local))
        marker_s = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=slave))
        joint = mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[marker_m, marker_s], constrainedAxes=[1] * 6,
                                                     visualization=eii.VObjectJointGeneric(show=False)))
        self.rigid_links.append((master, slave, d_M, joint))

    def _fix_node(self, node):
        for coordinate in range(6):
            self.constrain_coordinate(node, coordinate)

    def constrain_coordinate(self, node, coordinate, offset_function=None):
        """Hold ODE2 coordinate `coordinate` (0..5) of `node` at its reference value (plus
        offset_function(mbs, t, item, offset) if given) with a CoordinateConstraint to ground.
        Returns the Exudyn object number (deactivate with activeConnector=False)."""
        mbs = self.mbs
        marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
        kwargs = {}
        if offset_function is not None:
            kwargs["offsetUserFunction"] = offset_function
        obj = mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[self._ground_marker, marker], **kwargs))
        self.constraint_objects.append((node, coordinate, obj))
        return obj

    def _add_prescribed_root(self, pr: PrescribedRootSpec):
        h = self._member(pr.member, "prescribed_root.member")
        if len(pr.functions) != 6 or not all(callable(f) for f in pr.functions):
            raise InputError("prescribed_root.functions", "must be six functions of time (x, y, z, phi, theta, psi)")
        r0, C0 = h.axis.r_G[0], h.axis.C_GS[0]
        angles0 = np.asarray(RotationMatrix2RotXYZ(C0))
        funcs = pr.functions

        def coordinates(t):
            """Node coordinates (displacement, Tait-Bryan angle change) of the prescribed root."""
            u = np.array([funcs[0](t), funcs[1](t), funcs[2](t)])
            R = RotXYZ2RotationMatrix([funcs[3](t), funcs[4](t), funcs[5](t)])
            angles = np.asarray(RotationMatrix2RotXYZ(R @ C0))
            d_angles = (angles - angles0 + np.pi) % (2 * np.pi) - np.pi
            return np.concatenate([u, d_angles])

        self.prescribed_coordinates = coordinates
        if pr.method == "boundary":
            target = h.nodes[0]
        elif pr.method == "rigid_body":
            # reference body: its own node, light inertia, carries the wing through a rigid joint
            target = self.mbs.AddNode(eii.NodeRigidBodyRxyz(referenceCoordinates=list(r0) + list(angles0)))
            self.reference_body_node = target
            self.mbs.AddObject(eii.ObjectRigidBody(nodeNumber=target, mass=1.0,
                                                   inertia=[1.0, 1.0, 1.0, 0.0, 0.0, 0.0]))
            m_body = self.mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=target))
            m_root = self.mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=h.nodes[0]))
            self.mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[m_body, m_root], constrainedAxes=[1] * 6,
                                                      rotationMarker0=np.eye(3), rotationMarker1=np.eye(3)))
        else:
            raise InputError("prescribed_root.method", f"must be 'boundary' or 'rigid_body', got {pr.method!r}")
        for c in range(6):
            self.constrain_coordinate(target, c, offset_function=lambda mbs, t, itemNumber, lOffset, c=c: float(coordinates(t)[c]))

    def _add_gravity(self, g):
        mbs = self.mbs
        bodies = [e for h in self.members.values() for e in h.elements]
        bodies += self.offset_mass_objects + self.point_mass_objects
        if self.body_object is not None:
            bodies.append(self.body_object)
        numbers = []
        for b in bodies:
            marker = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=b))
            numbers.append(mbs.AddLoad(eii.LoadMassProportional(markerNumber=marker, loadVector=list(g))))
        self.load_numbers["gravity"] = numbers

    def _add_point_force(self, pf: PointForceSpec, where):
        h = self._member(pf.member, f"{where}.member")
        k, x = h.locate(pf.s, f"{where}.s")
        d = _vec3(pf.offset_S, f"{where}.offset_S")
        F = _vec3(pf.force, f"{where}.force")
        Mo = _vec3(pf.moment, f"{where}.moment")
        if pf.time_function is not None and not callable(pf.time_function):
            raise InputError(f"{where}.time_function", "must be callable f(t) or omitted")
        marker = self.mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=h.elements[k], localPosition=[x, d[1], d[2]]))
        model = self
        numbers = []
        for vec, cls in ((F, eii.LoadForceVector), (Mo, eii.LoadTorqueVector)):
            if not np.any(vec):
                continue

            def user(mbs, t, load, vec=vec, f=pf.time_function):
                factor = 1.0 if (model.in_static_solve or f is None) else float(f(t))
                return list(vec * factor)

            kwargs = dict(markerNumber=marker, loadVector=list(vec), bodyFixed=bool(pf.follower))
            if pf.time_function is not None:
                kwargs["loadVectorUserFunction"] = user
            numbers.append(self.mbs.AddLoad(cls(**kwargs)))
        self.load_numbers[pf.name] = numbers

    # ------------------------------------------------------------------ state
    @property
    def in_static_solve(self):
        """True inside `static_loading()`: Exudyn's time is then the load factor (user-function
        loads ramp with it; time functions of dynamic loads act at factor 1)."""
        return self._static_loading

    @contextmanager
    def static_loading(self, active=True):
        """Context in which the model's user-function loads are evaluated as in a static solve
        (active=True) or as in dynamics (active=False); the previous setting is restored."""
        previous = self._static_loading
        self._static_loading = bool(active)
        try:
            yield self
        finally:
            self._static_loading = previous

    def state(self, configuration=CFG.Initial):
        """SystemState (ODE2 coordinates and velocities, ODE1 coordinates) of a configuration."""
        sd = self.mbs.systemData
        return SystemState(q=np.array(sd.GetODE2Coordinates(configuration)),
                           q_t=np.array(sd.GetODE2Coordinates_t(configuration)),
                           x=np.array(sd.GetODE1Coordinates(configuration)))

    def set_state(self, state):
        """Make `state` (SystemState) the initial and current configuration: linearisation,
        modes and time integration start from it. ODE1 coordinates are set when given with the
        size of the system's ODE1 vector."""
        sd = self.mbs.systemData
        q = np.asarray(state.q, dtype=float)
        if q.size != self.n_ode2:
            raise ValueError(f"state has {q.size} ODE2 coordinates, the model {self.n_ode2}")
        q_t = np.zeros_like(q) if state.q_t is None else np.asarray(state.q_t, dtype=float)
        for config in (CFG.Initial, CFG.Current):
            sd.SetODE2Coordinates(q, config)
            sd.SetODE2Coordinates_t(q_t, config)
            if state.x is not None and np.size(state.x) and np.size(state.x) == sd.GetODE1Coordinates(config).size:
                sd.SetODE1Coordinates(np.asarray(state.x, dtype=float), config)

    # ------------------------------------------------------------------ access
    def assemble(self):
        """(Re)assemble the Exudyn system after items were added, keeping the initial state
        (e.g. a static or trim solution): Exudyn's Assemble resets it to the nodes' initial
        coordinates. Coordinates of nodes added since keep their own initial values."""
        sd = self.mbs.systemData
        INI, CUR = exu.ConfigurationType.Initial, exu.ConfigurationType.Current
        try:
            q0 = np.array(sd.GetODE2Coordinates(INI))
            v0 = np.array(sd.GetODE2Coordinates_t(INI))
        except Exception:   # never assembled
            q0 = v0 = np.zeros(0)
        self.mbs.Assemble()
        if q0.size:
            q = np.array(sd.GetODE2Coordinates(INI))
            v = np.array(sd.GetODE2Coordinates_t(INI))
            k = min(q0.size, q.size)
            q[:k], v[:k] = q0[:k], v0[:k]
            for config in (INI, CUR):
                sd.SetODE2Coordinates(q, config)
                sd.SetODE2Coordinates_t(v, config)

    @contextmanager
    def elastic_forces_off(self):
        """Context in which the beams' and section connectors' stiffness and damping are zero:
        the ODE2 right-hand side then holds only the loads (gravity, aerodynamics, point forces)
        and the velocity terms of the inertia. A difference of right-hand sides that should
        isolate a load (e.g. aerodynamics steady minus off) is then free of the round-off of the
        elastic forces, eps |f_elastic| (1e10 N axial stiffness: 1e4 N per 1e-6 m step). Masses,
        constraints and the state are untouched; the sections are restored on exit. Needs no
        re-assembly (Exudyn reads the section data at each evaluation)."""
        mbs = self.mbs
        beams = [e for h in self.members.values() for e in h.elements]
        sections = [mbs.GetObjectParameter(e, "sectionData") for e in beams]
        connectors = [(c, mbs.GetObjectParameter(c, "stiffness"), mbs.GetObjectParameter(c, "damping"))
                      for c in self.section_connectors]
        try:
            for e, bs in zip(beams, sections):
                inert = exu.BeamSection()
                inert.massPerLength = bs.massPerLength
                inert.inertia = np.asarray(bs.inertia).tolist()
                mbs.SetObjectParameter(e, "sectionData", inert)
            for c, _, _ in connectors:
                mbs.SetObjectParameter(c, "stiffness", np.zeros((6, 6)).tolist())
                mbs.SetObjectParameter(c, "damping", np.zeros((6, 6)).tolist())
            yield self
        finally:
            for e, bs in zip(beams, sections):
                mbs.SetObjectParameter(e, "sectionData", bs)
            for c, K, D in connectors:
                mbs.SetObjectParameter(c, "stiffness", np.asarray(K).tolist())
                mbs.SetObjectParameter(c, "damping", np.asarray(D).tolist())

    def connector_system(self):
        """linear.ConnectorSystem of the model's section connectors (built once)."""
        if getattr(self, "_connector_system", None) is None:
            from .linear import ConnectorSystem
            self._connector_system = ConnectorSystem(self)
        return self._connector_system

    def element_section_loads(self, member, k, configuration=CFG.Current):
        """Section force (3,) and moment (3,) (N, N m; section frame, constant along the element)
        of element k of member: the beam's own resultants of the diagonal stiffness plus those of
        the element's section connector (couplings and damping)."""
        h = self.members[member]
        mbs = self.mbs
        force = np.array(mbs.GetObjectOutputBody(h.elements[k], OVT.ForceLocal, [0.0, 0.0, 0.0], configuration))
        moment = np.array(mbs.GetObjectOutputBody(h.elements[k], OVT.TorqueLocal, [0.0, 0.0, 0.0], configuration))
        if h.connectors:
            connector = self._element_connector(h, k)
            if connector is not None:
                force += np.asarray(mbs.GetObjectOutput(connector, OVT.ForceLocal, configuration))
                moment += np.asarray(mbs.GetObjectOutput(connector, OVT.TorqueLocal, configuration))
        return force, moment

    def _element_connector(self, handle, k):
        """Section connector of element k of a member (None if the element has none)."""
        if not hasattr(handle, "_connector_of_element"):
            by_nodes = {}
            for obj in handle.connectors:
                markers = self.mbs.GetObject(obj)["markerNumbers"]
                by_nodes[int(self.mbs.GetMarker(markers[0])["nodeNumber"])] = obj
            handle._connector_of_element = [by_nodes.get(int(n)) for n in handle.nodes[:-1]]
        return handle._connector_of_element[k]

    def node_coordinate_indices(self, node):
        """Global ODE2 indices (6,) of an Exudyn rigid node."""
        i0 = self.mbs.GetNodeODE2Index(node)
        return np.arange(i0, i0 + 6)

    @property
    def n_ode2(self):
        return self.mbs.systemData.GetODE2Coordinates().size

    @property
    def fixed_coordinates(self):
        """Sorted ODE2 indices held by active constant coordinate constraints (clamps, symmetry,
        trim supports)."""
        idx = []
        for n, c, obj in self.constraint_objects:
            item = self.mbs.GetObject(obj)
            if item.get("offsetUserFunction", 0) in (0, None) and item.get("activeConnector", True):
                idx.append(self.mbs.GetNodeODE2Index(n) + c)
        return np.array(sorted(idx), dtype=int)

    def node_positions(self, member, configuration=CFG.Current):
        """(n, 3) node positions of member in G, m."""
        h = self.members[member]
        return np.array([self.mbs.GetNodeOutput(n, OVT.Position, configuration) for n in h.nodes])

    def node_rotations(self, member, configuration=CFG.Current):
        """(n, 3, 3) section frames C_GS of member's nodes."""
        h = self.members[member]
        return np.array([np.asarray(self.mbs.GetNodeOutput(n, OVT.RotationMatrix, configuration)).reshape(3, 3)
                         for n in h.nodes])

    def node_velocities(self, member, configuration=CFG.Current):
        """(n, 3) velocities and (n, 3) angular velocities (both in G) of member's nodes."""
        h = self.members[member]
        v = np.array([self.mbs.GetNodeOutput(n, OVT.Velocity, configuration) for n in h.nodes])
        w = np.array([self.mbs.GetNodeOutput(n, OVT.AngularVelocity, configuration) for n in h.nodes])
        return v, w

    def displacement(self, member, s, configuration=CFG.Current):
        """(3,) displacement in G of the reference-axis point at arc length s, m."""
        h = self.members[member]
        k, x = h.locate(s, "s")
        p = self.mbs.GetObjectOutputBody(h.elements[k], OVT.Position, localPosition=[x, 0, 0], configuration=configuration)
        p0 = self.mbs.GetObjectOutputBody(h.elements[k], OVT.Position, localPosition=[x, 0, 0], configuration=CFG.Reference)
        return np.asarray(p) - np.asarray(p0)

    def tip_displacement(self, member, configuration=CFG.Current):
        """(3,) displacement in G of the member tip (last node), m."""
        return self.displacement(member, self.members[member].axis.s[-1], configuration)

    def total_mass(self):
        """Total mass of the model (beams, lumped masses, body), kg."""
        m = sum(sec.mass_per_length * L for h in self.members.values()
                for sec, L in zip(h.sections, h.axis.element_lengths))
        m += sum(pm.mass for pm in self.spec.point_masses)
        if self.spec.body is not None:
            m += self.spec.body.mass
        return m


def attachment_node(parent_axis, axis, s, parent, where, end=False):
    """Index of the node of the parent member (AxisDiscretisation parent_axis, name `parent`) at
    arc length s, where a member (axis) is attached; InputError naming <where>.attach.s when s is
    beyond the parent or not at one of its nodes, <where>.start_G when that node is not the
    member's start point (end: its end point)."""
    total = float(parent_axis.s[-1])
    tolerance = 1e-6 * max(1.0, total)
    if not (np.isfinite(s) and s <= total + tolerance):
        raise InputError(f"{where}.attach.s", f"arc length {s:g} m is beyond the end of member {parent!r} "
                         f"(length {total:g} m)")
    i = int(np.argmin(np.abs(parent_axis.s - s)))
    if abs(parent_axis.s[i] - s) > tolerance:
        raise InputError(f"{where}.attach.s", f"must be at a node of member {parent!r} (the nearest is at "
                         f"s = {parent_axis.s[i]:.6g} m)")
    gap = float(np.linalg.norm(parent_axis.r_G[i] - axis.r_G[-1 if end else 0]))
    if gap > tolerance:
        raise InputError(f"{where}.start_G", f"{'its end point ' if end else ''}must coincide with the attachment point "
                         f"on member {parent!r} at "
                         f"s = {s:g} m, {np.round(parent_axis.r_G[i], 9).tolist()} ({gap:.3g} m away)")
    return i


def check_attachment_cycles(parents):
    """InputError naming members.<name>.attach.to when following the attachments (member name ->
    the member it is attached to) from some member comes back to it."""
    for name in parents:
        chain = [name]
        while chain[-1] in parents:
            chain.append(parents[chain[-1]])
            if chain[-1] in chain[:-1]:
                raise InputError(f"members.{name}.attach.to", "the attachments form a cycle: "
                                 + " -> ".join(chain[chain.index(chain[-1]):]))


def reference_relative_pose(r0_G, C0_GS, r1_G, C1_GS):
    """SE(3) logarithm (6,) [translation (3), rotation (3)] of the pose of frame 1 relative to
    frame 0 (positions r (3,) in G, frames C_GS (3, 3)), components in frame 0: what an intrinsic
    rigid-body spring-damper between two nodes in these poses measures."""
    from exudyn.lieGroupBasics import LogSE3
    H = np.eye(4)
    H[:3, :3] = C0_GS.T @ C1_GS
    H[:3, 3] = C0_GS.T @ (np.asarray(r1_G, float) - np.asarray(r0_G, float))
    log = LogSE3(H)
    return np.array([log[0, 3], log[1, 3], log[2, 3], log[2, 1], log[0, 2], log[1, 0]])


def build_model(spec: ModelSpec) -> BeamModel:
    """Build and assemble the Exudyn model of spec. Returns a BeamModel."""
    return BeamModel(spec)


def _vec3(v, field_name):
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(field_name, f"must be three finite numbers, got {v!r}")
    return a
