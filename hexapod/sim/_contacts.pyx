# cython: language_level=3
"""The simulation's near callback in C (docs/simulation.md, "Speed"). ODE calls it for
every pair of geoms whose boxes overlap (dSpaceCollide2); in Python each call cost a
ctypes round trip, most of the time the simulation spent outside ODE on blocks. It does
exactly what world.py's Python callback does, in the same order (dCollide, then one
contact joint per contact point from the same template), so the walks keep their bits.

libode is loaded by ctypes (hexapod/sim/ode.py), so this module links nothing: it gets
the functions' addresses from there. The template is a dContact and the points
dContactGeom, their layout ctypes' (ode.Contact, ode.ContactGeom): offsets and sizes
come from there too."""

from libc.stdint cimport uintptr_t
from libc.string cimport memcpy

ctypedef int (*collide_fn)(void *, void *, int, void *, int) noexcept nogil
ctypedef void *(*create_fn)(void *, void *, const void *) noexcept nogil
ctypedef void (*attach_fn)(void *, void *, void *) noexcept nogil
ctypedef void *(*body_fn)(void *) noexcept nogil

cdef enum:
    MAX_FEET = 8
    MAX_BYTES = 512  # a dContact: 200 with double dReal
    POINT_BYTES = 2048  # room for the contact points of one dCollide


cdef struct context:
    collide_fn collide
    create_fn create
    attach_fn attach
    body_fn body
    void *world
    void *group
    int max_points, point_size, geom_offset
    int nfeet
    void *feet[MAX_FEET]
    int touched                      # a contact that is not a foot's (obstacles)
    int cfm_offset                   # >= 0: a soft surface's, its spring shared by the
    double cfm                       # points of one dCollide: soft_cfm = cfm * points
    char contact[MAX_BYTES]          # the dContact template, its surface set
    char points[POINT_BYTES]


cdef void near(void *data, void *g1, void *g2) noexcept nogil:
    cdef context *c = <context *>data
    cdef int n = c.collide(g1, g2, c.max_points, c.points, c.point_size), i
    cdef void *b1
    cdef void *b2
    if n <= 0:
        return
    b1 = c.body(g1)
    b2 = c.body(g2)
    if c.cfm_offset >= 0:
        (<double *>(c.contact + c.cfm_offset))[0] = c.cfm * n
    for i in range(n):
        memcpy(c.contact + c.geom_offset, c.points + i * c.point_size, c.point_size)
        c.attach(c.create(c.world, c.group, c.contact), b1, b2)
    if c.nfeet:
        for i in range(c.nfeet):
            if g1 == c.feet[i] or g2 == c.feet[i]:
                return
        c.touched = 1


def near_address():
    """The C near callback's address, for ode.NearCallback."""
    return <uintptr_t>&near


cdef class Contacts:
    """One context for the C near callback (near_address): `data`, for dSpaceCollide2's
    data argument. functions: the
    addresses of dCollide, dJointCreateContact, dJointAttach, dGeomGetBody; contact: the
    template's bytes; feet: with obstacles, the foot geoms whose contacts are steps;
    cfm_offset >= 0: a soft surface, each point's soft_cfm (at that offset in the
    template, a double) cfm times the points of its dCollide."""

    cdef context c

    def __init__(self, functions, world, group, bytes contact, int geom_offset,
                 int point_size, int max_points, feet=(), int cfm_offset=-1,
                 double cfm=0.0):
        cdef uintptr_t a
        if len(contact) > MAX_BYTES or <size_t>(max_points * point_size) > sizeof(self.c.points):
            raise ValueError("contact template or points larger than the room for them")
        if not 0 <= geom_offset <= len(contact) - point_size or len(feet) > MAX_FEET:
            raise ValueError("contact layout or foot count out of range")
        if cfm_offset > <int>(len(contact) - sizeof(double)):
            raise ValueError("soft_cfm's offset beyond the contact template")
        a = functions[0]
        self.c.collide = <collide_fn>a
        a = functions[1]
        self.c.create = <create_fn>a
        a = functions[2]
        self.c.attach = <attach_fn>a
        a = functions[3]
        self.c.body = <body_fn>a
        a = world
        self.c.world = <void *>a
        a = group
        self.c.group = <void *>a
        self.c.max_points, self.c.point_size = max_points, point_size
        self.c.geom_offset = geom_offset
        memcpy(self.c.contact, <const char *>contact, len(contact))
        self.c.nfeet = len(feet)
        for i, g in enumerate(feet):
            a = g
            self.c.feet[i] = <void *>a
        self.c.touched = 0
        self.c.cfm_offset, self.c.cfm = cfm_offset, cfm

    @property
    def data(self):
        return <uintptr_t>&self.c

    def take_touched(self):
        """Whether a link or the body touched since the last call."""
        t = self.c.touched
        self.c.touched = 0
        return bool(t)


ctypedef const double *(*get_fn)(void *) noexcept nogil
ctypedef void (*set3_fn)(void *, double, double, double) noexcept nogil
ctypedef void (*setq_fn)(void *, const double *) noexcept nogil

cdef enum:
    MAX_BODIES = 64
    STATE = 13  # position 3, quaternion 4, linear and angular velocity 3 each


cdef class Bodies:
    """The bodies' state (position, orientation, velocities), saved before a physics step
    and put back to redo it (world.py: a step whose LCP ODE's solver gave up on).
    functions: the addresses of dBodyGetPosition, dBodyGetQuaternion, dBodyGetLinearVel,
    dBodyGetAngularVel, dBodySetPosition, dBodySetQuaternion, dBodySetLinearVel,
    dBodySetAngularVel; bodies: their IDs."""

    cdef get_fn get[4]
    cdef set3_fn set_position, set_linear, set_angular
    cdef setq_fn set_quaternion
    cdef int n
    cdef void *bodies[MAX_BODIES]
    cdef double state[MAX_BODIES][STATE]

    def __init__(self, functions, bodies):
        cdef uintptr_t a
        if len(bodies) > MAX_BODIES:
            raise ValueError("more bodies than the room for them")
        for i in range(4):
            a = functions[i]
            self.get[i] = <get_fn>a
        a = functions[4]
        self.set_position = <set3_fn>a
        a = functions[5]
        self.set_quaternion = <setq_fn>a
        a = functions[6]
        self.set_linear = <set3_fn>a
        a = functions[7]
        self.set_angular = <set3_fn>a
        self.n = len(bodies)
        for i, b in enumerate(bodies):
            a = b
            self.bodies[i] = <void *>a

    def save(self):
        cdef int i
        cdef double *s
        for i in range(self.n):
            s = self.state[i]
            memcpy(s, self.get[0](self.bodies[i]), 3 * sizeof(double))
            memcpy(s + 3, self.get[1](self.bodies[i]), 4 * sizeof(double))
            memcpy(s + 7, self.get[2](self.bodies[i]), 3 * sizeof(double))
            memcpy(s + 10, self.get[3](self.bodies[i]), 3 * sizeof(double))

    def restore(self):
        cdef int i
        cdef double *s
        for i in range(self.n):
            s = self.state[i]
            self.set_position(self.bodies[i], s[0], s[1], s[2])
            self.set_quaternion(self.bodies[i], s + 3)
            self.set_linear(self.bodies[i], s[7], s[8], s[9])
            self.set_angular(self.bodies[i], s[10], s[11], s[12])
