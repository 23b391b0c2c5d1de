"""ArduSub's answers to what a ground station sends it: commands, modes, parameters, streams, TIMESYNC,
signing set-up. Pure over the vehicle's state: typed messages in, the replies and their effects out."""

from __future__ import annotations

from dataclasses import dataclass, field

from auv_npc.protocol.command import heave_force, manual_control_to_wrench
from auv_npc.protocol.ids import (
    MAV_CMD_COMPONENT_ARM_DISARM,
    MAV_CMD_DO_SET_MODE,
    MAV_CMD_REQUEST_MESSAGE,
    MAV_CMD_SET_MESSAGE_INTERVAL,
)
from auv_npc.protocol.messages import (
    CommandAck,
    CommandLong,
    ManualControl,
    Message,
    ParamRequestList,
    ParamRequestRead,
    ParamSet,
    ParamValue,
    RequestDataStream,
    SetMode,
    SetupSigning,
    Timesync,
)
from auv_npc.protocol.signing import SigningKey
from auv_npc.sitl.ardusub import INTEGER_PARAMS, SubState
from auv_npc.sitl.streams import STREAMABLE, Streams
from auv_npc.vehicles.profile import ManualControlScale
from auv_npc.vehicles.thrust_chain import ThrustChain

ACCEPTED, DENIED, UNSUPPORTED = 0, 2, 3
PARAM_INT32, PARAM_REAL32 = 6, 9
Thrust = tuple[float, float, float, float]  # X N, Y N, N N m, Z N down


@dataclass
class GcsReply:
    messages: list[Message] = field(default_factory=list)
    send_now: list[int] = field(default_factory=list)  # stream messages asked for once (REQUEST_MESSAGE)
    heartbeat: bool = False  # mode or arming changed: tell at once
    stop_thrust: bool = False  # disarmed: thrust stops now, whatever is in flight
    link_params: bool = False  # a SIM_* parameter changed
    signing_key: SigningKey | None = None


class GroundStationHandler:
    def __init__(
        self, sub: SubState, streams: Streams, scale: ManualControlScale, chain: ThrustChain | None = None
    ) -> None:
        self.sub, self.streams, self.scale, self.chain = sub, streams, scale, chain
        self.last_manual_control: ManualControl | None = None

    def manual_control(self, msg: ManualControl, source_system: int, t: float) -> Thrust | None:
        """What a MANUAL_CONTROL asks of the thrusters, (X, Y, N, Z down), if ArduSub would act on it at t
        (else None, counted)."""
        self.last_manual_control = msg
        sticks = (msg.x, msg.y, msg.z)
        if self.sub.manual_control_gate(t, source_system, msg.target, msg.buttons, sticks) is not None:
            return None
        x, y, z = self.sub.sticks  # the pilot's input hold added
        if self.chain is not None:
            return self.sub.thrust_chain(self.chain).wrench((x, y, z, msg.r))  # its RC limits clip them
        held = ManualControl(
            msg.target, _clip(x, -1000, 1000), _clip(y, -1000, 1000), _clip(z, 0, 1000), msg.r
        )
        fx, fy, n = manual_control_to_wrench(held, (self.scale.x, self.scale.y, self.scale.r))
        return (fx, fy, n, heave_force(held, self.scale.z))

    def handle(self, msg: Message, src: tuple[int, int], t: float) -> GcsReply:
        reply = GcsReply()
        if isinstance(msg, CommandLong):
            if msg.target_system in (0, self.sub.sysid):
                self._command(msg, src, t, reply)
        elif isinstance(msg, SetMode):
            if msg.target_system == self.sub.sysid:
                reply.heartbeat = self.sub.set_mode(msg.custom_mode)
        elif isinstance(msg, ParamRequestRead):
            self._param_read(msg, reply)
        elif isinstance(msg, ParamRequestList):
            reply.messages += [self._param(i) for i in range(len(self.sub.params))]
        elif isinstance(msg, ParamSet):
            name = msg.param_id
            if self.sub.set_param(name, msg.param_value):
                reply.link_params = name.startswith("SIM_")
                reply.messages.append(self._param(list(self.sub.params).index(name)))
        elif isinstance(msg, Timesync) and msg.tc1 == 0:
            reply.messages.append(Timesync(int(t * 1e9), msg.ts1))  # answered with the simulated clock
        elif isinstance(msg, RequestDataStream):
            self.streams.request_group(msg.req_stream_id, msg.req_message_rate, bool(msg.start_stop), t)
        elif isinstance(msg, SetupSigning) and msg.target_system in (0, self.sub.sysid):
            reply.signing_key = SigningKey(bytes(msg.secret_key)) if any(msg.secret_key) else None
        return reply

    def _command(self, msg: CommandLong, src: tuple[int, int], t: float, reply: GcsReply) -> None:
        cmd = msg.command
        if cmd == MAV_CMD_COMPONENT_ARM_DISARM:
            armed = msg.param1 >= 0.5
            self.sub.arm(t, armed)
            reply.stop_thrust = not armed
            result = ACCEPTED
        elif cmd == MAV_CMD_DO_SET_MODE:
            result = ACCEPTED if self.sub.set_mode(int(msg.param2)) else DENIED
            reply.heartbeat = True
        elif cmd == MAV_CMD_SET_MESSAGE_INTERVAL:
            interval = msg.param2 / 1e6 if msg.param2 > 0 else msg.param2
            result = ACCEPTED if self.streams.set_interval(int(msg.param1), interval, t) else DENIED
        elif cmd == MAV_CMD_REQUEST_MESSAGE and int(msg.param1) in STREAMABLE:
            reply.send_now.append(int(msg.param1))
            result = ACCEPTED
        else:
            result = UNSUPPORTED
        reply.messages.append(CommandAck(cmd, result, 0, 0, src[0], src[1]))

    def _param_read(self, msg: ParamRequestRead, reply: GcsReply) -> None:
        names = list(self.sub.params)
        if not msg.param_id and 0 <= msg.param_index < len(names):
            reply.messages.append(self._param(msg.param_index))
        elif msg.param_id in self.sub.params:
            reply.messages.append(self._param(names.index(msg.param_id)))

    def _param(self, index: int) -> ParamValue:
        names = list(self.sub.params)
        name = names[index]
        kind = PARAM_INT32 if name in INTEGER_PARAMS else PARAM_REAL32
        return ParamValue(name, self.sub.params[name], kind, len(names), index)


def _clip(v: int, low: int, high: int) -> int:
    return min(max(v, low), high)
