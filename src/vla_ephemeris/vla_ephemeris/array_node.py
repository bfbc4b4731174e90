"""The array controller node: subarrays of antennas commanded from the central computer.

Wraps ``vla_ephemeris.array.ArrayCore``. Per antenna namespace ``<ns>`` of its subarrays it
reads ``<ns>/antenna_status`` and ``<ns>/source_status`` (both latched) and calls
``<ns>/set_source``. It offers:

* ``array/set_source`` (vla_interfaces/SetSubarraySource): a source to every antenna of a
  subarray; the answer has each antenna's acceptance and reason, an antenna that does not
  answer within ``answer_timeout_s`` counted as refusing (the others are not held up);
* ``array/<subarray>/source`` (vla_interfaces/Source): the same, by topic;
* ``array/set_stow`` (vla_interfaces/SetSubarrayStow): stow, or release, every antenna of a
  subarray through its supervisor's ``set_stow``, with each antenna's answer;
* ``array/status`` (vla_interfaces/ArrayStatus, latched): every antenna's mode,
  interlocks, stow, source, state, on-source flag, tracking error (its servos' 1 Hz
  ``/diagnostics``), time to set and last answer; on each command, each event and every
  ``status_period_s``;
* ``array/events`` (std_msgs/String): each command's answers, and each subarray coming on
  source (every antenna of it) or leaving it;
* the central computer's heartbeat (std_msgs/Header on /array/heartbeat, every
  ``heartbeat_period_s``; 0: none), which each antenna's supervisor holds and then stows
  without (vla_servo.stow);
* with ``resume_after_stow``: an antenna stowed for wind or lost contact only, whose
  supervisor says a release would be taken, is released (``<ns>/set_stow``) and, once its
  axes are back in standby, put in remote position (``<ns>/set_mode``) on the source it
  still holds.

The set_source calls go out through a private client node spun by a private executor
inside the callback, so the node works on any executor (rclpy's EventsExecutor does not
serve async service callbacks in Jazzy, and a blocking wait on the main executor would
never see the answers).
"""

import math
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import Header, String
from vla_interfaces.msg import (AntennaStatus, ArrayAntenna, ArrayStatus, AxisStatus, Source,
                                SourceStatus)
from vla_interfaces.srv import SetMode, SetSource, SetStow, SetSubarraySource, SetSubarrayStow

from vla_common.heartbeat import HEARTBEAT_PERIOD_S, HEARTBEAT_QOS, HEARTBEAT_TOPIC
from vla_common.spin import interval_clock, run_node
from vla_common.stamps import sampled_on_receipt_timeline, stamp_s
from vla_ephemeris import qos
from vla_ephemeris.array import RESUMABLE_CAUSES, ArrayCore, parse_subarrays


