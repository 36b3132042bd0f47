#!/usr/bin/python3
"""rostest case (rostest_kinetics_launch.test): `roslaunch joint_kinetics
kinetics.launch model:=URDF` comes up for every bundled URDF (urdf/*.urdf)
and for test/urdf/gripper_mimic.urdf (mimic joints, a dummy root inertia, a
lost visual: warnings, not refusals) with the default config/kinetics.yaml.

For each URDF in turn the test runs that command as a user would (against the
master rostest started on a private port), then publishes joint states (every
non-fixed joint of the URDF, all at 0, stamped now) until both
  - joint_kinetics_node has published joint_efforts for them (the joints of
    this URDF, finite efforts), and
  - robot_state_publisher has published /tf for a link of this URDF,
and checks that the launch is still running (the node is required="true": had
it exited, roslaunch would have shut down). Then it stops the launch with
SIGINT, as Ctrl-C would, and waits for it to exit. Each joint state waits at
most 50 ms for the outputs (provoked again and again: our subscriptions may
connect after the node's first outputs), never sleep-polls.
"""
import glob
import math
import os
import signal
import subprocess
import tempfile
import threading
import unittest
import xml.etree.ElementTree as ET

import rospkg
import rospy
import rosunit
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

PKG = rospkg.RosPack().get_path("joint_kinetics")
URDFS = sorted(glob.glob(os.path.join(PKG, "urdf", "*.urdf"))) + [
    os.path.join(PKG, "test", "urdf", "gripper_mimic.urdf")]
UP_TIMEOUT = 30.0    # s: roslaunch, both nodes and the connections on a loaded machine
DOWN_TIMEOUT = 20.0  # s: roslaunch's own SIGINT escalation takes up to 15 s


def moving_joints_and_links(urdf):
    """Names of the URDF's non-fixed joints, of those without <mimic> (what
    joint_states must carry: mimic joints follow their masters) and of their
    child links."""
    root = ET.parse(urdf).getroot()
    joints = [j for j in root.findall("joint") if j.get("type") != "fixed"]
    independent = [j.get("name") for j in joints if j.find("mimic") is None]
    return ([j.get("name") for j in joints], independent,
            {c.get("link") for j in joints for c in j.findall("child")})


class KineticsLaunch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_kinetics_launch")
        cls.cv = threading.Condition()
        cls.efforts, cls.tf = [], []
        cls.pub = rospy.Publisher("/joint_states", JointState, queue_size=10)
        rospy.Subscriber("/joint_efforts", JointState, cls.on_efforts, queue_size=100)
        rospy.Subscriber("/tf", TFMessage, cls.on_tf, queue_size=100)

    @classmethod
    def on_efforts(cls, m):
        with cls.cv:
            cls.efforts.append(m)
            cls.cv.notify_all()

    @classmethod
    def on_tf(cls, m):
        with cls.cv:
            cls.tf.append(m)
            cls.cv.notify_all()

    def test_every_urdf(self):
        self.assertGreaterEqual(len(URDFS), 5, "the bundled URDFs")
        # every model is tried, and every failure reported (not only the first)
        problems = [p for p in (self.check_model(urdf) for urdf in URDFS) if p]
        if problems:
            self.fail("\n\n".join(problems))

    def check_model(self, urdf):
        """None when the launch came up with this URDF, else what went wrong."""
        joints, independent, links = moving_joints_and_links(urdf)
        name = os.path.basename(urdf)
        with self.cv:
            del self.efforts[:]
            del self.tf[:]
        start = rospy.Time.now()

        def ours(m):  # joint_efforts of this launch: this URDF's joints, after it started
            return m.header.stamp > start and sorted(m.name) == sorted(joints)

        def up():
            return any(ours(m) for m in self.efforts) and any(
                t.child_frame_id in links and t.header.stamp > start for m in self.tf for t in m.transforms)

        log = tempfile.TemporaryFile(mode="w+")
        launch = subprocess.Popen(["roslaunch", "joint_kinetics", "kinetics.launch", "model:=" + urdf],
                                  stdout=log, stderr=subprocess.STDOUT)
        try:
            deadline = rospy.get_rostime() + rospy.Duration(UP_TIMEOUT)
            ok = False
            while not ok and launch.poll() is None and rospy.get_rostime() < deadline:
                js = JointState(name=independent, position=[0.0] * len(independent))
                js.header.stamp = rospy.Time.now()
                self.pub.publish(js)
                with self.cv:
                    ok = self.cv.wait_for(up, 0.05)
            running = launch.poll() is None
            with self.cv:
                got = [m for m in self.efforts if ours(m)]
        finally:
            if launch.poll() is None:
                launch.send_signal(signal.SIGINT)
            try:
                launch.wait(DOWN_TIMEOUT)
            except subprocess.TimeoutExpired:
                launch.kill()  # our own child, by its pid
                launch.wait()
            log.seek(0)
            output = log.read()
        if not ok:
            return "%s: no joint_efforts and /tf within %g s (launch %s); output:\n%s" % (
                name, UP_TIMEOUT, "running" if running else "exited", output)
        if not running:
            return "%s: the launch exited; output:\n%s" % (name, output)
        for m in got:
            if len(m.effort) != len(joints) or not all(math.isfinite(x) for x in m.effort):
                return "%s: joint_efforts with %d efforts for %d joints: %s" % (name, len(m.effort), len(joints), m.effort)
        if "FATAL" in output:
            return "%s: FATAL in the output:\n%s" % (name, output)
        print("%s: %d joints, joint_efforts and /tf received" % (name, len(joints)))
        return None

if __name__ == "__main__":
    rosunit.unitrun("joint_kinetics", "kinetics_launch", KineticsLaunch)
