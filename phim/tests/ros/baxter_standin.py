#!/usr/bin/python3
"""Stand-in for a Rethink Baxter robot, for integration tests.

This rospy (ROS 1) node gives a client the ROS interface of one Baxter arm
and its electric gripper, close enough for integration tests to drive it
without a real robot or a simulator:

* ``/robot/set_super_enable`` (std_msgs/Bool) enables or disables the robot.
* ``/robot/state`` (baxter_core_msgs/AssemblyState) is published at 20 Hz.
* ``/robot/joint_states`` (sensor_msgs/JointState) is published at ``--rate``
  with all 20 of Baxter's joints in the robot's own (alphabetical) order.
* ``/robot/limb/<side>/joint_command`` (baxter_core_msgs/JointCommand) is
  followed in POSITION_MODE while enabled: every tick each arm joint moves
  toward its commanded target at no more than its URDF velocity limit.  Like
  the real robot, the arm drops out of command mode (holds where it is) when
  no command has arrived for 0.2 s.
* ``/robot/end_effector/<side>_gripper/command`` (EndEffectorCommand) handles
  ``calibrate``, ``grip`` and ``release``; the gripper's state is published on
  ``/robot/end_effector/<side>_gripper/state`` (EndEffectorState) at 10 Hz.

Everything the node sees or decides is written to a JSON-lines file (one
object per line, flushed after each line) so that a test can check what its
client did.  Times ``t`` are ``time.monotonic()`` (CLOCK_MONOTONIC, the clock
behind Rust's ``Instant``).  Kinds of line:

* ``start``: pose and velocity limits of the arm's seven joints.  It is
  written once the node is registered and its topics are advertised, so a
  test can wait for it (it does not mean a client is already connected).
* ``enable``: every Bool received, ``data`` as received.
* ``command``: every JointCommand received, with ``followed`` telling whether
  it was accepted (enabled, POSITION_MODE, names all joints of this arm and
  as many as the values, values all finite).  Non-finite values are recorded
  as ``null`` so that the file stays strict JSON.
* ``command_timeout``: once per gap of 0.2 s without commands after the arm
  had been following commands.
* ``gripper``: every EndEffectorCommand received.

The baxter_core_msgs message classes are generated at run time from their
``.msg`` files with ``genpy.dynamic``, because the package is not installed.

Options:
  --side left|right            arm (and gripper) to simulate (default right)
  --msg-dir DIR                directory holding baxter_core_msgs' JointCommand,
                               AssemblyState, EndEffectorCommand and
                               EndEffectorState .msg files (required)
  --urdf FILE                  Baxter URDF to read the arm's joint velocity
                               limits from (required)
  --pose Q1,...,Q7             starting positions of the arm's s0,s1,e0,e1,w0,
                               w1,w2 (default 0.1,-0.6,0.2,1.3,-0.1,0.9,0.3);
                               every other joint starts at 0
  --record FILE                JSON-lines record file (required, truncated)
  --refuse-enable              never enable, whatever /robot/set_super_enable says
  --stop-joint-states-after S  stop publishing /robot/joint_states S seconds
                               after start; everything else carries on
  --rate HZ                    joint-state publication and motion rate (default 100)
  --max-seconds S              exit by itself after S seconds (default 120)

ROS_MASTER_URI is taken from the environment; the node is named
``baxter_standin``.  It exits with code 0 on SIGTERM, SIGINT and at
``--max-seconds`` (even while still waiting for the master), and with code 2
on bad arguments, unreadable message files or URDF, or a JointCommand
definition whose MD5 is not the real robot's.

Run it with Debian's ``/usr/bin/python3``, which has rospy.
"""

import argparse
import json
import math
import os
import signal
import sys
import threading
import time
import xml.etree.ElementTree as ET

import genpy.dynamic
import rospy
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool

# MD5 of baxter_core_msgs/JointCommand as the real robot publishes it; a
# different one means the .msg files do not match and clients would fail to
# connect for a reason unrelated to the test.
JOINT_COMMAND_MD5 = "19bfec8434dd568ab3c633d187c36f2e"

BAXTER_MSGS = ("JointCommand", "AssemblyState", "EndEffectorCommand", "EndEffectorState")

# Arm joints in kinematic order (the order of --pose and of the URDF chain).
ARM_SUFFIXES = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")

