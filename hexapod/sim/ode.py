"""ctypes bindings to Debian's libode (ODE 0.16, double precision): just what the
simulation uses, each with argtypes and restype (a missing restype would truncate
64-bit pointers to int).

ODE's error handler cannot return control (ODE calls exit after it), so errors are
prevented upstream: every value handed to ODE is checked first (see world.py), and
ODE's messages are routed to Python's stderr with a clear prefix.
"""

import ctypes as C
import ctypes.util
import sys
from typing import TYPE_CHECKING, Any

dReal = C.c_double
ID = C.c_void_p  # dWorldID, dBodyID, dGeomID, dJointID, dSpaceID, dJointGroupID
Vec3 = dReal * 4  # dVector3 (padded to 4)
Mat3 = dReal * 12  # dMatrix3

CONTACT_MU2 = 0x001
CONTACT_SOFT_ERP = 0x008
CONTACT_SOFT_CFM = 0x010
CONTACT_APPROX1 = 0x7000
PARAM_LO_STOP, PARAM_HI_STOP, PARAM_VEL, PARAM_FMAX = 0, 1, 2, 5
PARAM_CFM, PARAM_STOP_ERP, PARAM_STOP_CFM = 8, 9, 10


class Mass(C.Structure):
    _fields_ = [("mass", dReal), ("c", Vec3), ("I", Mat3)]


class SurfaceParameters(C.Structure):
    _fields_ = [
        ("mode", C.c_int),
        ("mu", dReal),
        ("mu2", dReal),
        ("rho", dReal),
        ("rho2", dReal),
        ("rhoN", dReal),
        ("bounce", dReal),
        ("bounce_vel", dReal),
        ("soft_erp", dReal),
        ("soft_cfm", dReal),
        ("motion1", dReal),
        ("motion2", dReal),
        ("motionN", dReal),
        ("slip1", dReal),
        ("slip2", dReal),
    ]


class ContactGeom(C.Structure):
    _fields_ = [
        ("pos", Vec3),
        ("normal", Vec3),
        ("depth", dReal),
        ("g1", ID),
        ("g2", ID),
        ("side1", C.c_int),
        ("side2", C.c_int),
    ]


class Contact(C.Structure):
    _fields_ = [("surface", SurfaceParameters), ("geom", ContactGeom), ("fdir1", Vec3)]


class JointFeedback(C.Structure):
    _fields_ = [("f1", Vec3), ("t1", Vec3), ("f2", Vec3), ("t2", Vec3)]


NearCallback = C.CFUNCTYPE(None, C.c_void_p, ID, ID)
MessageFunction = C.CFUNCTYPE(None, C.c_int, C.c_char_p, C.c_void_p)