class ArrayControllerNode(Node):
    """The central computer's array controller (see the module docstring)."""

    def __init__(self, **kwargs):
        """Declare parameters, build the core, then the clients, subscriptions and API."""
        super().__init__(kwargs.pop('node_name', 'array_controller'), **kwargs)
        self.declare_parameter('subarrays', ['A=/ea01'], ParameterDescriptor(
            description='subarrays as NAME=/ns1,/ns2 entries (an antenna in one at most)',
            read_only=True))
        for name, default, text, lo, hi in (
                ('stale_after_s', 3.0, 'an antenna without antenna_status (1 Hz) this long '
                 '[s] is not responding', 1.5, 60.0),
                ('answer_timeout_s', 2.0, "wait this long [s] for each antenna's set_source "
                 'answer (none: refused)', 0.1, 30.0),
                ('status_period_s', 1.0, 'array/status at least this often [s]', 0.1, 60.0),
                ('heartbeat_period_s', HEARTBEAT_PERIOD_S, 'the heartbeat to the antennas '
                 'this often [s] (0: none)', 0.0, 60.0)):
            self.declare_parameter(name, default, ParameterDescriptor(
                description=text, read_only=True,
                floating_point_range=[FloatingPointRange(from_value=lo, to_value=hi)]))
        self.declare_parameter('resume_after_stow', False, ParameterDescriptor(
            description='release an antenna stowed for wind or lost contact once its '
            'supervisor allows it, and put it back in remote position', read_only=False))
        value = self.get_parameter
        self.core = ArrayCore(parse_subarrays(list(value('subarrays').value)),
                              value('stale_after_s').value)
        self._timeout_s = value('answer_timeout_s').value
        # the set_source clients live on a node of their own, spun while a command waits
        self._client_node = rclpy.create_node(f'{self.get_name()}_clients',
                                              namespace=self.get_namespace(),
                                              context=self.context)
        self._client_exec = SingleThreadedExecutor(context=self.context)
        self._client_exec.add_node(self._client_node)
        self._set_source_clients = {}
        self._stow_clients, self._mode_clients = {}, {}
        for ns in self.core.antennas:
            self._set_source_clients[ns] = self._client_node.create_client(
                SetSource, f'{ns}/set_source')
            self._stow_clients[ns] = self._client_node.create_client(SetStow, f'{ns}/set_stow')
            self._mode_clients[ns] = self._client_node.create_client(SetMode, f'{ns}/set_mode')
            self.create_subscription(AntennaStatus, f'{ns}/antenna_status',
                                     lambda m, ns=ns: self._on_antenna(ns, m), qos.LATCHED)
            self.create_subscription(SourceStatus, f'{ns}/source_status',
                                     lambda m, ns=ns: self._on_source_status(ns, m),
                                     qos.LATCHED)
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                 qos.COMMAND)
        self.pub_status = self.create_publisher(ArrayStatus, 'array/status', qos.LATCHED)
        self.pub_events = self.create_publisher(String, 'array/events', qos.COMMAND)
        self.create_service(SetSubarraySource, 'array/set_source', self._on_set_source)
        self.create_service(SetSubarrayStow, 'array/set_stow', self._on_set_stow)
        for name in self.core.subarrays:
            self.create_subscription(Source, f'array/{name}/source',
                                     lambda m, name=name: self._on_source_topic(name, m),
                                     qos.COMMAND)
        # the timers and the core's time line on the steady clock live: a step of the
        # system clock back would stall the heartbeat for its length and stow every antenna
        # (lost contact); a report's age is read from its stamp (the ROS clock) at receipt
        self._interval_clock = interval_clock(self)
        self.create_timer(value('status_period_s').value, self._publish_status,
                          clock=self._interval_clock)
        self._beat_period_s = value('heartbeat_period_s').value
        self._beat_s = -math.inf
        if self._beat_period_s > 0.0:
            self.pub_heartbeat = self.create_publisher(Header, HEARTBEAT_TOPIC, HEARTBEAT_QOS)
            self.create_timer(self._beat_period_s, self._heartbeat, clock=self._interval_clock)
        self._publish_status()

    def _now_s(self) -> float:
        """[s] the core's time line: the steady clock live (a step of the system clock is
        no elapsed time: not every antenna silent at once after a step forward, no resume
        retry stalled for the length of a step back), the node's clock in sim time."""
        return self._interval_clock.now().nanoseconds * 1e-9

    def _sampled_s(self, header, now_s: float) -> float:
        """[s] when a report was sampled, on the core's time line at its receipt ``now_s``:
        its age by its stamp (on the ROS clock, which every host shares) before the receipt
        (NaN for an unset, zero stamp: then its receipt counts)."""
        return sampled_on_receipt_timeline(stamp_s(header.stamp),
                                           self.get_clock().now().nanoseconds * 1e-9, now_s)

    # ---- antennas ---------------------------------------------------------------------
    def _heartbeat(self) -> None:
        self._beat_s = self._now_s()
        h = Header(frame_id=self.get_fully_qualified_name())
        h.stamp = self.get_clock().now().to_msg()
        self.pub_heartbeat.publish(h)

    def _beat_if_due(self) -> None:
        """The heartbeat, if its period has passed (while a callback waits)."""
        if self._beat_period_s > 0.0 and self._now_s() - self._beat_s >= self._beat_period_s:
            self._heartbeat()

    def _on_antenna(self, ns: str, m: AntennaStatus) -> None:
        now = self._now_s()
        stow = (m.stow_state, m.stow_causes, m.stow_reason, m.stow_release_allowed)
        if not self.core.antenna_status(ns, now, m.az_mode, m.el_mode, m.az_interlocks,
                                        m.el_interlocks, m.message, stow,
                                        self._sampled_s(m.header, now)):
            return
        self._events()
        if self.get_parameter('resume_after_stow').value:
            for ready in self.core.to_resume(now):
                self.release(ready)
            for ready in self.core.to_reengage(now):
                self.reengage(ready)

    def _on_diagnostics(self, m: DiagnosticArray) -> None:
        taken = False
        now = self._now_s()
        sampled = self._sampled_s(m.header, now)
        for st in m.status:
            if st.name.endswith(' servo'):
                taken |= self.core.servo_diagnostic(
                    st.hardware_id, {kv.key: kv.value for kv in st.values}, sampled, now)
        if taken:
            self._events()        # a slew that ended may bring a subarray on source

    def _on_source_status(self, ns: str, m: SourceStatus) -> None:
        self.core.source_status(ns, self._now_s(), m.name, m.state, m.accepted, m.reason,
                                m.time_to_set_s, m.on_source)
        self._events()

    def _events(self) -> None:
        events = self.core.events(self._now_s())
        for text in events:
            self._event(text)
        if events:
            self._publish_status()

    def _event(self, text: str) -> None:
        self.get_logger().info(text)
        self.pub_events.publish(String(data=text))

    # ---- commands ---------------------------------------------------------------------
    def _call_all(self, members, clients, request, service: str):
        """Call every antenna's ``clients[ns]`` with ``request`` at once, waiting at most
        ``answer_timeout_s`` in all; return ``{ns: (success, message)}`` (no service or no
        answer in time: refused, saying so). Each antenna is sent the request as soon as
        its service is there, so one that is missing does not use up the others' time to
        answer (review finding: an antenna that took the source was reported refusing)."""
        futures = {}

        def waiting() -> bool:
            for ns in members:
                if ns not in futures and clients[ns].service_is_ready():
                    futures[ns] = clients[ns].call_async(request)
            return len(futures) < len(members) or not all(f.done() for f in futures.values())

        self._wait_while(waiting, time.monotonic() + self._timeout_s)
        answers = {}
        for ns in members:
            f = futures.get(ns)
            if f is None:
                answers[ns] = (False, f'no {ns}/{service} service within '
                                      f'{self._timeout_s:.1f} s')
            elif not f.done() or f.result() is None:
                answers[ns] = (False, f'no answer from {ns}/{service} within '
                                      f'{self._timeout_s:.1f} s')
            else:
                answers[ns] = (bool(f.result().success), f.result().message)
        return answers

    def _wait_while(self, waiting, deadline: float) -> None:
        """Spin the private executor while ``waiting()`` and before ``deadline`` (steady
        [s]), keeping the heartbeat's period: the controller waiting for answers is alive
        (review finding: eight commands queued for a silent antenna stopped the heartbeat
        for 16 s, and the antennas of every other subarray held for lost contact)."""
        while waiting() and time.monotonic() < deadline:
            self._client_exec.spin_once(timeout_sec=0.02)
            self._beat_if_due()

    def command(self, subarray: str, source: Source):
        """Send ``source`` to every antenna of ``subarray``; return the CommandResult.

        Raises ValueError for an unknown subarray (nothing is sent)."""
        members = self.core.members(subarray)
        answers = self._call_all(members, self._set_source_clients,
                                 SetSource.Request(source=source), 'set_source')
        result = self.core.command_result(subarray, source.name, answers)
        self._event(result.summary(source.name))
        self._publish_status()
        return result

    def stow(self, subarray: str, stow: bool):
        """Stow (or release) every antenna of ``subarray`` through its supervisor's
        ``set_stow``; return the CommandResult (ValueError: an unknown subarray)."""
        members = self.core.members(subarray)
        answers = self._call_all(members, self._stow_clients, SetStow.Request(stow=stow),
                                 'set_stow')
        result = self.core.answers(subarray, answers)
        self._event(result.summary('stow' if stow else 'release'))
        self._publish_status()
        return result

    def _on_set_stow(self, request, response):
        try:
            result = self.stow(request.subarray, bool(request.stow))
        except ValueError as exc:
            response.success, response.message = False, str(exc)
            return response
        response.success = result.success
        response.message = result.summary('stow' if request.stow else 'release')
        response.antennas = list(result.antennas)
        response.accepted = list(result.accepted)
        response.reasons = list(result.reasons)
        return response

    def release(self, ns: str) -> bool:
        """Release ``ns``'s stow; once its axes are in standby it is put back in remote
        position (:meth:`reengage`). Each answer goes to array/events."""
        # only the wind or contact stow it saw: not an operator's that came meanwhile
        ok, why = self._call_all((ns,), self._stow_clients, SetStow.Request(
            stow=False, release_only_causes=RESUMABLE_CAUSES), 'set_stow')[ns]
        self._event(f'{ns}: {why}' if ok else f'{ns}: stow release not taken: {why}')
        if ok:
            self.core.released(ns, self._now_s())
        return ok

    def reengage(self, ns: str) -> bool:
        """Put both axes of ``ns`` in remote position (on the source it holds)."""
        ok, why = self._call_all((ns,), self._mode_clients, SetMode.Request(
            axis=SetMode.Request.AXIS_BOTH, mode=AxisStatus.MODE_REMOTE_POSITION,
            requester=SetMode.Request.REQUESTER_REMOTE), 'set_mode')[ns]
        self._event(f'{ns}: remote position {"taken" if ok else "refused"}: {why}')
        return ok

    def _on_set_source(self, request, response):
        try:
            result = self.command(request.subarray, request.source)
        except ValueError as exc:
            response.success = False
            response.message = str(exc)
            return response
        response.success = result.success
        response.message = result.summary(request.source.name)
        response.antennas = list(result.antennas)
        response.accepted = list(result.accepted)
        response.reasons = list(result.reasons)
        return response

    def _on_source_topic(self, subarray: str, m: Source) -> None:
        self.command(subarray, m)

    # ---- status -----------------------------------------------------------------------
    def _publish_status(self) -> None:
        now = self._now_s()
        stale = self.core.stale_after_s
        msg = ArrayStatus()
        msg.header.stamp = self.get_clock().now().to_msg()
        for v in self.core.antennas.values():
            ttl = v.time_to_set_s(now)
            msg.antennas.append(ArrayAntenna(
                ns=v.ns, subarray=v.subarray, responding=v.responding(now, stale),
                source=v.source, source_state=v.source_state,
                on_source=v.on_source(now, stale), az_mode=v.az_mode, el_mode=v.el_mode,
                az_interlocks=v.az_interlocks, el_interlocks=v.el_interlocks,
                time_to_set_s=float(ttl) if not math.isnan(ttl) else math.nan,
                last_accepted=v.last_accepted, message=v.message,
                stow_state=v.stow_state, stow_causes=v.stow_causes,
                stow_reason=v.stow_reason, stow_release_allowed=v.stow_release_allowed,
                az_error_rad=v.az_error_rad, el_error_rad=v.el_error_rad))
        msg.subarrays = list(self.core.subarrays)
        msg.subarray_on_source = [self.core.subarray_on_source(n, now)
                                  for n in self.core.subarrays]
        self.pub_status.publish(msg)

    def destroy_node(self):
        """Destroy the private client node with this one."""
        self._client_exec.remove_node(self._client_node)
        self._client_node.destroy_node()
        self._client_exec.shutdown()
        return super().destroy_node()


def main(args=None):
    """``ros2 run vla_ephemeris array_controller``."""
    return run_node(ArrayControllerNode, args)


if __name__ == '__main__':
    main()
