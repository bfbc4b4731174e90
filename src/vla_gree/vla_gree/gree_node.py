"""ROS 2 node ``gree``: the emulated GREE on the reflector (thin adapter over GreeEmulator).

Subscribes ``plant/truth`` (PlantTruth: el_boresight_rad, el_rate_rad_s, el_accel_rad_s2)
and steps the emulator from one truth sample to the next (``model.integrator``, steps of at
most ``model.dt_internal_s``, inputs sampled at ``model.dt_sample_s``, the elevation
interpolated; emulator.py); publishes ``gree/reading``
(GreeReading) after every step, so at the plant's truth rate (50 Hz) and on its clock, and
STATUS_FAULT readings at 10 Hz while the truth is older than ``stale_timeout_s`` (or never
arrived; the age on the steady clock live, so that a step of the system clock neither
faults a fresh stream nor hides a stopped one).  Model parameters are ``model.<group>.<field>``
(the fields of vla_gree.params, SI units in their names) and are read-only.
"""

import math

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.node import Node
from rclpy.duration import Duration
from rclpy.time import Time
from vla_common.spin import interval_clock, run_node
from vla_interfaces.msg import GreeReading, PlantTruth

from vla_gree.emulator import GreeEmulator, GreeStatus
from vla_gree.params import CHOICES, GreeParams
from vla_gree.qos import READING, TRUTH

_UNITS = (('_kg_m2', 'kg m^2'), ('_n_m_rad', 'N m/rad'), ('_n_m_a', 'N m/A'),
          ('_v_s_rad', 'V s/rad'), ('_v_rad', 'V/rad'), ('_rad_s2', 'rad/s^2'),
          ('_m_s2', 'm/s^2'), ('_rad_s', 'rad/s'), ('_n_m', 'N m'), ('_kg', 'kg'),
          ('_ohm', 'ohm'), ('_hz', 'Hz'), ('_rad', 'rad'), ('_s', 's'), ('_h', 'H'),
          ('_v', 'V'), ('_m', 'm'))


def _unit(name: str) -> str:
    for suffix, unit in _UNITS:
        if name.endswith(suffix):
            return unit
    return '-'


FAULT_PERIOD_S = 0.1    # [s] stale-truth check: FAULT readings at 10 Hz while stale
# [ns] the truth stamps are taken to this grid for the emulator's step lengths. The plant
# stamps the samples of its 1 ms step grid from floating-point seconds (0.24 us apart
# near 1.8e9 s), and every new step length costs the emulator a plan (matrix
# exponentials): with the jitter nearly every sample missed its cache under load (seen:
# 10 ms a sample while four antennas shared two cores).
STAMP_GRID_NS = 1000