P = C.POINTER
_SIGNATURES = {
    # name: (restype, argtypes)
    "dInitODE2": (C.c_int, [C.c_uint]),
    "dAllocateODEDataForThread": (C.c_int, [C.c_uint]),
    "dCheckConfiguration": (C.c_int, [C.c_char_p]),
    "dGetConfiguration": (C.c_char_p, []),
    "dSetErrorHandler": (None, [MessageFunction]),
    "dSetDebugHandler": (None, [MessageFunction]),
    "dSetMessageHandler": (None, [MessageFunction]),
    "dRandSetSeed": (None, [C.c_ulong]),
    "dWorldCreate": (ID, []),
    "dWorldDestroy": (None, [ID]),
    "dWorldSetGravity": (None, [ID, dReal, dReal, dReal]),
    "dWorldSetERP": (None, [ID, dReal]),
    "dWorldSetCFM": (None, [ID, dReal]),
    "dWorldSetContactSurfaceLayer": (None, [ID, dReal]),
    "dWorldSetContactMaxCorrectingVel": (None, [ID, dReal]),
    "dWorldSetQuickStepNumIterations": (None, [ID, C.c_int]),
    "dWorldStep": (C.c_int, [ID, dReal]),
    "dWorldQuickStep": (C.c_int, [ID, dReal]),
    "dHashSpaceCreate": (ID, [ID]),
    "dSimpleSpaceCreate": (ID, [ID]),
    "dSpaceDestroy": (None, [ID]),
    "dSpaceCollide2": (None, [ID, ID, C.c_void_p, NearCallback]),
    "dCollide": (C.c_int, [ID, ID, C.c_int, P(ContactGeom), C.c_int]),
    "dCreatePlane": (ID, [ID, dReal, dReal, dReal, dReal]),
    "dCreateBox": (ID, [ID, dReal, dReal, dReal]),
    "dCreateSphere": (ID, [ID, dReal]),
    "dCreateCylinder": (ID, [ID, dReal, dReal]),
    "dCreateRay": (ID, [ID, dReal]),
    "dGeomRaySet": (None, [ID, dReal, dReal, dReal, dReal, dReal, dReal]),
    "dGeomDestroy": (None, [ID]),
    "dGeomSetRotation": (None, [ID, P(dReal)]),
    "dGeomTriMeshDataCreate": (ID, []),
    "dGeomTriMeshDataDestroy": (None, [ID]),
    "dGeomTriMeshDataBuildDouble": (
        None,
        [ID, C.c_void_p, C.c_int, C.c_int, C.c_void_p, C.c_int, C.c_int],
    ),
    "dCreateTriMesh": (ID, [ID, ID, C.c_void_p, C.c_void_p, C.c_void_p]),
    "dDebug": (None, [C.c_int, C.c_char_p]),
    "dCreateCapsule": (ID, [ID, dReal, dReal]),
    "dGeomSetBody": (None, [ID, ID]),
    "dGeomGetBody": (ID, [ID]),
    "dGeomSetPosition": (None, [ID, dReal, dReal, dReal]),
    "dGeomSetOffsetPosition": (None, [ID, dReal, dReal, dReal]),
    "dGeomSetOffsetRotation": (None, [ID, P(dReal)]),
    "dBodyCreate": (ID, [ID]),
    "dBodySetPosition": (None, [ID, dReal, dReal, dReal]),
    "dBodySetRotation": (None, [ID, P(dReal)]),
    "dBodySetMass": (None, [ID, P(Mass)]),
    "dBodyGetMass": (None, [ID, P(Mass)]),
    "dBodyGetPosition": (P(dReal), [ID]),
    "dBodyGetRotation": (P(dReal), [ID]),
    "dBodyGetLinearVel": (P(dReal), [ID]),
    "dBodyGetQuaternion": (P(dReal), [ID]),
    "dBodyGetAngularVel": (P(dReal), [ID]),
    "dBodySetQuaternion": (None, [ID, P(dReal)]),
    "dBodySetAngularVel": (None, [ID, dReal, dReal, dReal]),
    "dBodyAddForce": (None, [ID, dReal, dReal, dReal]),
    "dBodyGetForce": (P(dReal), [ID]),
    "dBodySetLinearVel": (None, [ID, dReal, dReal, dReal]),
    "dBodyGetPosRelPoint": (None, [ID, dReal, dReal, dReal, P(dReal)]),
    "dBodyGetRelPointVel": (None, [ID, dReal, dReal, dReal, P(dReal)]),
    "dMassSetBoxTotal": (None, [P(Mass), dReal, dReal, dReal, dReal]),
    "dMassSetCapsuleTotal": (None, [P(Mass), dReal, C.c_int, dReal, dReal]),
    "dMassSetSphereTotal": (None, [P(Mass), dReal, dReal]),
    "dMassRotate": (None, [P(Mass), P(dReal)]),
    "dJointGroupCreate": (ID, [C.c_int]),
    "dJointGroupEmpty": (None, [ID]),
    "dJointGroupDestroy": (None, [ID]),
    "dJointCreateHinge": (ID, [ID, ID]),
    "dJointCreateSlider": (ID, [ID, ID]),
    "dJointCreateContact": (ID, [ID, ID, P(Contact)]),
    "dJointAttach": (None, [ID, ID, ID]),
    "dJointSetHingeAnchor": (None, [ID, dReal, dReal, dReal]),
    "dJointSetHingeAxis": (None, [ID, dReal, dReal, dReal]),
    "dJointSetHingeParam": (None, [ID, C.c_int, dReal]),
    "dJointGetHingeAngle": (dReal, [ID]),
    "dJointGetHingeAnchor": (None, [ID, P(dReal)]),
    "dJointGetHingeAxis": (None, [ID, P(dReal)]),
    "dJointGetHingeAngleRate": (dReal, [ID]),
    "dJointSetSliderAxis": (None, [ID, dReal, dReal, dReal]),
    "dJointSetSliderParam": (None, [ID, C.c_int, dReal]),
    "dJointGetSliderPosition": (dReal, [ID]),
    "dJointGetSliderPositionRate": (dReal, [ID]),
    "dJointSetFeedback": (None, [ID, P(JointFeedback)]),
    "dAreConnectedExcluding": (C.c_int, [ID, ID, C.c_int]),
}