# /robot/joint_states as Baxter publishes it: sorted by name, not by chain.
JOINT_STATE_NAMES = (
    "head_pan",
    "l_gripper_l_finger_joint",
    "l_gripper_r_finger_joint",
    "left_e0",
    "left_e1",
    "left_s0",
    "left_s1",
    "left_w0",
    "left_w1",
    "left_w2",
    "r_gripper_l_finger_joint",
    "r_gripper_r_finger_joint",
    "right_e0",
    "right_e1",
    "right_s0",
    "right_s1",
    "right_w0",
    "right_w1",
    "right_w2",
    "torso_t0",
)

DEFAULT_POSE = "0.1,-0.6,0.2,1.3,-0.1,0.9,0.3"
POSITION_MODE = 1
COMMAND_TIMEOUT_S = 0.2
ASSEMBLY_STATE_HZ = 20.0
GRIPPER_STATE_HZ = 10.0
# Id Baxter's electric gripper reports in EndEffectorState.
GRIPPER_ID = 65538
GRIPPER_OPEN = 100.0
GRIPPER_CLOSED = 0.0


def fail(message):
    """Exit with code 2, the code for a set-up the stand-in cannot run with."""
    print("baxter_standin: " + message, file=sys.stderr)
    sys.exit(2)


def parse_args(argv):
    def positive(text):
        value = float(text)
        if not value > 0 or not math.isfinite(value):
            raise argparse.ArgumentTypeError("must be a positive number")
        return value

    def pose(text):
        try:
            values = [float(v) for v in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError("must be 7 comma-separated numbers")
        if len(values) != len(ARM_SUFFIXES) or not all(math.isfinite(v) for v in values):
            raise argparse.ArgumentTypeError("must be 7 comma-separated finite numbers")
        return values

    parser = argparse.ArgumentParser(
        description="Stand-in for a Rethink Baxter robot (one arm and its gripper).")
    parser.add_argument("--side", choices=("left", "right"), default="right")
    parser.add_argument("--msg-dir", required=True,
                        help="directory with baxter_core_msgs .msg files")
    parser.add_argument("--urdf", required=True, help="Baxter URDF (velocity limits)")
    parser.add_argument("--pose", type=pose, default=pose(DEFAULT_POSE),
                        help="starting s0..w2 of the arm (default %s)" % DEFAULT_POSE)
    parser.add_argument("--record", required=True, help="JSON-lines record file")
    parser.add_argument("--refuse-enable", action="store_true",
                        help="stay disabled whatever the robot is told")
    parser.add_argument("--stop-joint-states-after", type=positive, metavar="S",
                        help="stop publishing joint states S seconds after start")
    parser.add_argument("--rate", type=positive, default=100.0, metavar="HZ",
                        help="joint-state and motion rate (default 100)")
    parser.add_argument("--max-seconds", type=positive, default=120.0, metavar="S",
                        help="exit by itself after S seconds (default 120)")
    return parser.parse_args(argv)


def load_baxter_msgs(msg_dir):
    """Generate the baxter_core_msgs classes from their .msg files."""
    classes = {}
    for short in BAXTER_MSGS:
        type_name = "baxter_core_msgs/" + short
        path = os.path.join(msg_dir, short + ".msg")
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            fail("cannot read %s: %s" % (path, e))
        # These messages nest no other message type, so the full text that
        # genpy wants is just the file itself.
        try:
            generated = genpy.dynamic.generate_dynamic(type_name, text)
        except Exception as e:  # genpy raises several unrelated types
            fail("cannot generate %s from %s: %s" % (type_name, path, e))
        classes[short] = generated[type_name]
    md5 = classes["JointCommand"]._md5sum
    if md5 != JOINT_COMMAND_MD5:
        fail("baxter_core_msgs/JointCommand from %s has MD5 %s, expected %s"
             % (msg_dir, md5, JOINT_COMMAND_MD5))
    return classes


def read_velocity_limits(urdf_path, joints):
    """Velocity limit of each joint, from its <limit velocity=...> in the URDF."""
    try:
        root = ET.parse(urdf_path).getroot()
    except (OSError, ET.ParseError) as e:
        fail("cannot read URDF %s: %s" % (urdf_path, e))
    limits = {}
    # Only the robot's direct <joint> children define joints; <transmission>
    # elements also contain <joint name=...> references, without limits.
    for joint in root.findall("joint"):
        name = joint.get("name")
        limit = joint.find("limit")
        if name in joints and name not in limits and limit is not None:
            try:
                value = float(limit.get("velocity", "nan"))
            except ValueError:
                value = float("nan")
            if not (value > 0 and math.isfinite(value)):
                fail("joint %s in %s has no positive velocity limit" % (name, urdf_path))
            limits[name] = value
    missing = [j for j in joints if j not in limits]
    if missing:
        fail("URDF %s has no velocity limit for %s" % (urdf_path, ", ".join(missing)))
    return limits


def json_number(value):
    """A float for the record; None (null) if not finite, which JSON cannot hold."""
    value = float(value)
    return value if math.isfinite(value) else None


class Recorder:
    """JSON-lines writer shared by the main loop and rospy's callback threads."""

    def __init__(self, path):
        try:
            self._file = open(path, "w", encoding="utf-8")
        except OSError as e:
            fail("cannot open record file %s: %s" % (path, e))
        self._lock = threading.Lock()

    def write(self, kind, **fields):
        line = json.dumps(dict(kind=kind, t=time.monotonic(), **fields), allow_nan=False)
        with self._lock:
            if self._file is None:  # a callback racing with shutdown
                return
            self._file.write(line + "\n")
            self._file.flush()

    def close(self):
        with self._lock:
            if self._file is not None:
                self._file.close()
                self._file = None


class Standin:
    """State of the simulated robot; every field is guarded by ``lock``."""

    def __init__(self, args, msgs, limits, recorder):
        self.args = args
        self.msgs = msgs
        self.recorder = recorder
        self.arm = ["%s_%s" % (args.side, s) for s in ARM_SUFFIXES]
        self.limits = limits
        self.lock = threading.Lock()

        self.enabled = False
        self.position = {name: 0.0 for name in JOINT_STATE_NAMES}
        self.position.update(zip(self.arm, args.pose))
        self.velocity = {name: 0.0 for name in JOINT_STATE_NAMES}
        self.target = {name: self.position[name] for name in self.arm}
        # Whether the arm is following commands, and when the last one came.
        self.following = False
        self.last_command = 0.0

        self.gripper_calibrated = 0
        self.gripper_gripping = 0
        self.gripper_position = GRIPPER_OPEN
        self.gripper_last = ("", "", 0)  # command, sender, sequence

    # Callbacks run on rospy's threads, one per subscription.

    def on_enable(self, msg):
        data = bool(msg.data)
        self.recorder.write("enable", data=data)
        with self.lock:
            if data and not self.args.refuse_enable:
                self.enabled = True
            elif not data:
                self.enabled = False
                self._hold()

    def on_joint_command(self, msg):
        now = time.monotonic()
        names = list(msg.names)
        values = list(msg.command)
        with self.lock:
            followed = (
                self.enabled
                and msg.mode == POSITION_MODE
                and len(names) == len(values)
                and all(name in self.target for name in names)
                and all(math.isfinite(v) for v in values)
            )
            if followed:
                self.target.update(zip(names, values))
                self.following = True
                self.last_command = now
        self.recorder.write("command", mode=int(msg.mode), names=names,
                            command=[json_number(v) for v in values], followed=followed)

    def on_gripper_command(self, msg):
        self.recorder.write("gripper", id=int(msg.id), command=msg.command, args=msg.args,
                            sender=msg.sender, sequence=int(msg.sequence))
        with self.lock:
            if msg.command == "calibrate":
                self.gripper_calibrated = 1
            elif msg.command == "grip":
                self.gripper_gripping = 1
                self.gripper_position = GRIPPER_CLOSED
            elif msg.command == "release":
                self.gripper_gripping = 0
                self.gripper_position = GRIPPER_OPEN
            self.gripper_last = (msg.command, msg.sender, msg.sequence)

    def _hold(self):
        """Leave command mode: stay where the arm is.  Caller holds the lock."""
        self.following = False
        for name in self.arm:
            self.target[name] = self.position[name]

    # Periodic work, on the main thread.

    def step(self, now, dt):
        """Move the arm toward its targets for dt seconds at its velocity limits."""
        with self.lock:
            if self.following and now - self.last_command > COMMAND_TIMEOUT_S:
                self._hold()
                timed_out = True
            else:
                timed_out = False
            for name in self.arm:
                max_step = self.limits[name] * dt
                delta = max(-max_step, min(max_step, self.target[name] - self.position[name]))
                self.position[name] += delta
                self.velocity[name] = delta / dt if dt > 0 else 0.0
        if timed_out:
            self.recorder.write("command_timeout")

    def joint_state(self):
        msg = JointState()
        msg.header.stamp = rospy.Time.now()
        with self.lock:
            msg.name = list(JOINT_STATE_NAMES)
            msg.position = [self.position[n] for n in JOINT_STATE_NAMES]
            msg.velocity = [self.velocity[n] for n in JOINT_STATE_NAMES]
        msg.effort = [0.0] * len(JOINT_STATE_NAMES)
        return msg

    def assembly_state(self):
        with self.lock:
            enabled = self.enabled
        return self.msgs["AssemblyState"](ready=enabled, enabled=enabled, stopped=False,
                                          error=False, estop_button=0, estop_source=0)

    def gripper_state(self):
        with self.lock:
            command, sender, sequence = self.gripper_last
            return self.msgs["EndEffectorState"](
                timestamp=rospy.Time.now(), id=GRIPPER_ID, enabled=1,
                calibrated=self.gripper_calibrated, ready=1, moving=0,
                gripping=self.gripper_gripping, missed=0, error=0, reverse=0,
                position=self.gripper_position, force=0.0, state="{}",
                command=command, command_sender=sender, command_sequence=sequence)


def main(argv):
    start = time.monotonic()
    args = parse_args(argv)
    deadline = start + args.max_seconds

    # Our own handlers instead of rospy's: they only ask the main loop to end,
    # so that it can close the record and exit with code 0.
    stop = threading.Event()
    running = threading.Event()  # set once the main loop has taken over
    for signum in (signal.SIGTERM, signal.SIGINT):
        signal.signal(signum, lambda *_: stop.set())

    msgs = load_baxter_msgs(args.msg_dir)
    arm = ["%s_%s" % (args.side, s) for s in ARM_SUFFIXES]
    limits = read_velocity_limits(args.urdf, arm)
    recorder = Recorder(args.record)

    def watchdog():
        # rospy.init_node blocks until the master answers and cannot be
        # interrupted, so a stop or the deadline during start-up is enforced
        # from here.  Once the main loop runs it exits by itself; this only
        # backs it up in case it hangs.
        stop.wait(max(0.0, deadline - time.monotonic()))
        if running.is_set():
            time.sleep(5.0)
        recorder.close()
        os._exit(0)

    threading.Thread(target=watchdog, name="watchdog", daemon=True).start()

    rospy.init_node("baxter_standin", anonymous=False, disable_signals=True)

    robot = Standin(args, msgs, limits, recorder)
    side = args.side
    joint_pub = rospy.Publisher("/robot/joint_states", JointState, queue_size=10)
    state_pub = rospy.Publisher("/robot/state", msgs["AssemblyState"], queue_size=10)
    gripper_pub = rospy.Publisher("/robot/end_effector/%s_gripper/state" % side,
                                  msgs["EndEffectorState"], queue_size=10)
    rospy.Subscriber("/robot/set_super_enable", Bool, robot.on_enable)
    # Commands stream at 100 Hz or so and their timing matters (0.2 s
    # timeout), so ask the publisher not to batch them (Nagle).
    rospy.Subscriber("/robot/limb/%s/joint_command" % side, msgs["JointCommand"],
                     robot.on_joint_command, tcp_nodelay=True)
    rospy.Subscriber("/robot/end_effector/%s_gripper/command" % side,
                     msgs["EndEffectorCommand"], robot.on_gripper_command)

    recorder.write("start", pose=dict(zip(arm, args.pose)), velocity_limits=limits)
    running.set()

    started = time.monotonic()
    stop_joint_states = (None if args.stop_joint_states_after is None
                         else started + args.stop_joint_states_after)
    periods = {"joints": 1.0 / args.rate, "state": 1.0 / ASSEMBLY_STATE_HZ,
               "gripper": 1.0 / GRIPPER_STATE_HZ}
    due = {key: started for key in periods}
    last_step = started

    while not stop.is_set() and not rospy.is_shutdown():
        now = time.monotonic()
        if now >= deadline:
            break
        if now >= due["joints"]:
            robot.step(now, now - last_step)
            last_step = now
            if stop_joint_states is None or now < stop_joint_states:
                joint_pub.publish(robot.joint_state())
        if now >= due["state"]:
            state_pub.publish(robot.assembly_state())
        if now >= due["gripper"]:
            gripper_pub.publish(robot.gripper_state())
        for key, period in periods.items():
            if now >= due[key]:
                # Keep to a fixed grid, but after a stall skip the missed
                # ticks rather than publishing a burst to catch up.
                due[key] += period
                if due[key] <= now:
                    due[key] = now + period
        stop.wait(max(0.0, min(min(due.values()), deadline) - time.monotonic()))

    rospy.signal_shutdown("baxter_standin done")
    recorder.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