def on_grid_ns(t_ns: int) -> int:
    """``t_ns`` [ns] to the nearest multiple of STAMP_GRID_NS."""
    return (t_ns + STAMP_GRID_NS // 2) // STAMP_GRID_NS * STAMP_GRID_NS


class GreeNode(Node):
    """The ``gree`` node."""

    def __init__(self, **kwargs):
        """Declare parameters, build the emulator, then pub, sub and the publish timer."""
        super().__init__('gree', **kwargs)
        self.declare_parameter('stale_timeout_s', 0.5, ParameterDescriptor(
            description='truth older than this puts the reading in STATUS_FAULT [s]',
            floating_point_range=[FloatingPointRange(from_value=0.01, to_value=60.0)]))
        self.declare_parameter('seed', 0, ParameterDescriptor(
            description='seed of noise, drift and vibration phases [-]', read_only=True,
            integer_range=[IntegerRange(from_value=0, to_value=2 ** 31 - 1, step=1)]))
        defaults = GreeParams().to_dict()
        for key, value in defaults.items():
            name = key.rsplit('.', 1)[-1]
            choices = f": one of {', '.join(CHOICES[key])}" if key in CHOICES else ''
            desc = ParameterDescriptor(
                description=f'GREE model {key} [{_unit(name)}]{choices} (vla_gree.params, '
                            'report Tables 1-2)', read_only=True)
            if isinstance(value, float) and 'offset' in name:
                desc.floating_point_range = [FloatingPointRange(from_value=-1.5,
                                                                to_value=1.5)]
            elif isinstance(value, float) and 'trend' not in name:
                desc.floating_point_range = [FloatingPointRange(from_value=0.0,
                                                                to_value=1.0e12)]
            self.declare_parameter('model.' + key, value, desc)
        flat = {k: self.get_parameter('model.' + k).value for k in defaults}
        self.emulator = GreeEmulator(GreeParams.from_dict(flat),
                                     seed=int(self.get_parameter('seed').value))
        self.stale_timeout_s = float(self.get_parameter('stale_timeout_s').value)
        self.add_on_set_parameters_callback(self._on_set)
        # the truth's age on the steady clock live (vla_common.spin.interval_clock): a step of
        # the system clock neither faults a fresh truth stream nor hides a stopped one
        self._interval_clock = interval_clock(self)
        self._last_truth_wall = None
        self._last_stamp_ns = None     # integer ns: exact sample intervals (cache keys)
        self._next_status_log = self._interval_clock.now()
        self.pub = self.create_publisher(GreeReading, 'gree/reading', READING)
        self.sub = self.create_subscription(PlantTruth, 'plant/truth', self._on_truth, TRUTH)
        # Readings follow the truth samples (no timer per reading); this timer only notices
        # a truth stream that stopped.
        self.timer = self.create_timer(FAULT_PERIOD_S, self._on_timer,
                                       clock=self._interval_clock)

    def _on_set(self, params):
        for p in params:
            if p.name == 'stale_timeout_s':
                v = p.value
                if not isinstance(v, float) or not math.isfinite(v) or not 0.01 <= v <= 60.0:
                    return SetParametersResult(
                        successful=False, reason=f'stale_timeout_s = {v!r}: [0.01, 60] s')
                self.stale_timeout_s = v
        return SetParametersResult(successful=True)

    def _on_truth(self, msg: PlantTruth):
        """Step the emulator to the new truth sample (bad samples refused, logged)."""
        t_ns = on_grid_ns(Time.from_msg(msg.header.stamp).nanoseconds)
        t = t_ns * 1e-9
        el, rate, acc = msg.el_boresight_rad, msg.el_rate_rad_s, msg.el_accel_rad_s2
        if not all(math.isfinite(v) for v in (el, rate, acc)):
            self.get_logger().warn('plant/truth with non-finite elevation refused',
                                   throttle_duration_sec=5.0)
            return
        try:
            dt_ns = None if self._last_stamp_ns is None else t_ns - self._last_stamp_ns
            if dt_ns is None or dt_ns * 1e-9 > self.stale_timeout_s:
                self.emulator.reset(el, rate, acc, time_s=t)
            elif -dt_ns * 1e-9 > self.stale_timeout_s:
                # the plant's stamps stepped back with the system clock (one writer's samples
                # arrive in order): start again from the sample, as after a gap, rather than
                # refuse every sample until the stamps pass the last one
                self.get_logger().warn(f'plant/truth stamps stepped back {-dt_ns * 1e-9:.3f} s '
                                       '(a clock step): emulator restarted',
                                       throttle_duration_sec=5.0)
                self.emulator.reset(el, rate, acc, time_s=t)
            elif dt_ns <= 0:
                self.get_logger().warn(f'plant/truth stamp {t:.6f} s not after '
                                       f'{self._last_stamp_ns * 1e-9:.6f} s: refused',
                                       throttle_duration_sec=5.0)
                return
            else:
                self.emulator.step(dt_ns * 1e-9, el, rate, acc)
        except (ValueError, FloatingPointError) as exc:
            self.get_logger().error(f'GREE emulator refused the sample: {exc}; reset',
                                    throttle_duration_sec=5.0)
            self.emulator.reset(el, rate, acc, time_s=t)
        self._last_stamp_ns = t_ns
        self._last_truth_wall = self._interval_clock.now()
        self._publish(self._last_truth_wall, msg.header.stamp)

    def _on_timer(self):
        """Publish a FAULT reading while the truth is stale (or never came)."""
        now = self._interval_clock.now()
        if self._stale(now):
            self._publish(now)

    def _stale(self, now) -> bool:
        return (self._last_truth_wall is None or self.emulator.reading is None
                or (now - self._last_truth_wall).nanoseconds * 1e-9 > self.stale_timeout_s)

    def _publish(self, now, stamp=None):
        """Publish the latest reading (stamped ``stamp``: its truth sample's; by default the
        emulator's time), FAULT when the truth is stale at ``now`` (the interval clock)."""
        out = GreeReading()
        r = self.emulator.reading
        stale = self._stale(now)
        if r is not None:
            out.header.stamp = (stamp if stamp is not None
                                else Time(nanoseconds=int(round(r.time_s * 1e9))).to_msg())
            out.elevation_rad = r.elevation_rad
            out.shaft_angle_rad = r.shaft_angle_rad
            out.null_error_rad = r.null_error_rad
            out.motor_torque_n_m = r.motor_torque_n_m
        else:
            out.header.stamp = self.get_clock().now().to_msg()
            out.elevation_rad = math.nan
        out.status = GreeReading.STATUS_FAULT if stale else int(r.status)
        if not stale and r.status != GreeStatus.NULLED and now >= self._next_status_log:
            # our own throttle: rclpy's inspects the caller's frame on every call (~0.1 ms)
            self._next_status_log = now + Duration(seconds=5.0)
            self.get_logger().info(f'GREE status {r.status.name}, null error '
                                   f'{r.null_error_rad:.3e} rad')
        self.pub.publish(out)


def main(args=None):
    """Run the ``gree`` node (Jazzy idiom)."""
    return run_node(GreeNode, args)