class OdeError(RuntimeError):
    """A failure of the simulation (divergence, bad configuration, ODE refused)."""


def _formatter():
    """vsnprintf from the C library, to expand ODE's messages with their own va_list: on
    x86-64 a va_list argument is a pointer, which ctypes can pass on. Elsewhere (ARM64
    passes it by value) the format is shown as it is."""
    import platform

    if platform.machine() not in ("x86_64", "AMD64"):
        return None
    try:
        f = C.CDLL(None).vsnprintf
    except (OSError, AttributeError):
        return None
    f.restype, f.argtypes = C.c_int, [C.c_char_p, C.c_size_t, C.c_char_p, C.c_void_p]
    return f


message_log = None  # a path: ODE's messages are appended there too (the sweep reads it)
LCP_ERROR = 3  # ODE's d_ERR_LCP: its LCP solver stopped before it had solved every row
lcp_errors = 0  # how many this process has had (world.py redoes such a step)


def _message(kind):
    seen = set()
    vsnprintf = _formatter()

    def handler(num, msg, ap):
        global lcp_errors
        if kind == "message" and num == LCP_ERROR:
            lcp_errors += 1
        text = msg.decode(errors="replace")
        if vsnprintf is not None and ap:
            buf = C.create_string_buffer(512)
            if vsnprintf(buf, len(buf), msg, ap) >= 0:
                text = buf.value.decode(errors="replace")
        if (num, msg) not in seen:  # once per process: ODE repeats some every step
            seen.add((num, msg))
            sys.stderr.write(f"ODE {kind} {num} (shown once): {text}\n")
        if message_log is not None:  # before ODE aborts, which error and debug do
            with open(message_log, "a") as f:
                f.write(f"ODE {kind} {num}: {text}\n")

    return MessageFunction(handler)


class _Lib:
    """The loaded library, initialised once per process."""

    if TYPE_CHECKING:

        def __getattr__(self, name: str) -> Any: ...  # the functions of _SIGNATURES

    def __init__(self):
        path = ctypes.util.find_library("ode") or "libode.so.8"
        for name in ("libode.so.8", path):
            try:
                self.dll = C.CDLL(name)
                break
            except OSError:
                continue
        else:
            raise OdeError("libode not found: install Debian's libode8 (make setup does)")
        for name, (res, args) in _SIGNATURES.items():
            fn = getattr(self.dll, name)
            fn.restype, fn.argtypes = res, args
            setattr(self, name, fn)
        if not self.dCheckConfiguration(b"ODE_double_precision"):
            raise OdeError(
                "libode is not built in double precision: " + self.dGetConfiguration().decode()
            )
        # kept alive for as long as ODE holds them: the whole process
        self.handlers = [_message("error"), _message("debug"), _message("message")]
        self.dSetErrorHandler(self.handlers[0])
        self.dSetDebugHandler(self.handlers[1])
        self.dSetMessageHandler(self.handlers[2])
        self.dInitODE2(0)
        self.dAllocateODEDataForThread(0xFFFFFFFF)  # dAllocateMaskAll


_lib = None


def lib():
    global _lib
    if _lib is None:
        _lib = _Lib()
    return _lib
