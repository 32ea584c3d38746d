"""DepthHeadingPD: the paper's PD depth and heading controller as an FMU.

A thin adapter over :class:`uvwaves.DepthHeadingPD` (eq. 8 with look-ahead
depth guidance). The outputs are a direct function of the inputs: they are
recomputed whenever an input is set, so a Gauss-Seidel master that feeds the
plant's outputs in reads the commands for the same instant.
"""


from uvwaves import DepthHeadingPD as PDLaw
# The FMU loader finds the slave class by the literal base-class name "Fmi2Slave".
from uvwaves_fmi import AdapterSlave as Fmi2Slave
from uvwaves_fmi import Variable

_PAPER = PDLaw()

INPUTS = (
    Variable("z", "input", "m", "Measured depth (NED, positive down)", 12.0),
    Variable("phi", "input", "rad", "Measured roll angle (ZYX Euler)", 0.0),
    Variable("theta", "input", "rad", "Measured pitch angle (ZYX Euler, positive nose up)", 0.0),
    Variable("psi", "input", "rad", "Measured yaw angle (ZYX Euler)", 0.0),
    Variable("q", "input", "rad/s", "Measured pitch rate, body axes", 0.0),
    Variable("r", "input", "rad/s", "Measured yaw rate, body axes", 0.0),
)

OUTPUTS = (
    Variable("thrust", "output", "N", "Commanded propeller thrust"),
    Variable("fin_pitch_moment", "output", "N.m", "Commanded stern-plane pitch moment tau_theta"),
    Variable("fin_yaw_moment", "output", "N.m", "Commanded stern-plane yaw moment tau_psi"),
)

PARAMETERS = (
    Variable("depth_setpoint", "parameter", "m", "Desired depth z_d", _PAPER.depth_setpoint),
    Variable("heading_setpoint", "parameter", "rad", "Desired heading psi_d",
             _PAPER.heading_setpoint),
    Variable("kp_pitch", "parameter", "N.m/rad", "Pitch proportional gain", _PAPER.kp_pitch),
    Variable("kd_pitch", "parameter", "N.m.s/rad", "Pitch derivative gain", _PAPER.kd_pitch),
    Variable("kp_yaw", "parameter", "N.m/rad", "Yaw proportional gain", _PAPER.kp_yaw),
    Variable("kd_yaw", "parameter", "N.m.s/rad", "Yaw derivative gain", _PAPER.kd_yaw),
    Variable("look_ahead", "parameter", "1", "Look-ahead factor k_x (distance k_x L)",
             _PAPER.look_ahead),
    Variable("vehicle_length", "parameter", "m", "Vehicle length L", _PAPER.vehicle_length),
    Variable("thrust_command", "parameter", "N", "Constant thrust f_u", _PAPER.thrust_command),
    Variable("moment_limit", "parameter", "N.m", "Saturation of the commanded moments",
             _PAPER.moment_limit),
)

_LAW_FIELDS = tuple(variable.name for variable in PARAMETERS)


class DepthHeadingPD(Fmi2Slave):
    """PD depth and heading control (paper eq. 8), commands for UnderwaterVehicle."""

    VARIABLES = INPUTS + OUTPUTS + PARAMETERS
    description = "PD depth and heading controller (Battista & Woolsey eq. 8), uvwaves"
    author = "uvwaves"

    def initialize_model(self):
        self.law = PDLaw(**{name: float(getattr(self, name)) for name in _LAW_FIELDS})
        self._update_outputs()

    def _update_outputs(self):
        if self.nonfinite_inputs():
            return  # keep the last good commands; doStep reports the bad input
        self.thrust, self.fin_pitch_moment, self.fin_yaw_moment = self.law(
            self.z, self.phi, self.theta, self.psi, self.q, self.r)

    def set_real(self, vrs, values):
        super().set_real(vrs, values)
        if self.initialized:
            self._update_outputs()

    def advance(self, time, step):
        bad = self.nonfinite_inputs()
        if bad:
            listing = ", ".join(f"'{name}' = {value!r}" for name, value in bad)
            return f"doStep at t = {time!r} s refused: input {listing} is not finite"
        return None

    def restore_internal_state(self, state):
        self.initialize_model()

    def internal_state(self):
        return {"controller": "stateless"}
