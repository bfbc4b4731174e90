"""The batch's bag: the topics the live graph records, from the batch's own samples.

The batch (vla_bringup.batch) runs the graph's cores without ROS; with a bag path it
writes, per loop sample, the messages the nodes would have published at that sample,
built by the nodes' own converters (``vla_plant.plant_node.sensors_to_msg`` and
``truth_to_msg``, ``vla_servo.servo_node.drive_command_msg`` and ``axis_status_msg``,
``vla_ephemeris.ephemeris_node.pointing_command_msg`` and ``status_to_msg``), serialized
by rclpy (CDR, as on the wire) into an MCAP rosbag2 bag by the recorder's writer, each
topic with its publisher's QoS. Stamps and log times are sim time: the batch's clock
started at the run's UTC start, as the graph's /clock does. So ``vla_bringup.report`` and
``bag_report`` read a batch bag as they read a live one.
"""

import math
from typing import Sequence

from rclpy.serialization import serialize_message

from vla_bringup.recorder import BagRecorder, make_typestore, offered_qos
from vla_ephemeris import qos as eph_qos
from vla_ephemeris.ephemeris_node import pointing_command_msg, status_to_msg
from vla_plant import qos as plant_qos
from vla_plant.plant import reading_from_row
from vla_plant.plant_node import sensors_to_msg, to_time_msg, truth_to_msg
from vla_servo import qos as servo_qos
from vla_servo.servo_node import axis_status_msg, drive_command_msg

AXES = ('az', 'el')
SERVO_MODE_NONE = 255          # AxisSensors.servo_mode before any drive command


def _topics(ns: str):
    """(topic, type, publisher QoS) of every topic the batch writes."""
    out = []
    for a in AXES:
        out += [(f'{ns}/{a}/sensors', 'vla_interfaces/msg/AxisSensors', plant_qos.SENSOR_QOS),
                (f'{ns}/{a}/drive_command', 'vla_interfaces/msg/DriveCommand',
                 servo_qos.COMMAND),
                (f'{ns}/{a}/servo_status', 'vla_interfaces/msg/AxisStatus', servo_qos.STATUS)]
    return out + [(f'{ns}/plant/truth', 'vla_interfaces/msg/PlantTruth',
                   plant_qos.TELEMETRY_QOS),
                  (f'{ns}/pointing_command', 'vla_interfaces/msg/PointingCommand',
                   eph_qos.COMMAND),
                  (f'{ns}/source_status', 'vla_interfaces/msg/SourceStatus', eph_qos.LATCHED)]


class BatchBag:
    """A bag being written from a batch run (one antenna in namespace ``ns``)."""

    def __init__(self, path, ns: str, start_unix_s: float):
        """Create the bag at ``path`` (must not exist: BagExistsError) with every topic."""
        self.ns = ns.rstrip('/') or ''
        self.start_unix_s = float(start_unix_s)
        self._bag = BagRecorder(path, make_typestore())
        for topic, msgtype, profile in _topics(self.ns):
            reason = self._bag.add_topic(topic, msgtype, [offered_qos(profile)])
            if reason is not None:
                raise ValueError(reason)
        self._last_command = {a: (math.nan, SERVO_MODE_NONE) for a in AXES}

    def _write(self, topic: str, t_s: float, msg) -> None:
        self._bag.write(f'{self.ns}/{topic}', round(t_s * 1e9), serialize_message(msg))

    def sample(self, t_s: float, rows: Sequence, results: Sequence, cores: Sequence,
               truth) -> None:
        """One loop sample at batch time ``t_s`` [s]: both axes' sensor rows (plant
        ``readings()``), the servo cores' outputs and the cores, the plant's truth."""
        t = self.start_unix_s + t_s
        stamp = to_time_msg(t)
        for i, a in enumerate(AXES):
            reading = reading_from_row(t, i, rows[i])
            last_t, last_mode = self._last_command[a]
            self._write(f'{a}/sensors', t, sensors_to_msg(reading, a, stamp, last_t,
                                                          last_mode))
            r = results[i]
            self._write(f'{a}/drive_command', t, drive_command_msg(stamp, i, r))
            self._write(f'{a}/servo_status', t, axis_status_msg(
                stamp, a, r, reading.tach_rate_rad_s, reading.motor_current_a, cores[i]))
            self._last_command[a] = (t, int(r.mode))
        self._write('plant/truth', t, truth_to_msg(truth, stamp))

    def pointing(self, t_unix_s: float, source_name: str, sample) -> None:
        """A pointing command in force from ``t_unix_s`` (a tracker PointingSample)."""
        self._write('pointing_command', t_unix_s, pointing_command_msg(t_unix_s, source_name,
                                                                       sample))

    def source_status(self, status) -> None:
        """A tracker TrackStatus, at its own stamp."""
        self._write('source_status', status.stamp_unix_s, status_to_msg(status))

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self._bag.message_count

    def close(self) -> None:
        """Finish the bag (metadata.yaml written)."""
        self._bag.close()
